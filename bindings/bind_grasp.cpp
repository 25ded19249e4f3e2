// Thin bindings of the grasp module; the typed Python API is taskgrasp.grasp.
#include "common.hpp"
#include "taskgrasp/core/error.hpp"
#include "taskgrasp/grasp/correlation.hpp"
#include "taskgrasp/grasp/grasp_planner.hpp"
#include "taskgrasp/grasp/hand_sweep.hpp"
#include "taskgrasp/grasp/normal_histogram.hpp"

namespace taskgrasp::bindings {

namespace {

using namespace grasp;

// Object grid from a (nx, ny, nz) int array (x first) and kernel from offsets + values, for the
// correlation functions exposed for tests and experiments.
VoxelGrid grid_from_array(const py::array_t<int, py::array::c_style | py::array::forcecast>& a) {
    if (a.ndim() != 3) throw taskgrasp::InvalidInput("object grid must be a 3-D integer array (nx, ny, nz)");
    const Eigen::Vector3i dims(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), static_cast<int>(a.shape(2)));
    VoxelGrid g(Eigen::Vector3d::Zero(), dims, 1.0);
    auto r = a.unchecked<3>();
    for (int x = 0; x < dims.x(); ++x)
        for (int y = 0; y < dims.y(); ++y)
            for (int z = 0; z < dims.z(); ++z) g.at({x, y, z}) = r(x, y, z);
    return g;
}

GripperKernel kernel_from_arrays(const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& offsets,
                                 const Eigen::VectorXi& values) {
    if (offsets.rows() != values.size()) throw taskgrasp::InvalidInput("kernel needs one value per offset");
    GripperKernel k;
    for (Eigen::Index i = 0; i < offsets.rows(); ++i) {
        if (values[i] == 0) continue;
        const Eigen::Vector3i o = offsets.row(i).transpose();
        k.voxels.push_back({o, values[i]});
        k.extent = k.extent.cwiseMax(o.cwiseAbs());
    }
    return k;
}

py::tuple candidates_to_tuple(const std::vector<Candidate>& c, const VoxelGrid& g) {
    Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> vox(c.size(), 3);
    Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> val(c.size());
    for (std::size_t i = 0; i < c.size(); ++i) {
        vox.row(i) = g.voxel_of_linear(c[i].voxel).transpose();
        val[i] = c[i].value;
    }
    return py::make_tuple(vox, val);
}

}  // namespace

void bind_grasp(py::module_& m) {
    py::class_<ContactVector>(m, "ContactVector")
        .def(py::init<>())
        .def_readwrite("start", &ContactVector::start)
        .def_readwrite("direction", &ContactVector::direction)
        .def_readwrite("normal", &ContactVector::normal)
        .def_readwrite("length", &ContactVector::length)
        .def_readwrite("spacing", &ContactVector::spacing);
    py::class_<ConstraintBox>(m, "ConstraintBox")
        .def(py::init<>())
        .def_readwrite("min", &ConstraintBox::min)
        .def_readwrite("max", &ConstraintBox::max);
    py::class_<GraspType>(m, "GraspType")
        .def(py::init<>())
        .def_readwrite("name", &GraspType::name)
        .def_readwrite("fingers", &GraspType::fingers)
        .def_readwrite("has_palm_contact", &GraspType::has_palm_contact)
        .def_readwrite("palm", &GraspType::palm)
        .def_readwrite("constraints", &GraspType::constraints)
        .def_property(
            "frame_offset", [](const GraspType& t) { return to_matrix(t.frame_offset); },
            [](GraspType& t, const Eigen::Matrix4d& T) { t.frame_offset = to_pose(T, "frame_offset"); })
        .def_readwrite("approach_distance", &GraspType::approach_distance)
        .def("contact_count", &GraspType::contact_count)
        .def("validate", &GraspType::validate);
    py::class_<GripperModel>(m, "GripperModel")
        .def(py::init<>())
        .def_readwrite("name", &GripperModel::name)
        .def_readwrite("types", &GripperModel::types)
        .def("validate", &GripperModel::validate);

    bind_enum(m, "BackendChoice", kBackendChoiceNames);
    py::class_<ForceClosureParams>(m, "ForceClosureParams")
        .def(py::init<>())
        .def_readwrite("friction", &ForceClosureParams::friction)
        .def_readwrite("cone_edges", &ForceClosureParams::cone_edges)
        .def_readwrite("patch_radius", &ForceClosureParams::patch_radius)
        .def_readwrite("patch_points", &ForceClosureParams::patch_points);
    py::class_<OrientationSearch>(m, "OrientationSearch")
        .def(py::init<>())
        .def_readwrite("roll", &OrientationSearch::roll)
        .def_readwrite("pitch", &OrientationSearch::pitch)
        .def_readwrite("yaw", &OrientationSearch::yaw);
    py::class_<PlannerParams>(m, "PlannerParams")
        .def(py::init<>())
        .def_readwrite("resolution", &PlannerParams::resolution)
        .def_readwrite("bin_rad", &PlannerParams::bin_rad)
        .def_readwrite("bin_tolerance", &PlannerParams::bin_tolerance)
        .def_readwrite("search", &PlannerParams::search)
        .def_readwrite("normal_threshold", &PlannerParams::normal_threshold)
        .def_readwrite("box_center", &PlannerParams::box_center)
        .def_readwrite("box_size", &PlannerParams::box_size)
        .def_readwrite("box_margin", &PlannerParams::box_margin)
        .def_readwrite("backend", &PlannerParams::backend)
        .def_readwrite("penalty", &PlannerParams::penalty)
        .def_readwrite("max_memory_bytes", &PlannerParams::max_memory_bytes)
        .def_readwrite("threads", &PlannerParams::threads)
        .def_readwrite("has_table", &PlannerParams::has_table)
        .def_readwrite("table_plane", &PlannerParams::table_plane)
        .def_readwrite("table_tolerance", &PlannerParams::table_tolerance)
        .def_readwrite("suppress_neighbours", &PlannerParams::suppress_neighbours)
        .def_readwrite("evaluate_quality", &PlannerParams::evaluate_quality)
        .def_readwrite("quality_limit", &PlannerParams::quality_limit)
        .def_readwrite("epsilon_limit", &PlannerParams::epsilon_limit)
        .def_readwrite("force_closure", &PlannerParams::force_closure);

    py::class_<Grasp>(m, "Grasp")
        .def_readonly("type", &Grasp::type)
        .def_property_readonly("T_W_g", [](const Grasp& g) { return to_matrix(g.T_W_g); })
        .def_property_readonly("T_W_Gf", [](const Grasp& g) { return to_matrix(g.T_W_Gf); })
        .def_property_readonly("T_W_Gp", [](const Grasp& g) { return to_matrix(g.T_W_Gp); })
        .def_readonly("correlation", &Grasp::correlation)
        .def_readonly("rank", &Grasp::rank)
        .def_property_readonly("angles", [](const Grasp& g) {
            return py::make_tuple(g.orientation.roll, g.orientation.pitch, g.orientation.yaw);
        })
        .def_readonly("contacts", &Grasp::contacts)
        .def_readonly("contact_normals", &Grasp::contact_normals)
        .def_readonly("quality_evaluated", &Grasp::quality_evaluated)
        .def_readonly("force_closure", &Grasp::force_closure)
        .def_readonly("epsilon_evaluated", &Grasp::epsilon_evaluated)
        .def_readonly("epsilon", &Grasp::epsilon)
        .def_property_readonly("tips_box", [](const Grasp& g) { return py::make_tuple(g.tips_W.min, g.tips_W.max); })
        .def_property_readonly("wrist_box", [](const Grasp& g) { return py::make_tuple(g.wrist_W.min, g.wrist_W.max); })
        .def_readonly("overlaps", &Grasp::overlaps);
    py::class_<TypeStats>(m, "TypeStats")
        .def_readonly("type", &TypeStats::type)
        .def_readonly("orientations_kept", &TypeStats::orientations_kept)
        .def_readonly("candidates", &TypeStats::candidates)
        .def_readonly("rejected_missing_contact", &TypeStats::rejected_missing_contact)
        .def_readonly("rejected_normals", &TypeStats::rejected_normals)
        .def_readonly("rejected_table", &TypeStats::rejected_table)
        .def_readonly("suppressed", &TypeStats::suppressed)
        .def_readonly("grasps", &TypeStats::grasps);
    py::class_<PlanStats>(m, "PlanStats")
        .def_readonly("orientations_searched", &PlanStats::orientations_searched)
        .def_readonly("duplicate_orientations", &PlanStats::duplicate_orientations)
        .def_readonly("orientations_kept", &PlanStats::orientations_kept)
        .def_readonly("correlations", &PlanStats::correlations)
        .def_readonly("backend", &PlanStats::backend)
        .def_readonly("points", &PlanStats::points)
        .def_readonly("points_outside_box", &PlanStats::points_outside_box)
        .def_readonly("surface_voxels", &PlanStats::surface_voxels)
        .def_readonly("histogram_normals", &PlanStats::histogram_normals)
        .def_readonly("grid_dims", &PlanStats::grid_dims)
        .def_readonly("grid_min", &PlanStats::grid_min)
        .def_readonly("fft_dims", &PlanStats::fft_dims)
        .def_readonly("threads", &PlanStats::threads)
        .def_readonly("quality_evaluations", &PlanStats::quality_evaluations)
        .def_readonly("contact_sets", &PlanStats::contact_sets)
        .def_readonly("histogram_s", &PlanStats::histogram_s)
        .def_readonly("correlation_s", &PlanStats::correlation_s)
        .def_readonly("verification_s", &PlanStats::verification_s)
        .def_readonly("quality_s", &PlanStats::quality_s)
        .def_readonly("ranking_s", &PlanStats::ranking_s)
        .def_readonly("total_s", &PlanStats::total_s)
        .def_readonly("types", &PlanStats::types);
    py::class_<PlanResult>(m, "PlanResult")
        .def_readonly("grasps", &PlanResult::grasps)
        .def_readonly("stats", &PlanResult::stats);

    m.def("plan_grasps", &plan_grasps, py::arg("cloud"), py::arg("gripper"), py::arg("types"),
          py::arg("params"), py::call_guard<py::gil_scoped_release>());
    py::class_<SweptHand>(m, "SweptHand", "An open hand in the grasp frame G (m): palm box, wrist cylinder, capsule links.")
        .def(py::init<>())
        .def_readwrite("palm_center", &SweptHand::palm_center)
        .def_readwrite("palm_half", &SweptHand::palm_half)
        .def_readwrite("wrist_a", &SweptHand::wrist_a)
        .def_readwrite("wrist_b", &SweptHand::wrist_b)
        .def_readwrite("wrist_radius", &SweptHand::wrist_radius)
        .def_readwrite("link_a", &SweptHand::link_a)
        .def_readwrite("link_b", &SweptHand::link_b)
        .def_readwrite("link_radius", &SweptHand::link_radius);
    m.def("points_in_swept_hand", &points_in_swept_hand, py::arg("points"), py::arg("poses"), py::arg("depths"),
          py::arg("hand"), py::arg("threads") = 0, py::call_guard<py::gil_scoped_release>(),
          "Per grasp pose T_W_Gf (4x4), the points (N, 3, W, m) inside the hand swept back along G_z by its depth (m).");
    m.def("default_search", &default_search, py::arg("step"));
    m.def("angle_range", &angle_range, py::arg("start"), py::arg("stop"), py::arg("step"));
    m.def("search_rotation", &search_rotation, py::arg("roll"), py::arg("pitch"), py::arg("yaw"));
    m.def("distinct_orientations",
          [](const OrientationSearch& s) {
              std::size_t dup = 0;
              const auto o = distinct_orientations(s, &dup);
              std::vector<py::tuple> out;
              for (const auto& x : o) out.push_back(py::make_tuple(x.roll, x.pitch, x.yaw));
              return py::make_tuple(out, dup);
          },
          py::arg("search"), "Returns ([(roll, pitch, yaw)], duplicates dropped).");
    m.def("histogram_bins",
          [](const Points& normals, double bin_rad) {
              const NormalHistogram h(bin_rad);
              std::vector<int> bins;
              for (Eigen::Index i = 0; i < normals.rows(); ++i) bins.push_back(h.bin_of(normals.row(i).transpose()));
              return py::make_tuple(bins, h.size(), h.rows(), h.azimuth_bins());
          },
          py::arg("normals"), py::arg("bin_rad"), "Returns (bin per normal, bins, rows, azimuth bins).");
    m.def("match_orientations",
          [](const Points& normals, const GraspType& type, double bin_rad, const OrientationSearch& s,
             double tolerance) {
              type.validate();
              NormalHistogram h(bin_rad, tolerance);
              h.add_all(normals);
              std::vector<py::tuple> out;
              for (const auto& mo : match_orientations(h, type, distinct_orientations(s))) {
                  out.push_back(py::make_tuple(mo.orientation.roll, mo.orientation.pitch, mo.orientation.yaw, mo.rank));
              }
              return out;
          },
          py::arg("normals"), py::arg("type"), py::arg("bin_rad"), py::arg("search"),
          py::arg("tolerance") = 0.0, "Stage 1: [(roll, pitch, yaw, rank)] of the orientations that match.");
    m.def("correlation_candidates",
          [](const py::array_t<int, py::array::c_style | py::array::forcecast>& grid,
             const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& offsets, const Eigen::VectorXi& values,
             std::int64_t threshold, const std::string& backend) {
              const VoxelGrid g = grid_from_array(grid);
              const GripperKernel k = kernel_from_arrays(offsets, values);
              const Backend b = backend_from_name(backend);
              std::vector<Candidate> c;
              {
                  py::gil_scoped_release nogil;
                  c = b == Backend::Fft ? FftCorrelator(g, k.extent).candidates(k, threshold)
                                        : SparseCorrelator(g, k.extent).candidates(k, threshold);
              }
              return candidates_to_tuple(c, g);
          },
          py::arg("grid"), py::arg("offsets"), py::arg("values"), py::arg("threshold"), py::arg("backend"),
          "Positions (K, 3) and values (K,) where the correlation reaches the threshold.");
}

}  // namespace taskgrasp::bindings
