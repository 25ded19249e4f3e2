#include "taskgrasp/registration/planar_search.hpp"

#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <string>
#include <vector>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/threads.hpp"

namespace taskgrasp::registration {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kSectors = 8;       // horizontal normal sectors of 45 deg
constexpr int kUp = 8, kDown = 9;  // normals within ~45 deg of +z / -z
constexpr double kVertical = 0.7071;

int normal_bin(const Eigen::Vector3d& n) {
    if (n.z() > kVertical) return kUp;
    if (n.z() < -kVertical) return kDown;
    const double a = std::atan2(n.y(), n.x()) + kPi;  // [0, 2 pi]
    return static_cast<int>(std::floor(a / (2.0 * kPi / kSectors))) % kSectors;
}

// The bins a target normal accepts: its own and, for horizontal ones, the two neighbouring
// sectors, so that a rotation of up to a sector still matches.
std::uint16_t accepted_bins(int bin) {
    if (bin >= kSectors) return static_cast<std::uint16_t>(1u << bin);
    return static_cast<std::uint16_t>((1u << bin) | (1u << ((bin + 1) % kSectors)) |
                                      (1u << ((bin + kSectors - 1) % kSectors)));
}

void check_positive(double v, const char* name) {
    if (!(std::isfinite(v) && v > 0.0))
        throw InvalidInput(std::string("PlanarSearchParams.") + name + " must be finite and > 0, got " +
                           std::to_string(v));
}

// A dense grid over the target's bounding box (padded by the radius) whose cells hold the
// accepted normal bins of every target point within `radius` (high 16 bits) and within half of
// it (low 16 bits). A source point scores 1 for a match at the radius and 1 more at half of it:
// with the radius alone, a small object's score is flat over a few degrees of yaw.
struct ScoreGrid {
    Eigen::Vector3d origin;
    double cell = 0.0;
    Eigen::Vector3i dims;
    std::vector<std::uint32_t> bins;

    long index(const Eigen::Vector3d& p) const {
        const Eigen::Vector3d q = (p - origin) / cell;
        const long x = static_cast<long>(std::floor(q.x()));
        const long y = static_cast<long>(std::floor(q.y()));
        const long z = static_cast<long>(std::floor(q.z()));
        if (x < 0 || y < 0 || z < 0 || x >= dims.x() || y >= dims.y() || z >= dims.z()) return -1;
        return (x * dims.y() + y) * dims.z() + z;
    }
};

ScoreGrid build_grid(const PointCloud& target, double cell, double radius) {
    ScoreGrid g;
    g.cell = cell;
    const Eigen::Vector3d lo = target.points.colwise().minCoeff().transpose();
    const Eigen::Vector3d hi = target.points.colwise().maxCoeff().transpose();
    g.origin = lo - Eigen::Vector3d::Constant(radius + cell);
    const Eigen::Vector3d extent = hi - lo + Eigen::Vector3d::Constant(2.0 * (radius + cell));
    g.dims = (extent / cell).array().ceil().cast<int>() + 1;
    const double cells = static_cast<double>(g.dims.x()) * g.dims.y() * g.dims.z();
    if (cells > 2.0e8)
        throw ResourceLimit("planar_search: the target spans " + std::to_string(cells) +
                            " cells of " + std::to_string(cell) + " m (limit 2e8); crop it or use a coarser offset_step");
    g.bins.assign(static_cast<std::size_t>(cells), 0);
    const int reach = static_cast<int>(std::ceil(radius / cell));
    for (Eigen::Index i = 0; i < target.points.rows(); ++i) {
        const Eigen::Vector3d p = target.points.row(i).transpose();
        const std::uint16_t mask = accepted_bins(normal_bin(target.normals.row(i).transpose()));
        for (int dx = -reach; dx <= reach; ++dx)
            for (int dy = -reach; dy <= reach; ++dy)
                for (int dz = -reach; dz <= reach; ++dz) {
                    const double d2 = (dx * dx + dy * dy + dz * dz) * cell * cell;
                    if (d2 > radius * radius) continue;
                    const long k = g.index(p + cell * Eigen::Vector3d(dx, dy, dz));
                    if (k < 0) continue;
                    std::uint32_t bits = static_cast<std::uint32_t>(mask) << 16;
                    if (4.0 * d2 <= radius * radius) bits |= mask;
                    g.bins[static_cast<std::size_t>(k)] |= bits;
                }
    }
    return g;
}

}  // namespace

void PlanarSearchParams::validate() const {
    check_positive(max_offset, "max_offset");
    check_positive(offset_step, "offset_step");
    check_positive(yaw_step, "yaw_step");
    check_positive(radius, "radius");
    if (!(std::isfinite(max_yaw) && max_yaw >= 0.0 && max_yaw <= kPi))
        throw InvalidInput("PlanarSearchParams.max_yaw must be in [0, pi], got " + std::to_string(max_yaw));
    if (max_offset / offset_step > 1000.0 || max_yaw / yaw_step > 1000.0)
        throw ResourceLimit("PlanarSearchParams: more than 1000 steps each side of the window; "
                            "use coarser steps");
    if (threads < 0) throw InvalidInput("PlanarSearchParams.threads must be >= 0");
}

PlanarSearchResult planar_search(const PointCloud& source, const PointCloud& target,
                                 const PlanarSearchParams& params) {
    params.validate();
    source.validate("planar_search source", /*require_normals=*/true);
    target.validate("planar_search target", /*require_normals=*/true);
    const double cell = params.offset_step;
    const ScoreGrid grid = build_grid(target, cell, params.radius);

    const Eigen::Vector3d centroid = source.points.colwise().mean().transpose();
    const int n_off = static_cast<int>(std::floor(params.max_offset / cell + 1e-9));
    const int n_yaw = static_cast<int>(std::floor(params.max_yaw / params.yaw_step + 1e-9));
    const int side = 2 * n_off + 1;
    const int yaws = 2 * n_yaw + 1;
    const Eigen::Index n = source.points.rows();

    // Per yaw: the rotated points' cells at zero offset, then every offset is a shift of the
    // cell indices by whole cells (the offset step is the grid's cell), counted in one pass.
    std::vector<int> best_score(yaws, -1), best_dx(yaws, 0), best_dy(yaws, 0);
    const int threads = resolve_threads(params.threads);
#pragma omp parallel for num_threads(threads) schedule(dynamic)
    for (int iy = 0; iy < yaws; ++iy) {
        const double yaw = (iy - n_yaw) * params.yaw_step;
        const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        std::vector<int> counts(static_cast<std::size_t>(side) * side, 0);
        for (Eigen::Index i = 0; i < n; ++i) {
            const Eigen::Vector3d p = R * (source.points.row(i).transpose() - centroid) + centroid;
            const std::uint32_t bit = 1u << normal_bin(R * source.normals.row(i).transpose());
            const Eigen::Vector3d q = (p - grid.origin) / cell;
            const long cx = static_cast<long>(std::floor(q.x()));
            const long cy = static_cast<long>(std::floor(q.y()));
            const long cz = static_cast<long>(std::floor(q.z()));
            if (cz < 0 || cz >= grid.dims.z()) continue;
            for (int dx = -n_off; dx <= n_off; ++dx) {
                const long x = cx + dx;
                if (x < 0 || x >= grid.dims.x()) continue;
                const std::uint32_t* column = grid.bins.data() + (x * grid.dims.y()) * grid.dims.z() + cz;
                int* row = counts.data() + static_cast<std::size_t>(dx + n_off) * side;
                for (int dy = -n_off; dy <= n_off; ++dy) {
                    const long y = cy + dy;
                    if (y < 0 || y >= grid.dims.y()) continue;
                    const std::uint32_t cell_bits = column[y * grid.dims.z()];
                    row[dy + n_off] += ((cell_bits >> 16) & bit ? 1 : 0) + (cell_bits & bit ? 1 : 0);
                }
            }
        }
        for (int a = 0; a < side; ++a)
            for (int b = 0; b < side; ++b) {
                const int s = counts[static_cast<std::size_t>(a) * side + b];
                const int moved = std::abs(a - n_off) + std::abs(b - n_off);
                const int best_moved = std::abs(best_dx[iy]) + std::abs(best_dy[iy]);
                if (s > best_score[iy] || (s == best_score[iy] && moved < best_moved)) {
                    best_score[iy] = s;
                    best_dx[iy] = a - n_off;
                    best_dy[iy] = b - n_off;
                }
            }
    }

    PlanarSearchResult r;
    r.points = static_cast<int>(n);
    r.hypotheses = static_cast<long>(yaws) * side * side;
    int best = 0;
    auto moved = [&](int iy) { return std::abs(iy - n_yaw) + std::abs(best_dx[iy]) + std::abs(best_dy[iy]); };
    for (int iy = 1; iy < yaws; ++iy)
        if (best_score[iy] > best_score[best] ||
            (best_score[iy] == best_score[best] && moved(iy) < moved(best)))
            best = iy;
    r.score = best_score[best];
    r.yaw = (best - n_yaw) * params.yaw_step;
    r.offset = Eigen::Vector2d(best_dx[best] * cell, best_dy[best] * cell);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(r.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    r.T_target_source = Pose::Identity();
    r.T_target_source.linear() = R;
    r.T_target_source.translation() = centroid - R * centroid + Eigen::Vector3d(r.offset.x(), r.offset.y(), 0.0);
    return r;
}

}  // namespace taskgrasp::registration
