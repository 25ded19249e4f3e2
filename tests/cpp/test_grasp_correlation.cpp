// The two stage-2a backends against a direct evaluation of the correlation sum.
#include <gtest/gtest.h>

#include <array>
#include <map>
#include <random>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/grasp/correlation.hpp"

using namespace taskgrasp;
using namespace taskgrasp::grasp;

namespace {

VoxelGrid random_grid(std::mt19937& rng, const Eigen::Vector3i& dims, double fill, int max_value) {
    VoxelGrid g(Eigen::Vector3d::Zero(), dims, 0.01);
    std::uniform_real_distribution<double> u(0, 1);
    std::uniform_int_distribution<int> val(1, max_value);
    for (int& v : g.values()) v = u(rng) < fill ? val(rng) : 0;
    return g;
}

GripperKernel random_kernel(std::mt19937& rng, int extent, int positives, int negatives, int penalty) {
    std::uniform_int_distribution<int> off(-extent, extent);
    std::map<std::array<int, 3>, int> cells;
    for (int i = 0; i < positives; ++i) cells[{off(rng), off(rng), off(rng)}] = 1 + i % 3;
    for (int i = 0; i < negatives; ++i) cells[{off(rng), off(rng), off(rng)}] = penalty;
    GripperKernel k;
    for (const auto& [o, v] : cells) {
        const Eigen::Vector3i offset(o[0], o[1], o[2]);
        k.voxels.push_back({offset, v});
        k.extent = k.extent.cwiseMax(offset.cwiseAbs());
        (v > 0 ? k.positive_count : k.negative_count) += 1;
    }
    return k;
}

// C(x) = sum_o K(o) V(x + o), V = 0 outside: the definition, evaluated term by term.
std::vector<std::int64_t> direct(const VoxelGrid& g, const GripperKernel& k) {
    std::vector<std::int64_t> out(static_cast<std::size_t>(g.voxel_count()), 0);
    for (std::int64_t i = 0; i < g.voxel_count(); ++i) {
        const Eigen::Vector3i x = g.voxel_of_linear(i);
        for (const auto& kv : k.voxels) {
            const Eigen::Vector3i y = x + kv.offset;
            if (g.contains(y)) out[i] += static_cast<std::int64_t>(kv.value) * g.at(y);
        }
    }
    return out;
}

}  // namespace

TEST(FftCorrelation, EqualsDirectSumOnRandomIntegerGrids) {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 12; ++trial) {
        const Eigen::Vector3i dims(3 + trial % 5, 4 + trial % 3, 2 + trial % 4);
        const VoxelGrid g = random_grid(rng, dims, 0.4, 4);
        const GripperKernel k = random_kernel(rng, 1 + trial % 3, 6, 4, -7);
        const FftCorrelator fft(g, k.extent);
        EXPECT_EQ(fft.correlate(k), direct(g, k)) << "trial " << trial;
    }
}

TEST(FftCorrelation, PaddingLargerThanKernelChangesNothing) {
    std::mt19937 rng(3);
    const VoxelGrid g = random_grid(rng, {6, 5, 4}, 0.5, 2);
    const GripperKernel k = random_kernel(rng, 2, 5, 3, -255);
    const FftCorrelator tight(g, k.extent), loose(g, k.extent + Eigen::Vector3i(5, 3, 7));
    EXPECT_EQ(tight.correlate(k), loose.correlate(k));
}

TEST(FftCorrelation, KernelBeyondPaddingIsRejected) {
    VoxelGrid g(Eigen::Vector3d::Zero(), {4, 4, 4}, 0.01);
    GripperKernel k;
    k.voxels.push_back({Eigen::Vector3i(3, 0, 0), 1});
    k.extent = {3, 0, 0};
    const FftCorrelator fft(g, Eigen::Vector3i(1, 1, 1));
    EXPECT_THROW(fft.correlate(k), InvalidInput);
}

TEST(SparseCorrelation, SameCandidatesAsFftOnRandomGrids) {
    std::mt19937 rng(11);
    std::size_t total = 0;
    for (int trial = 0; trial < 20; ++trial) {
        const Eigen::Vector3i dims(5 + trial % 4, 6 + trial % 5, 4 + trial % 3);
        const VoxelGrid g = random_grid(rng, dims, 0.15 + 0.02 * trial, 1 + trial % 3);
        const GripperKernel k = random_kernel(rng, 1 + trial % 3, 4 + trial % 5, trial % 7, trial % 2 ? -255 : -2);
        const FftCorrelator fft(g, k.extent);
        const SparseCorrelator sparse(g, k.extent);
        for (std::int64_t threshold : {1, 2, 3, 5}) {
            const auto a = fft.candidates(k, threshold);
            const auto b = sparse.candidates(k, threshold);
            EXPECT_EQ(a, b) << "trial " << trial << " threshold " << threshold;
            total += a.size();
        }
        // With contact paths (each positive voxel its own contact) the contact filter applies
        // alike: the filtered candidates are the unfiltered ones where every path touches.
        GripperKernel kc = k;
        for (const auto& kv : k.voxels) {
            if (kv.value > 0) kc.contact_paths.push_back({kv.offset});
        }
        const auto all = fft.candidates(kc, 1);
        const auto a = fft.candidates(kc, 1, true);
        EXPECT_EQ(a, sparse.candidates(kc, 1, true)) << "trial " << trial;
        std::vector<Candidate> expected;
        for (const auto& c : all) {
            if (every_contact_touches(g, kc, g.voxel_of_linear(c.voxel))) expected.push_back(c);
        }
        EXPECT_EQ(a, expected);
    }
    EXPECT_GT(total, 100u);  // the comparison is not between empty lists
}

TEST(SparseCorrelation, NegativeObjectValuesAreRejected) {
    VoxelGrid g(Eigen::Vector3d::Zero(), {2, 2, 2}, 0.01);
    g.at({1, 1, 1}) = -1;
    EXPECT_THROW((SparseCorrelator{g, Eigen::Vector3i(1, 1, 1)}), InvalidInput);
}

TEST(CorrelationBackend, NamesRoundTripAndUnknownIsTyped) {
    EXPECT_EQ(backend_from_name(backend_name(Backend::Fft)), Backend::Fft);
    EXPECT_EQ(backend_from_name(backend_name(Backend::Sparse)), Backend::Sparse);
    EXPECT_THROW(backend_from_name("gpu"), UnknownName);
}

TEST(SparseCorrelation, KernelBeyondPaddingIsRejected) {
    VoxelGrid g(Eigen::Vector3d::Zero(), {4, 4, 4}, 0.01);
    g.at({1, 1, 1}) = 1;
    GripperKernel k;
    k.voxels.push_back({Eigen::Vector3i(0, 0, 3), 1});
    k.extent = {0, 0, 3};
    const SparseCorrelator sparse(g, Eigen::Vector3i(2, 2, 2));
    EXPECT_THROW(sparse.candidates(k, 1), InvalidInput);
}

TEST(Correlation, ThresholdBelowOneIsRejectedByBoth) {
    VoxelGrid g(Eigen::Vector3d::Zero(), {3, 3, 3}, 0.01);
    g.at({1, 1, 1}) = 1;
    GripperKernel k;
    k.voxels.push_back({Eigen::Vector3i(1, 0, 0), 1});
    k.extent = {1, 0, 0};
    EXPECT_THROW(FftCorrelator(g, k.extent).candidates(k, 0), InvalidInput);
    EXPECT_THROW(SparseCorrelator(g, k.extent).candidates(k, 0), InvalidInput);
}
