#include "taskgrasp/grasp/normal_histogram.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "taskgrasp/core/error.hpp"

namespace taskgrasp::grasp {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

NormalHistogram::NormalHistogram(double bin_rad, double tolerance_rad) : bin_rad_(bin_rad), tolerance_(tolerance_rad) {
    if (!std::isfinite(bin_rad) || bin_rad < kPi / 180.0 - 1e-12 || bin_rad > kPi / 2.0 + 1e-12) {
        throw InvalidInput("histogram bin size must be between 1 and 90 deg (got " +
                           std::to_string(bin_rad * 180.0 / kPi) + " deg)");
    }
    const double k = kPi / bin_rad;
    if (std::abs(k - std::round(k)) > 1e-6) {
        throw InvalidInput("histogram bin size must divide 180 deg (30, 15, 10, ...; got " +
                           std::to_string(bin_rad * 180.0 / kPi) + " deg)");
    }
    if (!(tolerance_rad >= 0.0 && tolerance_rad < bin_rad / 2)) {
        throw InvalidInput("histogram bin tolerance must be >= 0 and below half a bin");
    }
    const int half_turn = static_cast<int>(std::lround(k));
    rows_ = half_turn + 1;
    azimuth_ = 2 * half_turn;
    counts_.assign(2 + static_cast<std::size_t>(rows_ - 2) * azimuth_, 0.0);
}

int NormalHistogram::bin_of(const Eigen::Vector3d& n_in) const {
    const Eigen::Vector3d n = n_in.normalized();
    const double theta = std::acos(std::clamp(n.z(), -1.0, 1.0));
    const int row = std::min(static_cast<int>(std::floor(theta / bin_rad_ + 0.5)), rows_ - 1);
    if (row == 0) return 0;
    if (row == rows_ - 1) return size() - 1;
    double phi = std::atan2(n.y(), n.x());
    if (phi < 0) phi += 2.0 * kPi;
    const int az = static_cast<int>(std::floor(phi / bin_rad_ + 0.5)) % azimuth_;
    return 1 + (row - 1) * azimuth_ + az;
}

int NormalHistogram::bin_at(int row, int az) const {
    if (row <= 0) return 0;
    if (row >= rows_ - 1) return size() - 1;
    return 1 + (row - 1) * azimuth_ + ((az % azimuth_) + azimuth_) % azimuth_;
}

void NormalHistogram::add(const Eigen::Vector3d& n_in, double weight) {
    if (tolerance_ <= 0.0) {
        counts_[bin_of(n_in)] += weight;
        return;
    }
    const Eigen::Vector3d n = n_in.normalized();
    const double theta = std::acos(std::clamp(n.z(), -1.0, 1.0));
    double phi = std::atan2(n.y(), n.x());
    if (phi < 0) phi += 2.0 * kPi;
    // Own bin plus the neighbours across any edge within the tolerance, each counted once.
    const double tr = theta / bin_rad_, pr = phi / bin_rad_;
    const int row = std::min(static_cast<int>(std::floor(tr + 0.5)), rows_ - 1);
    const int az = static_cast<int>(std::floor(pr + 0.5));
    const double tol = tolerance_ / bin_rad_;
    int rows[2] = {row, row}, azs[2] = {az, az};
    if (tr - (row - 0.5) < tol) rows[1] = row - 1;
    if ((row + 0.5) - tr < tol) rows[1] = row + 1;
    if (pr - (az - 0.5) < tol) azs[1] = az - 1;
    if ((az + 0.5) - pr < tol) azs[1] = az + 1;
    int bins[4], count = 0;
    for (int r : rows) {
        if (r < 0 || r >= rows_) continue;
        for (int a : azs) {
            const int b = bin_at(r, a);
            if (std::find(bins, bins + count, b) == bins + count) bins[count++] = b;
        }
    }
    for (int i = 0; i < count; ++i) counts_[bins[i]] += weight;
}

int NormalHistogram::row_of(int bin) const {
    if (bin == 0) return 0;
    if (bin == size() - 1) return rows_ - 1;
    return 1 + (bin - 1) / azimuth_;
}

int NormalHistogram::azimuth_of(int bin) const {
    if (bin == 0 || bin == size() - 1) return 0;
    return (bin - 1) % azimuth_;
}

void NormalHistogram::add_all(const Points& normals) {
    for (Eigen::Index i = 0; i < normals.rows(); ++i) {
        const Eigen::Vector3d n = normals.row(i).transpose();
        if (!n.allFinite() || n.norm() < 1e-9) {
            throw InvalidInput("normal " + std::to_string(i) + " is not finite and non-zero");
        }
        add(n);
    }
}

std::optional<double> rank_orientation(const NormalHistogram& object,
                                       const std::vector<ContactVector>& contacts,
                                       const Eigen::Matrix3d& R_W_g) {
    // Gripper histogram H_g as a small map: a few contacts, so no full histogram is built.
    std::map<int, int> gripper;
    for (const auto& c : contacts) ++gripper[object.bin_of(-(R_W_g * c.normal))];
    double rank = 0.0;
    for (const auto& [bin, n] : gripper) {
        const double have = object.count(bin);
        if (have < 1.0 || have < n) return std::nullopt;
        rank += n * std::log(have);
    }
    return rank;
}

std::vector<OrientationMatch> match_orientations(const NormalHistogram& object,
                                                 const GraspType& type,
                                                 const std::vector<Orientation>& candidates) {
    const auto contacts = type.contacts();
    std::vector<OrientationMatch> kept;
    for (const auto& o : candidates) {
        if (auto rank = rank_orientation(object, contacts, o.R_W_g)) kept.push_back({o, *rank});
    }
    return kept;
}

}  // namespace taskgrasp::grasp
