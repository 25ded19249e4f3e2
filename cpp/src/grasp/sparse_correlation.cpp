// Sparse backend of the stage-2a correlation: work proportional to the non-zero voxels.
#include <algorithm>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/grasp/correlation.hpp"

namespace taskgrasp::grasp {

SparseCorrelator::SparseCorrelator(const VoxelGrid& object) : grid_(object) {
    const auto& v = object.values();
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (v[i] < 0) throw InvalidInput("the sparse correlation backend needs an object grid >= 0");
        if (v[i] != 0) nonzero_.push_back(static_cast<std::int64_t>(i));
    }
}

std::vector<Candidate> SparseCorrelator::candidates(const GripperKernel& kernel,
                                                    std::int64_t threshold) const {
    const Eigen::Vector3i d = grid_.dims();
    const auto& values = grid_.values();
    // One accumulator per thread, kept all-zero between calls by clearing what was touched, so
    // a call costs what it scatters and not the size of the grid.
    thread_local std::vector<std::int64_t> acc;
    thread_local std::vector<std::int64_t> touched;
    if (acc.size() < values.size()) acc.assign(values.size(), 0);
    touched.clear();

    std::vector<Eigen::Vector3i> surface;
    surface.reserve(nonzero_.size());
    for (std::int64_t i : nonzero_) surface.push_back(grid_.voxel_of_linear(i));
    std::vector<KernelVoxel> negatives;
    for (const auto& kv : kernel.voxels) {
        if (kv.value < 0) {
            negatives.push_back(kv);
            continue;
        }
        // C(x) gets v * V(s) from every object voxel s = x + o.
        for (std::size_t j = 0; j < surface.size(); ++j) {
            const Eigen::Vector3i x = surface[j] - kv.offset;
            if ((x.array() < 0).any() || (x.array() >= d.array()).any()) continue;
            const std::int64_t li = grid_.linear(x);
            if (acc[li] == 0) touched.push_back(li);
            acc[li] += static_cast<std::int64_t>(kv.value) * values[nonzero_[j]];
        }
    }
    // Nearest penalties first: they are the likeliest to hit the object next to the contacts.
    std::sort(negatives.begin(), negatives.end(), [](const KernelVoxel& a, const KernelVoxel& b) {
        return a.offset.squaredNorm() < b.offset.squaredNorm();
    });
    std::vector<Candidate> out;
    for (std::int64_t li : touched) {
        std::int64_t value = acc[li];
        acc[li] = 0;
        if (value < threshold) continue;
        const Eigen::Vector3i x = grid_.voxel_of_linear(li);
        for (const auto& kv : negatives) {
            const Eigen::Vector3i y = x + kv.offset;
            if ((y.array() < 0).any() || (y.array() >= d.array()).any()) continue;
            const int w = values[grid_.linear(y)];
            if (w == 0) continue;
            value += static_cast<std::int64_t>(kv.value) * w;
            if (value < threshold) break;
        }
        if (value >= threshold) out.push_back({li, value});
    }
    std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) { return a.voxel < b.voxel; });
    return out;
}

}  // namespace taskgrasp::grasp
