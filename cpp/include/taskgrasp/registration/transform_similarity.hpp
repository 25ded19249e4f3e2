// Transform similarity TS of thesis section 3.7.2: how far an estimated registration moves a
// point compared with the ideal one.
#pragma once

#include "taskgrasp/core/types.hpp"

namespace taskgrasp::registration {

/// Thesis 3.7.2: a registration has failed when TS exceeds 5 cm.
constexpr double kRegistrationFailureTs = 0.05;

/// TS = || T_estimate P_org - T_ideal P_org || with P_org the origin of the world frame (m),
/// i.e. the distance between the translations of the two transforms (thesis 3.7.2; the thesis
/// reports it in cm and averages it over the k scans of a run, which the caller does). Throws
/// InvalidInput when either pose is not a finite rigid transform.
double transform_similarity(const Pose& T_estimate, const Pose& T_ideal);

/// The same distance averaged over `points` (rows, m) instead of the origin alone:
/// mean_i || T_estimate p_i - T_ideal p_i ||. A single zero row gives the thesis TS. Throws
/// InvalidInput for no points, non-finite points or non-rigid poses.
double transform_similarity(const Pose& T_estimate, const Pose& T_ideal, const Points& points);

/// TS > threshold_m (default 5 cm, thesis 3.7.2). Throws InvalidInput for a NaN TS or a
/// non-positive threshold.
bool registration_failed(double ts_m, double threshold_m = kRegistrationFailureTs);

}  // namespace taskgrasp::registration
