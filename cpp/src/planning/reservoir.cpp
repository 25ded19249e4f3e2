#include "taskgrasp/planning/reservoir.hpp"

#include <algorithm>
#include <cmath>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/random.hpp"

namespace taskgrasp::planning {

void check_reservoir(const ReservoirParams& p) {
    if (!p.box.allFinite() || (p.box.array() < 0).any() || !(p.spacing > 0) || !std::isfinite(p.spacing) || p.keep < 1) {
        throw InvalidInput("reservoir: box edges finite and >= 0 (m), spacing > 0 (m) and keep >= 1 expected");
    }
}

std::vector<Eigen::Vector3d> clone_grid(const ReservoirParams& p) {
    check_reservoir(p);
    int count[3];
    double total = 1.0;
    for (int a = 0; a < 3; ++a) {
        count[a] = static_cast<int>(std::floor(p.box[a] / p.spacing + 1e-9)) + 1;
        total *= count[a];
    }
    if (total > 1e6) throw ResourceLimit("reservoir: more than 10^6 clones; use a larger spacing");
    std::vector<Eigen::Vector3d> out;
    out.reserve(static_cast<std::size_t>(total));
    for (int k = 0; k < count[2]; ++k) {
        for (int j = 0; j < count[1]; ++j) {
            for (int i = 0; i < count[0]; ++i) {
                const int idx[3] = {i, j, k};
                Eigen::Vector3d o;
                for (int a = 0; a < 3; ++a) o[a] = (idx[a] - 0.5 * (count[a] - 1)) * p.spacing;
                out.push_back(o);
            }
        }
    }
    return out;
}

std::vector<std::size_t> reservoir_sample(std::size_t n, std::size_t k, std::uint64_t seed) {
    std::vector<std::size_t> r;
    r.reserve(std::min(n, k));
    for (std::size_t i = 0; i < n; ++i) {
        if (i < k) {
            r.push_back(i);
            continue;
        }
        // Replace a random slot with probability k / (i + 1).
        const auto j = static_cast<std::size_t>(uniform01(seed, i) * static_cast<double>(i + 1));
        if (j < k) r[j] = i;
    }
    std::sort(r.begin(), r.end());
    return r;
}

std::vector<Eigen::Vector3d> reservoir_clones(const ReservoirParams& p, std::uint64_t seed) {
    const auto grid = clone_grid(p);
    std::vector<Eigen::Vector3d> out;
    for (std::size_t i : reservoir_sample(grid.size(), static_cast<std::size_t>(p.keep), seed)) out.push_back(grid[i]);
    return out;
}

}  // namespace taskgrasp::planning
