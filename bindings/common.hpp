// Shared helpers of the pybind11 bindings: pose conversion at the boundary (poses cross as
// (4,4) float64 arrays and are validated as rigid transforms on the way in), and enums bound
// from their C++ name tables.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/native_enum.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstddef>
#include <string>
#include <vector>

#include "taskgrasp/core/enum_names.hpp"
#include "taskgrasp/core/pose.hpp"

namespace taskgrasp::bindings {

namespace py = pybind11;

/// A new Python exception class taskgrasp._core.<name> with `bases` and `doc`, set on `m`.
inline py::object make_exception(py::module_& m, const char* name, py::tuple bases,
                                 const char* doc) {
    const std::string qualified = std::string("taskgrasp._core.") + name;
    PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
    if (type == nullptr) throw py::error_already_set();
    py::object obj = py::reinterpret_steal<py::object>(type);
    m.attr(name) = obj;
    return obj;
}

inline Pose to_pose(const Eigen::Matrix4d& T, const std::string& what) {
    return pose_from_matrix(T, what);
}

inline Eigen::Matrix4d to_matrix(const Pose& T) { return T.matrix(); }

/// Binds E as a real Python enum (an enum.Enum subclass, so Python compares members, not
/// strings) whose member names are the C++ table's names: the one spelling that C++ messages,
/// Python and the JSON outputs (member.name) share.
template <typename E, std::size_t N>
void bind_enum(py::handle scope, const char* name, const EnumNames<E, N>& names,
               const char* doc = "") {
    py::native_enum<E> e(scope, name, "enum.Enum", doc);
    for (const auto& n : names) e.value(n.name, n.value);
    e.finalize();
}

inline std::vector<Eigen::Matrix4d> to_matrices(const std::vector<Pose>& poses) {
    std::vector<Eigen::Matrix4d> out;
    out.reserve(poses.size());
    for (const auto& p : poses) out.push_back(p.matrix());
    return out;
}

inline std::vector<Pose> to_poses(const std::vector<Eigen::Matrix4d>& Ts, const std::string& what) {
    std::vector<Pose> out;
    out.reserve(Ts.size());
    for (std::size_t i = 0; i < Ts.size(); ++i) {
        out.push_back(pose_from_matrix(Ts[i], what + "[" + std::to_string(i) + "]"));
    }
    return out;
}

void bind_core(py::module_& m);
void bind_perception(py::module_& m);
void bind_sim(py::module_& m);
void bind_grasp(py::module_& m);
void bind_nbv(py::module_& m);
void bind_registration(py::module_& m);
void bind_mapping(py::module_& m);
void bind_robot(py::module_& m);
void bind_planning(py::module_& m);
void bind_drivers(py::module_& m);
void bind_localisation(py::module_& m);

}  // namespace taskgrasp::bindings
