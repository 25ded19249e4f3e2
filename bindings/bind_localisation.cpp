// Base localisation against the room map (registration/scan_to_map.hpp).
#include "common.hpp"
#include "taskgrasp/registration/scan_to_map.hpp"

namespace taskgrasp::bindings {

void bind_localisation(py::module_& m) {
    using namespace registration;
    using Boxes = Eigen::Matrix<double, Eigen::Dynamic, 6>;

    bind_enum(m, "LocalisationStatus", kLocalisationStatusNames,
              "Whether a scan-to-map localisation can be trusted, and why not.");

    py::class_<ScanToMapParams>(m, "ScanToMapParams", "Scan-to-map localisation parameters (m, rad).")
        .def(py::init<>())
        .def_readwrite("min_height", &ScanToMapParams::min_height, "lowest z matched (m, W)")
        .def_readwrite("max_height", &ScanToMapParams::max_height, "highest z matched (m, W)")
        .def_readwrite("source_leaf", &ScanToMapParams::source_leaf, "voxel leaf of the scan (m)")
        .def_readwrite("coarse", &ScanToMapParams::coarse, "run the correlative search")
        .def_readwrite("max_offset", &ScanToMapParams::max_offset, "x / y half-window of the search (m)")
        .def_readwrite("max_yaw", &ScanToMapParams::max_yaw, "yaw half-window of the search (rad)")
        .def_readwrite("grid_cell", &ScanToMapParams::grid_cell, "likelihood grid cell and offset step (m)")
        .def_readwrite("yaw_step", &ScanToMapParams::yaw_step, "yaw step of the search (rad)")
        .def_readwrite("sigma", &ScanToMapParams::sigma, "likelihood Gaussian about a map point (m)")
        .def_readwrite("normals_k", &ScanToMapParams::normals_k, "neighbours of the map normals")
        .def_readwrite("max_correspondence", &ScanToMapParams::max_correspondence,
                       "first ICP stage's correspondence distance (m)")
        .def_readwrite("min_correspondence", &ScanToMapParams::min_correspondence,
                       "last ICP stage's correspondence distance (m)")
        .def_readwrite("max_iterations", &ScanToMapParams::max_iterations, "ICP iterations per stage")
        .def_readwrite("transformation_epsilon", &ScanToMapParams::transformation_epsilon,
                       "ICP convergence threshold")
        .def_readwrite("inlier_distance", &ScanToMapParams::inlier_distance,
                       "point-to-plane distance of an inlier (m)")
        .def_readwrite("min_points", &ScanToMapParams::min_points, "fewest matched scan points trusted")
        .def_readwrite("min_inlier_fraction", &ScanToMapParams::min_inlier_fraction,
                       "fewest inliers per matched scan point trusted")
        .def_readwrite("min_information", &ScanToMapParams::min_information,
                       "smallest per-inlier information eigenvalue in (x, y, yaw * 1 m) trusted")
        .def_readwrite("threads", &ScanToMapParams::threads, "threads of the search (0: all)")
        .def("validate", &ScanToMapParams::validate, "Raises InvalidInputError naming the first bad field.");

    py::class_<ScanToMapResult>(m, "ScanToMapResult", "A localisation: the estimate and its trust figures.")
        .def_readonly("status", &ScanToMapResult::status, "LocalisationStatus")
        .def_property_readonly("T_W_B", [](const ScanToMapResult& r) { return to_matrix(r.T_W_B); },
                               "corrected base pose (4, 4), the believed one unless trusted")
        .def_property_readonly("correction", [](const ScanToMapResult& r) { return to_matrix(r.correction); },
                               "T_W_W (4, 4) mapping the believed scan onto the map")
        .def_readonly("delta", &ScanToMapResult::delta, "dx, dy (m), dyaw (rad) of the base")
        .def_readonly("coarse", &ScanToMapResult::coarse, "dx, dy, dyaw after the correlative search")
        .def_readonly("coarse_score", &ScanToMapResult::coarse_score, "mean likelihood at the search's best")
        .def_readonly("rmse", &ScanToMapResult::rmse, "point-to-plane RMS of the inliers (m)")
        .def_readonly("inlier_fraction", &ScanToMapResult::inlier_fraction, "inliers / matched scan points")
        .def_readonly("information", &ScanToMapResult::information,
                      "ascending eigenvalues of the per-inlier information in (x, y, yaw * 1 m)")
        .def_readonly("weakest", &ScanToMapResult::weakest, "eigenvector of the smallest eigenvalue")
        .def_readonly("source_points", &ScanToMapResult::source_points, "scan points matched")
        .def_readonly("target_points", &ScanToMapResult::target_points, "map points matched")
        .def_readonly("inliers", &ScanToMapResult::inliers, "inlier scan points")
        .def_readonly("iterations", &ScanToMapResult::iterations, "ICP iterations over all stages");

    m.def("localise_scan",
          [](const Points& scan, const Points& map, const Eigen::Matrix4d& T, const Boxes& exclude,
             const ScanToMapParams& p) {
              const Pose pose = to_pose(T, "localise_scan T_W_B");
              py::gil_scoped_release nogil;
              return localise_scan(scan, map, pose, exclude, p);
          },
          py::arg("scan_W"), py::arg("map_W"), py::arg("T_W_B"), py::arg("exclude"), py::arg("params"),
          "Localises the base: scan (N, 3) in W from the believed T_W_B (4, 4), map (M, 3) W's fixed "
          "structure, exclude (K, 6) boxes (min xyz, max xyz); returns a ScanToMapResult.");
}

}  // namespace taskgrasp::bindings
