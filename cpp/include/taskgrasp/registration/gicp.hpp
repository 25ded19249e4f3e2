// Generalized ICP (Segal, Haehnel, Thrun 2009) with the two correspondence searches of thesis
// section 3.5: GICP_3P (nearest neighbour in xyz) and GICP_6P (nearest neighbour of the 6D
// feature (x, y, z, s n_x, s n_y, s n_z), the source normals rotated by the current estimate in
// every iteration). Parameters of appendix B. PCL-free header.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "taskgrasp/core/enum_names.hpp"
#include "taskgrasp/core/point_cloud.hpp"
#include "taskgrasp/registration/quality.hpp"

namespace taskgrasp::registration {

/// How correspondences are found (thesis 3.5).
enum class Method {
    kGicp3P,  ///< nearest target point in xyz
    kGicp6P,  ///< nearest target (point, scale * normal) in 6D; both clouds need normals
};


inline constexpr EnumNames<Method, 2> kMethodNames{{
    {Method::kGicp3P, "gicp3p"},
    {Method::kGicp6P, "gicp6p"},
}};
static_assert(names_complete(kMethodNames));

inline const char* to_string(Method method) { return enum_name(kMethodNames, method); }
/// Parses "gicp3p" / "gicp6p"; throws UnknownName listing both.
Method method_from_string(const std::string& name);

/// Which distance of a GICP_6P pair is compared with max_correspondence_distance.
enum class Gate {
    kXyz,      ///< the xyz distance (d_max in metres, as in GICP_3P)
    kFeature,  ///< the 6D feature distance (also rejects pairs whose normals disagree)
};

inline constexpr EnumNames<Gate, 2> kGateNames{{
    {Gate::kXyz, "xyz"},
    {Gate::kFeature, "feature"},
}};
static_assert(names_complete(kGateNames));

/// GICP parameters; distances in m. Defaults: appendix B (max 200 iterations, max
/// correspondence 0.125 m, transformation epsilon 1e-10, fitness epsilon 1e-3, 6D scale 1.0)
/// and PCL's GICP (k = 20 neighbours and epsilon 1e-3 for the plane covariances).
struct GicpParams {
    Method method = Method::kGicp6P;
    /// Outer iterations (correspondence search + pose optimisation), >= 1.
    int max_iterations = 200;
    /// A correspondence is used when its distance is at most this (m), > 0: the xyz distance
    /// in GICP_3P; in GICP_6P the distance that `gate` names.
    double max_correspondence_distance = 0.125;
    /// Converged when the last iteration's pose increment has squared translation <= this
    /// (m^2) and rotation angle a with cos(a) >= 1 - this (PCL's ICP semantics), >= 0.
    double transformation_epsilon = 1e-10;
    /// Converged when the fitness changed by less than this fraction of its previous value
    /// between two iterations (PCL's relative MSE criterion), >= 0.
    double fitness_epsilon = 1e-3;
    /// Weight s of the normal in the 6D feature (GICP_6P), >= 0 and finite (m per unit normal).
    double normal_scale = 1.0;
    /// GICP_6P only. Default: the 6D distance, as PCL's GICP with a 6D point representation
    /// (the thesis's implementation) compares it; GICP_3P always gates by the xyz distance.
    Gate gate = Gate::kFeature;
    /// Neighbours of the per-point covariance, >= 3.
    int covariance_k = 20;
    /// Plane-like regularisation: covariance = U diag(1, 1, epsilon) U^T from the neighbours'
    /// principal axes U, in (0, 1].
    double covariance_epsilon = 1e-3;
    /// Gauss-Newton (Levenberg-Marquardt) steps per outer iteration with fixed
    /// correspondences, >= 1.
    int max_inner_iterations = 10;
    /// Fewer points than this in either cloud: the registration is not attempted and the
    /// result says why (appendix B min_cloud_size = 80), >= 3.
    int min_points = 80;
    /// Fewer correspondences than this in an iteration: stop, not converged, >= 3.
    int min_correspondences = 10;
    /// Move only x, y and the yaw about the frame's z axis (the three degrees of freedom of a
    /// mobile base's error, z up): the other three stay as in the initial guess.
    bool planar = false;
    /// Recompute each pair's Mahalanobis matrix (C_t + R C_s R^T)^-1 at every Levenberg-Marquardt
    /// step (true), or fix it at the outer iteration's rotation (false: PCL's and Segal et al.'s
    /// choice, about twice as fast; a different path to a nearby minimum, docs/registration.md).
    bool mahalanobis_per_step = true;
    /// 0: resolve_threads(0). Results do not depend on the thread count.
    int threads = 0;
    /// Thresholds of the quality report's trust verdict.
    TrustParams trust;

    /// Throws InvalidInput naming the first parameter outside its range.
    void validate() const;
};

/// Outcome of a registration. Not converging is a result, never an exception.
struct RegistrationResult {
    Pose T_target_source = Pose::Identity();  ///< maps source coordinates into the target frame
    bool converged = false;
    int iterations = 0;                       ///< outer iterations performed
    /// Mean squared xyz distance (m^2) of the correspondences at T_target_source (infinite
    /// when there are none).
    double fitness = 0.0;
    std::size_t correspondences = 0;          ///< correspondences at T_target_source
    std::string reason;                       ///< which criterion stopped it, or why it failed
    /// Fit, overlap, conditioning in x / y / yaw and the trust verdict at T_target_source.
    RegistrationQuality quality;
};

/// A registration target prepared once and reused by every registration to it (the modelling
/// loop registers each new scan to the model M): its xyz k-d tree, its 6D (x, y, z, s n) k-d
/// tree when it has normals, and its plane covariances. Immutable; copies share the data.
class GicpTarget {
   public:
    /// Builds the indices and covariances of `target` (points in its own frame, m) with the
    /// covariance_k, covariance_epsilon, normal_scale and threads of `params`. Throws
    /// InvalidInput for an empty or non-finite cloud, normals that are not unit length, or
    /// parameters out of range.
    GicpTarget(const PointCloud& target, const GicpParams& params);

    const PointCloud& cloud() const;
    std::size_t size() const;
    bool has_normals() const;
    /// Throws InvalidInput when `params` differ from the ones the target was built with in
    /// covariance_k, covariance_epsilon or (with normals) normal_scale, or ask for GICP_6P on
    /// a target without normals.
    void check_compatible(const GicpParams& params) const;

    struct Impl;  ///< indices and covariances (gicp_target.cpp)
    const Impl& impl() const { return *impl_; }

   private:
    std::shared_ptr<const Impl> impl_;
};

/// Registers `source` onto `target` (both in their own frames) starting from
/// `T_target_source_initial`. GICP_6P needs normals on both clouds (GICP_3P ignores them).
/// Throws InvalidInput for empty or non-finite clouds, missing or non-unit normals where
/// required, a non-rigid initial guess or parameters out of range.
RegistrationResult register_scans(const PointCloud& source, const PointCloud& target,
                                  const GicpParams& params,
                                  const Pose& T_target_source_initial = Pose::Identity());

/// As above, onto a prepared target (its k-d trees and covariances are reused). Throws
/// InvalidInput as above and when `params` do not match the target (check_compatible).
RegistrationResult register_scans(const PointCloud& source, const GicpTarget& target,
                                  const GicpParams& params,
                                  const Pose& T_target_source_initial = Pose::Identity());

}  // namespace taskgrasp::registration
