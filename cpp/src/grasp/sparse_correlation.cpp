// Sparse backend of the stage-2a correlation: work proportional to the non-zero voxels.
#include <algorithm>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/grasp/correlation.hpp"

namespace taskgrasp::grasp {

std::size_t SparseCorrelator::bytes_for(const Eigen::Vector3i& dims, const Eigen::Vector3i& e) {
    const Eigen::Vector3i p = dims + 2 * e;
    return sizeof(std::int32_t) * static_cast<std::size_t>(p.x() + 1) * p.y() * p.z();
}

SparseCorrelator::SparseCorrelator(const VoxelGrid& object, const Eigen::Vector3i& max_extent)
    : grid_(object), extent_(max_extent) {
    if ((max_extent.array() < 0).any()) throw InvalidInput("kernel extent must be >= 0 voxels");
    padded_ = object.dims() + 2 * max_extent;
    const std::size_t row = static_cast<std::size_t>(padded_.x()) + 1;
    prefix_.assign(row * padded_.y() * padded_.z(), 0);
    const auto& v = object.values();
    std::int64_t total = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (v[i] < 0) throw InvalidInput("the sparse correlation backend needs an object grid >= 0");
        total += v[i];
        max_value_ = std::max<std::int64_t>(max_value_, v[i]);
        if (v[i] == 0) continue;
        const Eigen::Vector3i x = object.voxel_of_linear(static_cast<std::int64_t>(i));
        surface_.push_back({x.x(), x.y(), x.z(), v[i], static_cast<std::int64_t>(i)});
        const Eigen::Vector3i q = x + extent_;
        prefix_[(q.y() + static_cast<std::size_t>(padded_.y()) * q.z()) * row + q.x() + 1] = v[i];
    }
    // 32-bit prefix sums halve the memory the penalty look-ups walk; a row's sum is at most the
    // grid's total.
    if (total > 2147483647LL) throw InvalidInput("object grid values too large for the sparse backend");
    for (std::size_t r = 0; r < prefix_.size(); r += row) {
        for (std::size_t x = 1; x < row; ++x) prefix_[r + x] += prefix_[r + x - 1];
    }
}

std::vector<Candidate> SparseCorrelator::candidates(const GripperKernel& kernel, std::int64_t threshold,
                                                    bool require_contacts) const {
    // Positions no positive voxel reaches are never visited, so a threshold <= 0 (which they
    // could meet) is not supported.
    if (threshold < 1) throw InvalidInput("candidate threshold must be >= 1 (the number of contacts)");
    if ((kernel.extent.array() > extent_.array()).any()) {
        throw InvalidInput("gripper kernel reaches further than the sparse grid was padded for");
    }
    const Eigen::Vector3i d = grid_.dims();
    const auto& values = grid_.values();
    // One accumulator per thread, kept all-zero between calls by clearing what was touched, so
    // a call costs what it scatters and not the size of the grid.
    struct Touched {
        std::int64_t linear;
        int x, y, z;
    };
    // 32-bit sums halve the memory traffic of the scatter; the sum of the positive kernel values
    // times the largest object value bounds every accumulated value.
    thread_local std::vector<std::int32_t> acc;
    thread_local std::vector<Touched> touched;
    if (acc.size() < values.size()) acc.assign(values.size(), 0);
    touched.clear();

    std::int64_t positive_sum = 0;
    for (const auto& kv : kernel.voxels) positive_sum += std::max(kv.value, 0);
    if (positive_sum * max_value_ > 2147483647LL) throw InvalidInput("kernel and object values too large for the sparse backend");
    const int nx = d.x(), ny = d.y(), nz = d.z();
    for (const auto& kv : kernel.voxels) {
        if (kv.value < 0) continue;
        // C(x) gets v * V(s) from every object voxel s = x + o.
        const int ox = kv.offset.x(), oy = kv.offset.y(), oz = kv.offset.z();
        const std::int64_t o_lin = grid_.linear(kv.offset);
        for (const SurfaceVoxel& sv : surface_) {
            const int x = sv.x - ox, y = sv.y - oy, z = sv.z - oz;
            if (static_cast<unsigned>(x) >= static_cast<unsigned>(nx) ||
                static_cast<unsigned>(y) >= static_cast<unsigned>(ny) ||
                static_cast<unsigned>(z) >= static_cast<unsigned>(nz)) {
                continue;
            }
            const std::int64_t li = sv.linear - o_lin;
            if (acc[li] == 0) touched.push_back({li, x, y, z});
            acc[li] += kv.value * sv.value;
        }
    }
    // Penalty runs as (start, end) offsets into the prefix sums, nearest the centre first so the
    // check below usually stops after a few.
    const std::vector<KernelRun> made = kernel.runs.empty() ? negative_runs(kernel.voxels) : std::vector<KernelRun>{};
    const std::vector<KernelRun>& runs = kernel.runs.empty() ? made : kernel.runs;
    const std::int64_t row = padded_.x() + 1, rows_y = padded_.y();
    // Contact paths as prefix offsets too: one voxel's value is a difference of neighbours.
    std::vector<std::vector<std::int64_t>> paths;
    if (require_contacts) {
        for (const auto& path : kernel.contact_paths) {
            paths.emplace_back();
            for (const auto& o : path) paths.back().push_back((o.y() + rows_y * o.z()) * row + o.x());
        }
    }
    auto touches_every_contact = [&](std::int64_t base) {
        for (const auto& path : paths) {
            bool hit = false;
            for (std::int64_t off : path) {
                const auto i = static_cast<std::size_t>(base + off);
                if (prefix_[i + 1] != prefix_[i]) {
                    hit = true;
                    break;
                }
            }
            if (!hit) return false;
        }
        return true;
    };
    struct Span {
        std::int64_t first, last;  // prefix indices: sum = prefix[last] - prefix[first]
        int value;
    };
    std::vector<Span> spans;
    spans.reserve(runs.size());
    for (const auto& r : runs) {
        const std::int64_t start = (r.offset.y() + rows_y * r.offset.z()) * row + r.offset.x();
        spans.push_back({start, start + r.length, r.value});
    }
    std::vector<Candidate> out;
    for (const Touched& t : touched) {
        const std::int64_t li = t.linear;
        std::int64_t value = acc[li];
        acc[li] = 0;
        if (value < threshold) continue;
        const std::int64_t base = (t.y + extent_.y() + rows_y * (t.z + extent_.z())) * row + t.x + extent_.x();
        if (require_contacts && !touches_every_contact(base)) continue;
        for (const auto& sp : spans) {
            const std::int64_t w = prefix_[static_cast<std::size_t>(base + sp.last)] -
                                   prefix_[static_cast<std::size_t>(base + sp.first)];
            if (w == 0) continue;
            value += static_cast<std::int64_t>(sp.value) * w;
            if (value < threshold) break;
        }
        if (value >= threshold) out.push_back({li, value});
    }
    std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) { return a.voxel < b.voxel; });
    return out;
}

}  // namespace taskgrasp::grasp
