#include "common.hpp"
#include "taskgrasp/core/point_cloud.hpp"
#include "taskgrasp/core/point_cloud_io.hpp"
#include "taskgrasp/core/raw_cloud_io.hpp"
#include "taskgrasp/core/cloud_file_check.hpp"
#include "taskgrasp/core/threads.hpp"

namespace taskgrasp::bindings {

void bind_core(py::module_& m) {
    py::class_<PointCloud>(m, "PointCloud", "Points (N,3) m and optional unit normals (N,3).")
        .def(py::init<>())
        .def(py::init([](Points points, std::optional<Points> normals) {
                 PointCloud c(std::move(points));
                 if (normals) c.normals = std::move(*normals);
                 c.validate("PointCloud", false, /*allow_empty=*/true);
                 return c;
             }),
             py::arg("points"), py::arg("normals") = py::none())
        .def_readwrite("points", &PointCloud::points)
        .def_readwrite("normals", &PointCloud::normals)
        .def("__len__", &PointCloud::size)
        .def("has_normals", &PointCloud::has_normals)
        .def("validate", &PointCloud::validate, py::arg("what") = "cloud",
             py::arg("require_normals") = false, py::arg("allow_empty") = false)
        .def("transformed",
             [](const PointCloud& c, const Eigen::Matrix4d& T) {
                 return c.transformed(to_pose(T, "transform"));
             },
             py::arg("T_A_B"));

    m.def("read_point_cloud", &read_point_cloud, py::arg("path"),
          "Read a .ply or .pcd point cloud (with normals when the file has them).");
    py::class_<RawCloudFile>(m, "RawCloudFile",
                             "A cloud file's content as written (NaN kept; organised when height > 1).")
        .def_readonly("points", &RawCloudFile::points, "(N,3) m, file frame, NaN as written")
        .def_readonly("normals", &RawCloudFile::normals, "(N,3) or (0,3) without normal fields")
        .def_readonly("width", &RawCloudFile::width, "points per row")
        .def_readonly("height", &RawCloudFile::height, "rows (1: unorganised)")
        .def_readonly("has_viewpoint", &RawCloudFile::has_viewpoint, "the PCD header has a VIEWPOINT")
        .def_readonly("viewpoint_origin", &RawCloudFile::viewpoint_origin, "sensor origin (3,), m")
        .def_readonly("viewpoint_orientation", &RawCloudFile::viewpoint_orientation,
                      "sensor rotation (w, x, y, z)")
        .def_readonly("xyz_type", &RawCloudFile::xyz_type, "type of the x field (float32, ...)");
    m.def("read_raw_point_cloud", &read_raw_point_cloud, py::arg("path"),
          "Read a .ply or .pcd cloud as written: NaN kept, width x height, VIEWPOINT.");
    m.def("write_raw_pcd", &write_raw_pcd, py::arg("path"), py::arg("points"), py::arg("width"),
          py::arg("height"), py::arg("viewpoint_origin"), py::arg("viewpoint_orientation"),
          py::arg("float32") = true,
          "Write (width*height,3) points (NaN allowed) as a binary, organised PCD with a VIEWPOINT.");
    m.def("check_ply_header", &check_ply_header, py::arg("path"),
          "Check a PLY file's header against its size (before any parser allocates); the vertex count.");
    m.def("write_point_cloud", &write_point_cloud, py::arg("path"), py::arg("cloud"),
          py::arg("binary") = true, "Write a .ply or .pcd point cloud (with normals when present).");
    m.def("pose_from_matrix",
          [](const Eigen::Matrix4d& T, const std::string& what) { return pose_from_matrix(T, what).matrix(); },
          py::arg("T"), py::arg("what") = "pose",
          "Return T unchanged after checking that it is a rigid transform; raise otherwise.");
    m.def("view_frame",
          [](const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
              return view_frame(eye, target).matrix();
          },
          py::arg("eye_W"), py::arg("target_W"), "Thesis 3.3 sensor frame T_W_E at eye looking at target.");
    m.def("view_pose_around",
          [](const Eigen::Vector3d& center, double az, double el, double dist) {
              return view_pose_around(center, az, el, dist).matrix();
          },
          py::arg("center_W"), py::arg("azimuth"), py::arg("elevation"), py::arg("distance"),
          "T_W_E at (azimuth rad, elevation rad, distance m) around center_W, looking at it.");
    m.def("pose_from_xyz_rpy",
          [](const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
              return pose_from_xyz_rpy(xyz, rpy).matrix();
          },
          py::arg("xyz"), py::arg("rpy"), "T from translation (m) and roll, pitch, yaw (rad).");
    m.def("resolve_threads", &resolve_threads, py::arg("requested") = 0);
}

}  // namespace taskgrasp::bindings
