// Reservoir sampling of pre-grasp clones (thesis 3.6.1, 4.8.2): the pre-grasp is cloned over a
// box of the expected position uncertainty at discrete intervals (a grid of offsets in W,
// axis-aligned: x, y horizontal, z vertical), and a fixed number of clones is kept by reservoir
// sampling (Vitter's algorithm R) with a seeded generator. m.
#pragma once

#include <cstdint>
#include <vector>

#include "taskgrasp/core/types.hpp"

namespace taskgrasp::planning {

struct ReservoirParams {
    Eigen::Vector3d box = Eigen::Vector3d(0.30, 0.30, 0.10);  ///< m, the uncertainty box (4.8.2)
    double spacing = 0.05;  ///< m between clones on each axis
    int keep = 50;          ///< clones kept (4.8.2: 50)
};

/// Throws InvalidInput unless box >= 0 and finite, spacing > 0, keep >= 1.
void check_reservoir(const ReservoirParams& p);

/// Every clone offset: per axis floor(box / spacing) + 1 values centred on 0 at `spacing`
/// (a single 0 when the box edge is below the spacing), x fastest. Throws ResourceLimit beyond
/// 10^6 clones.
std::vector<Eigen::Vector3d> clone_grid(const ReservoirParams& p);

/// Algorithm R: k of the indices 0..n-1, each kept with probability k/n, in increasing order
/// (all of them when n <= k). Deterministic for a seed.
std::vector<std::size_t> reservoir_sample(std::size_t n, std::size_t k, std::uint64_t seed);

/// The kept clone offsets (W, m): reservoir_sample over clone_grid.
std::vector<Eigen::Vector3d> reservoir_clones(const ReservoirParams& p, std::uint64_t seed);

}  // namespace taskgrasp::planning
