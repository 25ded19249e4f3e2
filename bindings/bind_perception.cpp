#include "common.hpp"
#include "taskgrasp/perception/clusters.hpp"
#include "taskgrasp/perception/filters.hpp"
#include "taskgrasp/perception/normals.hpp"
#include "taskgrasp/perception/table.hpp"

namespace taskgrasp::bindings {

void bind_perception(py::module_& m) {
    using namespace perception;
    using release = py::call_guard<py::gil_scoped_release>;
    m.def("voxel_downsample", &voxel_downsample, py::arg("cloud"), py::arg("leaf_m"), release());
    m.def("remove_statistical_outliers",
          [](const PointCloud& c, int k, double s) {
              py::gil_scoped_release nogil;
              auto r = remove_statistical_outliers(c, k, s);
              return std::make_tuple(r.kept, r.kept_indices, r.removed);
          },
          py::arg("cloud"), py::arg("k"), py::arg("std_multiplier"),
          "Returns (kept cloud, kept indices, removed count).");
    m.def("estimate_normals",
          [](const PointCloud& c, const Points& viewpoints, int k, int threads) {
              py::gil_scoped_release nogil;
              auto r = estimate_normals(c, viewpoints, k, threads);
              return std::make_tuple(r.cloud, r.kept_indices, r.dropped);
          },
          py::arg("cloud"), py::arg("viewpoints"), py::arg("k"), py::arg("threads") = 0,
          "Returns (cloud with normals, kept indices, dropped count).");
    m.def("euclidean_cluster_labels", &euclidean_cluster_labels, py::arg("cloud"), py::arg("tolerance_m"),
          release(),
          "Label (N,) of every point, 0, 1, ... by decreasing cluster size (PCL Euclidean clustering: "
          "points chained less than tolerance_m apart share one).");
    m.def("crop_box",
          [](const PointCloud& c, const Eigen::Matrix4d& T_W_O, const Eigen::Vector3d& size) {
              return crop_box(c, to_pose(T_W_O, "crop box pose"), size);
          },
          py::arg("cloud"), py::arg("T_W_O"), py::arg("size_m"));

    py::class_<TableParams>(m, "TableParams")
        .def(py::init<>())
        .def_readwrite("distance_threshold", &TableParams::distance_threshold)
        .def_readwrite("max_iterations", &TableParams::max_iterations)
        .def_readwrite("up", &TableParams::up)
        .def_readwrite("max_tilt", &TableParams::max_tilt)
        .def_readwrite("min_height", &TableParams::min_height)
        .def_readwrite("max_height", &TableParams::max_height)
        .def_readwrite("seed", &TableParams::seed);
    py::class_<TableSegmentation>(m, "TableSegmentation")
        .def_readonly("plane", &TableSegmentation::plane)
        .def_readonly("inliers", &TableSegmentation::inliers)
        .def_readonly("above", &TableSegmentation::above)
        .def_readonly("above_indices", &TableSegmentation::above_indices);
    m.def("segment_table_plane", &segment_table_plane, py::arg("cloud"), py::arg("params"), release());
}

}  // namespace taskgrasp::bindings
