// Ray casting against the true scene geometry on Embree 3.
#pragma once

#include <memory>

#include "taskgrasp/sim/scene.hpp"

namespace taskgrasp::sim {

/// Result of casting N rays; row i belongs to ray i.
struct RayHits {
    Eigen::VectorXd distance;   ///< m along the unit direction; +inf for a miss
    Points point;               ///< hit point in W (NaN for a miss)
    Points normal;              ///< true outward unit normal of the face hit, W (NaN for a miss)
    Eigen::VectorXi element_id; ///< Scene element id of the hit, -1 for a miss
    std::size_t hits = 0;       ///< number of rays that hit
};

/// Immutable acceleration structure over every element of a scene. Thread-safe to query.
class RayCaster {
   public:
    /// Builds the Embree scene (robust mode, so rays through shared edges cannot leak).
    explicit RayCaster(const Scene& scene);
    ~RayCaster();
    RayCaster(const RayCaster&) = delete;
    RayCaster& operator=(const RayCaster&) = delete;
    RayCaster(RayCaster&&) noexcept;
    RayCaster& operator=(RayCaster&&) noexcept;

    /// Casts rays from `origins` (N,3, W, m) along `directions` (N,3, W; normalised here),
    /// reporting the first hit with distance in [t_min, t_max]. Uses `threads` threads (0 =
    /// resolve_threads(0)). Throws InvalidInput for mismatched sizes, non-finite values, zero
    /// directions, or t_min < 0 or t_max <= t_min.
    RayHits cast(const Points& origins, const Points& directions, double t_min, double t_max,
                 int threads = 0) const;

    /// Number of triangles in the acceleration structure.
    std::size_t num_triangles() const;

   private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace taskgrasp::sim
