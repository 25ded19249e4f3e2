#include "common.hpp"
#include "taskgrasp/registration/gicp.hpp"
#include "taskgrasp/registration/planar_search.hpp"
#include "taskgrasp/registration/scan_pipeline.hpp"
#include "taskgrasp/registration/transform_similarity.hpp"

namespace taskgrasp::bindings {

void bind_registration(py::module_& m) {
    using namespace registration;
    using release = py::call_guard<py::gil_scoped_release>;

    bind_enum(m, "RegistrationMethod", kMethodNames);
    bind_enum(m, "RegistrationGate", kGateNames);
    m.def("registration_method_from_string", &method_from_string, py::arg("name"));
    bind_enum(m, "RegistrationTrust", kTrustNames, "Whether a registration can be used without ground truth");
    bind_enum(m, "RegistrationTrustReason", kTrustReasonNames, "The first trust check that failed (ok when trusted)");

    py::class_<TrustParams>(m, "TrustParams", "Thresholds of the registration quality report (m)")
        .def(py::init<>())
        .def_readwrite("inlier_distance", &TrustParams::inlier_distance, "m: inlier when the nearest target point is this close")
        .def_readwrite("min_overlap", &TrustParams::min_overlap, "untrusted below this inlier share of the source")
        .def_readwrite("max_rmse", &TrustParams::max_rmse, "m: untrusted above this inlier RMS distance")
        .def_readwrite("max_condition", &TrustParams::max_condition,
                       "untrusted (degenerate) above this x / y / yaw condition number")
        .def("validate", &TrustParams::validate, "Raises ValueError naming the first value out of range");
    py::class_<RegistrationQuality>(m, "RegistrationQuality", "Quality report at the registration's result")
        .def_readonly("inlier_rmse", &RegistrationQuality::inlier_rmse, "m")
        .def_readonly("overlap", &RegistrationQuality::overlap, "inliers / source points")
        .def_readonly("inliers", &RegistrationQuality::inliers, "source points with a target point near")
        .def_property_readonly("information", [](const RegistrationQuality& q) { return Eigen::Vector3d(q.information); },
                               "ascending eigenvalues of the relative (x, y, yaw x radius) information")
        .def_property_readonly("weak_direction", [](const RegistrationQuality& q) { return Eigen::Vector3d(q.weak_direction); },
                               "unit (x, y, yaw x radius) the geometry pins least")
        .def_readonly("condition", &RegistrationQuality::condition, "largest / smallest eigenvalue")
        .def_readonly("radius", &RegistrationQuality::radius, "m: scale of the yaw component")
        .def_readonly("trust", &RegistrationQuality::trust, "RegistrationTrust")
        .def_readonly("reason", &RegistrationQuality::reason, "RegistrationTrustReason");

    py::class_<GicpParams>(m, "GicpParams")
        .def(py::init<>())
        .def_readwrite("method", &GicpParams::method)
        .def_readwrite("max_iterations", &GicpParams::max_iterations)
        .def_readwrite("max_correspondence_distance", &GicpParams::max_correspondence_distance)
        .def_readwrite("transformation_epsilon", &GicpParams::transformation_epsilon)
        .def_readwrite("fitness_epsilon", &GicpParams::fitness_epsilon)
        .def_readwrite("normal_scale", &GicpParams::normal_scale)
        .def_readwrite("gate", &GicpParams::gate)
        .def_readwrite("covariance_k", &GicpParams::covariance_k)
        .def_readwrite("covariance_epsilon", &GicpParams::covariance_epsilon)
        .def_readwrite("max_inner_iterations", &GicpParams::max_inner_iterations)
        .def_readwrite("min_points", &GicpParams::min_points)
        .def_readwrite("min_correspondences", &GicpParams::min_correspondences)
        .def_readwrite("planar", &GicpParams::planar)
        .def_readwrite("threads", &GicpParams::threads)
        .def_readwrite("trust", &GicpParams::trust, "TrustParams of the quality report")
        .def_readwrite("mahalanobis_per_step", &GicpParams::mahalanobis_per_step,
                       "recompute the pairs' Mahalanobis matrices at every LM step (else per outer iteration)")
        .def("validate", &GicpParams::validate);

    py::class_<RegistrationResult>(m, "RegistrationResult")
        .def_property_readonly("T_target_source",
                               [](const RegistrationResult& r) { return to_matrix(r.T_target_source); })
        .def_readonly("converged", &RegistrationResult::converged)
        .def_readonly("iterations", &RegistrationResult::iterations)
        .def_readonly("fitness", &RegistrationResult::fitness)
        .def_readonly("correspondences", &RegistrationResult::correspondences)
        .def_readonly("reason", &RegistrationResult::reason)
        .def_readonly("quality", &RegistrationResult::quality, "RegistrationQuality at T_target_source");

    py::class_<PlanarSearchParams>(m, "PlanarSearchParams")
        .def(py::init<>())
        .def_readwrite("max_offset", &PlanarSearchParams::max_offset)
        .def_readwrite("offset_step", &PlanarSearchParams::offset_step)
        .def_readwrite("max_yaw", &PlanarSearchParams::max_yaw)
        .def_readwrite("yaw_step", &PlanarSearchParams::yaw_step)
        .def_readwrite("radius", &PlanarSearchParams::radius)
        .def_readwrite("threads", &PlanarSearchParams::threads)
        .def("validate", &PlanarSearchParams::validate);
    py::class_<PlanarSearchResult>(m, "PlanarSearchResult")
        .def_property_readonly("T_target_source",
                               [](const PlanarSearchResult& r) { return to_matrix(r.T_target_source); })
        .def_readonly("yaw", &PlanarSearchResult::yaw)
        .def_property_readonly("offset", [](const PlanarSearchResult& r) { return Eigen::Vector2d(r.offset); })
        .def_readonly("score", &PlanarSearchResult::score)
        .def_readonly("points", &PlanarSearchResult::points)
        .def_readonly("hypotheses", &PlanarSearchResult::hypotheses);
    m.def("planar_search", &planar_search, py::arg("source"), py::arg("target"), py::arg("params"), release());

    py::class_<GicpTarget>(m, "GicpTarget",
                           "A registration target prepared once (k-d trees, covariances), reused by "
                           "every register_scans call onto it")
        .def(py::init([](const PointCloud& target, const GicpParams& params) {
                 py::gil_scoped_release nogil;
                 return GicpTarget(target, params);
             }),
             py::arg("target"), py::arg("params"),
             "Builds the target's xyz (and with normals 6D) k-d trees and plane covariances; "
             "points in the target's frame (m)")
        .def_property_readonly("cloud", &GicpTarget::cloud, "The target cloud (its frame, m)")
        .def("__len__", &GicpTarget::size, "Number of target points")
        .def_property_readonly("has_normals", &GicpTarget::has_normals, "Whether a 6D index was built")
        .def("check_compatible", &GicpTarget::check_compatible, py::arg("params"),
             "Raises ValueError when params differ from the target's covariance_k / "
             "covariance_epsilon / normal_scale or ask for GICP_6P without normals");
    m.def("register_scans_to",
          [](const PointCloud& source, const GicpTarget& target, const GicpParams& params,
             const Eigen::Matrix4d& initial) {
              const Pose T0 = to_pose(initial, "register_scans initial guess");
              py::gil_scoped_release nogil;
              return register_scans(source, target, params, T0);
          },
          py::arg("source"), py::arg("target"), py::arg("params"),
          py::arg("T_target_source_initial") = Eigen::Matrix4d::Identity().eval(),
          "register_scans onto a prepared GicpTarget (T_target_source, 4x4, m)");

    m.def("register_scans",
          [](const PointCloud& source, const PointCloud& target, const GicpParams& params,
             const Eigen::Matrix4d& initial) {
              const Pose T0 = to_pose(initial, "register_scans initial guess");
              py::gil_scoped_release nogil;
              return register_scans(source, target, params, T0);
          },
          py::arg("source"), py::arg("target"), py::arg("params"),
          py::arg("T_target_source_initial") = Eigen::Matrix4d::Identity().eval());

    py::class_<PrepareParams>(m, "PrepareParams")
        .def(py::init<>())
        .def_readwrite("voxel_leaf", &PrepareParams::voxel_leaf)
        .def_readwrite("outlier_k", &PrepareParams::outlier_k)
        .def_readwrite("outlier_std", &PrepareParams::outlier_std)
        .def_readwrite("normals_k", &PrepareParams::normals_k)
        .def_readwrite("threads", &PrepareParams::threads);
    py::class_<PreparedScan>(m, "PreparedScan")
        .def_readonly("cloud", &PreparedScan::cloud)
        .def_readonly("input", &PreparedScan::input)
        .def_readonly("after_voxel", &PreparedScan::after_voxel)
        .def_readonly("outliers_removed", &PreparedScan::outliers_removed)
        .def_readonly("normals_dropped", &PreparedScan::normals_dropped);
    m.def("prepare_scan", &prepare_scan, py::arg("scan"), py::arg("viewpoints"), py::arg("params"),
          release());
    m.def("merge_into_model", &merge_into_model, py::arg("model"), py::arg("registered_scan"),
          py::arg("leaf_m"), release());

    m.def("transform_similarity",
          [](const Eigen::Matrix4d& T_estimate, const Eigen::Matrix4d& T_ideal, const Points& points) {
              return transform_similarity(to_pose(T_estimate, "T_estimate"), to_pose(T_ideal, "T_ideal"),
                                          points);
          },
          py::arg("T_estimate"), py::arg("T_ideal"), py::arg("points"));
    m.def("registration_failed", &registration_failed, py::arg("ts_m"),
          py::arg("threshold_m") = kRegistrationFailureTs);
    m.attr("REGISTRATION_FAILURE_TS") = kRegistrationFailureTs;
}

}  // namespace taskgrasp::bindings
