#include "taskgrasp/grasp/voxel_grid.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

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

// Samples at the midpoints of n equal pieces of [t0, t1], never at the ends: an end that falls on
// a voxel boundary (5.5 cm at 1 cm voxels) would otherwise round outwards and lengthen the
// segment by a voxel, letting a gripper with an 11 cm opening take 13 cm objects.
void sample_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& dir, double t0, double t1,
                    double step, const Eigen::Matrix3d& R, double res,
                    std::vector<Eigen::Vector3i>& out) {
    const int n = std::max(1, static_cast<int>(std::ceil((t1 - t0) / step)));
    for (int i = 0; i < n; ++i) out.push_back(offset_of(a + (t0 + (t1 - t0) * (i + 0.5) / n) * dir, R, res));
}

// A constraint box grown by half a voxel (less a hair, so that an axis-aligned box marks the
// voxels it fills and not those it only touches); a voxel belongs to the box when its centre is
// inside, which also gives a box thinner than a voxel one layer.
struct GrownBox {
    Eigen::Vector3d lo, hi;
    GrownBox(const ConstraintBox& b, double res)
        : lo(b.min.array() - (res / 2 - 1e-9)), hi(b.max.array() + (res / 2 - 1e-9)) {}
    bool contains_g(const Eigen::Vector3d& q) const { return (q.array() >= lo.array()).all() && (q.array() <= hi.array()).all(); }
};

bool in_any_box(const Eigen::Vector3i& o, const std::vector<GrownBox>& boxes, const Eigen::Matrix3d& R,
                double res, std::size_t count) {
    const Eigen::Vector3d q = R.transpose() * (o.cast<double>() * res);
    for (std::size_t i = 0; i < count; ++i) {
        if (boxes[i].contains_g(q)) return true;
    }
    return false;
}

// The voxels of box `which` as runs along x, found row by row: the centre line of a row of
// voxels enters and leaves the box once, so the voxels in between are one run, found without
// testing each. Voxels already in an earlier box are skipped (splitting the run), so the boxes'
// voxels are disjoint.
void rasterise_box(const std::vector<GrownBox>& boxes, std::size_t which, const Eigen::Matrix3d& R, double res,
                   int value, std::vector<KernelRun>& out) {
    const Eigen::Vector3d lo = boxes[which].lo, hi = boxes[which].hi;
    Eigen::Vector3d wmin = Eigen::Vector3d::Constant(1e300), wmax = Eigen::Vector3d::Constant(-1e300);
    for (int i = 0; i < 8; ++i) {
        const Eigen::Vector3d c((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
        const Eigen::Vector3d w = R * c;
        wmin = wmin.cwiseMin(w);
        wmax = wmax.cwiseMax(w);
    }
    const Eigen::Vector3d d = R.row(0).transpose();  // x of W seen in the box frame
    for (int oz = int(std::floor(wmin.z() / res)); oz <= int(std::ceil(wmax.z() / res)); ++oz) {
        for (int oy = int(std::floor(wmin.y() / res)); oy <= int(std::ceil(wmax.y() / res)); ++oy) {
            const Eigen::Vector3d q0 = R.transpose() * Eigen::Vector3d(0.0, oy * res, oz * res);
            double t0 = -1e300, t1 = 1e300;
            for (int a = 0; a < 3 && t0 <= t1; ++a) {
                if (std::abs(d[a]) < 1e-12) {
                    if (q0[a] < lo[a] || q0[a] > hi[a]) t0 = 1e300;
                    continue;
                }
                double ta = (lo[a] - q0[a]) / d[a], tb = (hi[a] - q0[a]) / d[a];
                if (ta > tb) std::swap(ta, tb);
                t0 = std::max(t0, ta);
                t1 = std::min(t1, tb);
            }
            if (t0 > t1) continue;
            const int x0 = int(std::ceil(t0 / res - 1e-9)), x1 = int(std::floor(t1 / res + 1e-9));
            for (int ox = x0; ox <= x1; ++ox) {
                const Eigen::Vector3i o(ox, oy, oz);
                if (which > 0 && in_any_box(o, boxes, R, res, which)) continue;
                KernelRun* last = out.empty() ? nullptr : &out.back();
                if (last && last->offset.y() == oy && last->offset.z() == oz && last->offset.x() + last->length == ox) {
                    ++last->length;
                } else {
                    out.push_back({o, 1, value});
                }
            }
        }
    }
}

// Runs nearest the grasp centre first: the sparse backend checks them in this order and stops at
// the first that rules a position out.
void sort_nearest_first(std::vector<KernelRun>& runs) {
    auto nearest = [](const KernelRun& r) {
        // |o|^2 over the run is smallest at the x closest to 0.
        const int x = std::clamp(0, r.offset.x(), r.offset.x() + r.length - 1);
        return x * x + r.offset.y() * r.offset.y() + r.offset.z() * r.offset.z();
    };
    std::stable_sort(runs.begin(), runs.end(), [&](const KernelRun& a, const KernelRun& b) { return nearest(a) < nearest(b); });
}

std::vector<std::int64_t> sorted_unique(std::vector<std::int64_t> v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    return v;
}

}  // namespace

GripperKernel make_kernel(const GraspType& type, const Eigen::Matrix3d& R_W_g, double resolution,
                          int penalty) {
    if (!(resolution > 0.0) || !std::isfinite(resolution)) {
        throw InvalidInput("kernel resolution must be a positive distance in m");
    }
    if (penalty >= 0) throw InvalidInput("kernel penalty must be negative (thesis: -255)");
    const double seg_step = resolution / 4.0;
    std::vector<GrownBox> boxes;
    for (const auto& b : type.constraints) boxes.emplace_back(b, resolution);
    auto in_box = [&](const Eigen::Vector3i& o) { return in_any_box(o, boxes, R_W_g, resolution, boxes.size()); };

    std::vector<std::int64_t> positives, spacing;
    GripperKernel k;
    for (const auto& c : type.contacts()) {
        std::vector<Eigen::Vector3i> path;
        sample_segment(c.start, c.direction, 0.0, c.length, seg_step, R_W_g, resolution, path);
        std::vector<Eigen::Vector3i> ordered;
        for (const auto& o : path) {
            // A contact voxel inside a constraint box is not a place the contact can touch.
            if (in_box(o) || (!ordered.empty() && ordered.back() == o)) continue;
            ordered.push_back(o);
            positives.push_back(pack(o));
        }
        k.contact_paths.push_back(std::move(ordered));
        if (c.spacing > 0) {
            std::vector<Eigen::Vector3i> gap;
            sample_segment(c.start, c.direction, -c.spacing, 0.0, seg_step, R_W_g, resolution, gap);
            for (const auto& o : gap) spacing.push_back(pack(o));
        }
    }
    // Priority where samples share a voxel: constraint boxes (the hand's body) > contacts >
    // spacing. A contact's open end and its spacing meet in one voxel; giving it to the contact
    // keeps the full width range (an 11 cm object must still fit an 11 cm opening).
    positives = sorted_unique(std::move(positives));
    spacing = sorted_unique(std::move(spacing));
    std::vector<KernelRun> runs;
    for (std::int64_t key : spacing) {
        const Eigen::Vector3i o = unpack(key);
        if (!std::binary_search(positives.begin(), positives.end(), key) && !in_box(o)) runs.push_back({o, 1, penalty});
    }
    for (std::size_t b = 0; b < boxes.size(); ++b) rasterise_box(boxes, b, R_W_g, resolution, penalty, runs);
    sort_nearest_first(runs);

    for (std::int64_t key : positives) {
        const Eigen::Vector3i o = unpack(key);
        k.voxels.push_back({o, 1});
        k.extent = k.extent.cwiseMax(o.cwiseAbs());
    }
    for (const auto& r : runs) {
        for (int i = 0; i < r.length; ++i) {
            const Eigen::Vector3i o = r.offset + Eigen::Vector3i(i, 0, 0);
            k.voxels.push_back({o, r.value});
            k.extent = k.extent.cwiseMax(o.cwiseAbs());
            ++k.negative_count;
        }
    }
    k.positive_count = static_cast<int>(positives.size());
    k.runs = std::move(runs);
    return k;
}

std::vector<KernelRun> negative_runs(const std::vector<KernelVoxel>& voxels) {
    std::vector<KernelVoxel> neg;
    for (const auto& kv : voxels) {
        if (kv.value < 0) neg.push_back(kv);
    }
    std::sort(neg.begin(), neg.end(), [](const KernelVoxel& a, const KernelVoxel& b) {
        return std::tie(a.value, a.offset.z(), a.offset.y(), a.offset.x()) <
               std::tie(b.value, b.offset.z(), b.offset.y(), b.offset.x());
    });
    std::vector<KernelRun> runs;
    for (const auto& kv : neg) {
        KernelRun* last = runs.empty() ? nullptr : &runs.back();
        if (last && last->value == kv.value && last->offset.y() == kv.offset.y() && last->offset.z() == kv.offset.z() &&
            last->offset.x() + last->length == kv.offset.x()) {
            ++last->length;
        } else {
            runs.push_back({kv.offset, 1, kv.value});
        }
    }
    sort_nearest_first(runs);
    return runs;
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
