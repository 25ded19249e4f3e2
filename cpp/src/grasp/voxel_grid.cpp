#include "taskgrasp/grasp/voxel_grid.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "taskgrasp/core/error.hpp"

namespace taskgrasp::grasp {

VoxelGrid::VoxelGrid(const Eigen::Vector3d& min_W, const Eigen::Vector3i& dims, double resolution)
    : min_(min_W), dims_(dims), res_(resolution) {
    if (!min_W.allFinite()) throw InvalidInput("voxel grid corner must be finite");
    if (!(resolution > 0.0) || !std::isfinite(resolution)) {
        throw InvalidInput("voxel resolution must be a positive distance in m");
    }
    if ((dims.array() < 1).any()) throw InvalidInput("voxel grid needs at least one voxel per axis");
    values_.assign(static_cast<std::size_t>(dims.x()) * dims.y() * dims.z(), 0);
}

Eigen::Vector3i VoxelGrid::voxel_of_linear(std::int64_t i) const {
    const std::int64_t nx = dims_.x(), ny = dims_.y();
    return {static_cast<int>(i % nx), static_cast<int>((i / nx) % ny), static_cast<int>(i / (nx * ny))};
}

Eigen::Vector3i VoxelGrid::voxel_of(const Eigen::Vector3d& p_W) const {
    const Eigen::Vector3d f = ((p_W - min_) / res_).array().floor();
    return f.cast<int>();
}

Eigen::Vector3d VoxelGrid::center_of(const Eigen::Vector3i& v) const {
    return min_ + (v.cast<double>().array() + 0.5).matrix() * res_;
}

std::size_t VoxelGrid::mark_points(const Points& points_W) {
    std::size_t outside = 0;
    for (Eigen::Index i = 0; i < points_W.rows(); ++i) {
        const Eigen::Vector3i v = voxel_of(points_W.row(i).transpose());
        if (contains(v)) {
            at(v) = 1;
        } else {
            ++outside;
        }
    }
    return outside;
}

Eigen::Vector3i grid_dims(const Eigen::Vector3d& size, double resolution, std::int64_t max_voxels) {
    if (!size.allFinite() || (size.array() <= 0).any()) {
        throw InvalidInput("voxel grid box size must be positive and finite (m)");
    }
    if (!(resolution > 0.0) || !std::isfinite(resolution)) {
        throw InvalidInput("voxel resolution must be a positive distance in m");
    }
    const Eigen::Vector3d n = (size / resolution).array().ceil();
    const double total = n.prod();
    if (total > static_cast<double>(max_voxels)) {
        throw ResourceLimit("a " + std::to_string(size.x()) + " x " + std::to_string(size.y()) +
                            " x " + std::to_string(size.z()) + " m grid at " +
                            std::to_string(resolution) + " m needs " +
                            std::to_string(static_cast<long long>(total)) +
                            " voxels, more than the bound of " + std::to_string(max_voxels) +
                            " (raise the memory bound or use a coarser voxel size)");
    }
    return n.cast<int>();
}

namespace {

// Offsets are packed into one integer so that sorting and de-duplicating is cheap; +-2^20
// voxels per axis is far beyond any grid that fits in memory.
constexpr std::int64_t kBias = 1 << 20;
std::int64_t pack(const Eigen::Vector3i& o) {
    return ((o.z() + kBias) << 42) | ((o.y() + kBias) << 21) | (o.x() + kBias);
}
Eigen::Vector3i unpack(std::int64_t k) {
    const std::int64_t mask = (1 << 21) - 1;
    return {static_cast<int>((k & mask) - kBias), static_cast<int>(((k >> 21) & mask) - kBias),
            static_cast<int>(((k >> 42) & mask) - kBias)};
}

Eigen::Vector3i offset_of(const Eigen::Vector3d& p_g, const Eigen::Matrix3d& R, double res) {
    // The grasp centre sits at a voxel centre, so a model point at R p from it lies in the voxel
    // round(R p / res) away.
    return ((R * p_g) / res).array().round().cast<int>();
}

void sample_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& dir, double t0, double t1,
                    double step, const Eigen::Matrix3d& R, double res,
                    std::vector<Eigen::Vector3i>& out) {
    const int n = std::max(1, static_cast<int>(std::ceil((t1 - t0) / step)));
    for (int i = 0; i <= n; ++i) out.push_back(offset_of(a + (t0 + (t1 - t0) * i / n) * dir, R, res));
}

}  // namespace

GripperKernel make_kernel(const GraspType& type, const Eigen::Matrix3d& R_W_g, double resolution,
                          int penalty) {
    if (!(resolution > 0.0) || !std::isfinite(resolution)) {
        throw InvalidInput("kernel resolution must be a positive distance in m");
    }
    if (penalty >= 0) throw InvalidInput("kernel penalty must be negative (thesis: -255)");
    const double seg_step = resolution / 4.0;
    std::vector<std::int64_t> positives, spacing, boxes;
    GripperKernel k;
    for (const auto& c : type.contacts()) {
        std::vector<Eigen::Vector3i> path;
        sample_segment(c.start, c.direction, 0.0, c.length, seg_step, R_W_g, resolution, path);
        std::vector<Eigen::Vector3i> ordered;
        for (const auto& o : path) {
            if (ordered.empty() || ordered.back() != o) ordered.push_back(o);
            positives.push_back(pack(o));
        }
        k.contact_paths.push_back(std::move(ordered));
        if (c.spacing > 0) {
            std::vector<Eigen::Vector3i> gap;
            sample_segment(c.start, c.direction, -c.spacing, 0.0, seg_step, R_W_g, resolution, gap);
            gap.pop_back();  // the open position itself (t = 0) belongs to the contact
            for (const auto& o : gap) spacing.push_back(pack(o));
        }
    }
    const double box_step = resolution / 2.0;
    for (const auto& b : type.constraints) {
        const Eigen::Vector3d size = b.max - b.min;
        const Eigen::Vector3i n = (size / box_step).array().ceil().cast<int>().max(1);
        for (int z = 0; z <= n.z(); ++z)
            for (int y = 0; y <= n.y(); ++y)
                for (int x = 0; x <= n.x(); ++x) {
                    const Eigen::Vector3d p =
                        b.min + size.cwiseProduct(Eigen::Vector3d(double(x) / n.x(), double(y) / n.y(),
                                                                  double(z) / n.z()));
                    boxes.push_back(pack(offset_of(p, R_W_g, resolution)));
                }
    }
    for (auto* v : {&positives, &spacing, &boxes}) {
        std::sort(v->begin(), v->end());
        v->erase(std::unique(v->begin(), v->end()), v->end());
    }
    // Priority where samples share a voxel: constraint boxes (the hand's body) > contacts >
    // spacing. A contact's open end and its spacing meet in one voxel; giving it to the contact
    // keeps the full width range (an 11 cm object must still fit an 11 cm opening).
    std::vector<std::int64_t> pos, spacing_only, negatives;
    std::set_difference(positives.begin(), positives.end(), boxes.begin(), boxes.end(), std::back_inserter(pos));
    std::set_difference(spacing.begin(), spacing.end(), positives.begin(), positives.end(),
                        std::back_inserter(spacing_only));
    std::set_union(spacing_only.begin(), spacing_only.end(), boxes.begin(), boxes.end(), std::back_inserter(negatives));
    std::vector<std::int64_t> merged;
    std::merge(pos.begin(), pos.end(), negatives.begin(), negatives.end(), std::back_inserter(merged));
    k.voxels.reserve(merged.size());
    std::size_t ip = 0;
    for (std::int64_t key : merged) {
        const bool positive = ip < pos.size() && pos[ip] == key;
        if (positive) ++ip;
        const Eigen::Vector3i o = unpack(key);
        k.voxels.push_back({o, positive ? 1 : penalty});
        k.extent = k.extent.cwiseMax(o.cwiseAbs());
    }
    k.positive_count = static_cast<int>(pos.size());
    k.negative_count = static_cast<int>(negatives.size());
    // A contact voxel inside a constraint box is no longer a place the contact can touch.
    for (auto& path : k.contact_paths) {
        path.erase(std::remove_if(path.begin(), path.end(),
                                  [&](const Eigen::Vector3i& o) {
                                      return std::binary_search(boxes.begin(), boxes.end(), pack(o));
                                  }),
                   path.end());
    }
    return k;
}

double model_radius(const GraspType& type) {
    double r = 0.0;
    for (const auto& c : type.contacts()) {
        r = std::max({r, (c.start - c.spacing * c.direction).norm(),
                      (c.start + c.length * c.direction).norm(), c.start.norm()});
    }
    for (const auto& b : type.constraints) {
        for (int i = 0; i < 8; ++i) {
            const Eigen::Vector3d p((i & 1) ? b.max.x() : b.min.x(), (i & 2) ? b.max.y() : b.min.y(),
                                    (i & 4) ? b.max.z() : b.min.z());
            r = std::max(r, p.norm());
        }
    }
    return r;
}

}  // namespace taskgrasp::grasp
