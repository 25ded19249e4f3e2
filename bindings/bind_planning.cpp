// Bindings of the planning module: arm checker and RRT-Connect, Cartesian line, base-pose
// samplers and ranking, reservoir clones, costmap navigation, pose correction. Poses are (4, 4)
// arrays (T_W_B, T_W_Gp, ... in W; T_B_tip in the base frame); arm configurations are vectors of
// the planned variables (rad); lengths m, times s. Long calls release the GIL.
#include <optional>

#include "common.hpp"
#include "taskgrasp/core/error.hpp"
#include "taskgrasp/mapping/world_octree.hpp"
#include "taskgrasp/planning/arm_planner.hpp"
#include "taskgrasp/planning/base_poses.hpp"
#include "taskgrasp/planning/cartesian.hpp"
#include "taskgrasp/planning/navigation.hpp"
#include "taskgrasp/planning/pose_correction.hpp"
#include "taskgrasp/planning/reservoir.hpp"

namespace taskgrasp::bindings {

namespace {

using namespace planning;

std::vector<GraspPair> to_grasps(const std::vector<Eigen::Matrix4d>& Gp, const std::vector<Eigen::Matrix4d>& Gf) {
    if (Gp.size() != Gf.size()) throw InvalidInput("grasps: as many pre-grasps as final grasps expected");
    std::vector<GraspPair> out;
    for (std::size_t i = 0; i < Gp.size(); ++i) {
        out.push_back({to_pose(Gp[i], "T_W_Gp[" + std::to_string(i) + "]"), to_pose(Gf[i], "T_W_Gf[" + std::to_string(i) + "]")});
    }
    return out;
}

BaseFootprint footprint(const std::vector<Eigen::Vector2d>& polygon, double height, double floor_clearance) {
    BaseFootprint fp;
    fp.polygon = polygon;
    fp.height = height;
    fp.floor_clearance = floor_clearance;
    check_footprint(fp);
    return fp;
}

void bind_arm(py::module_& m) {
    bind_enum(m, "StateCheck", kStateCheckNames);
    py::class_<ArmChecker>(m, "ArmChecker", "Arm configuration validity at base pose T_W_B against W.")
        .def(py::init([](const robot::RobotCollision& c, const std::vector<int>& vars, const Eigen::VectorXd& q_fixed,
                         const Eigen::Matrix4d& T_W_B, const mapping::WorldOctree* world) {
                 return std::make_unique<ArmChecker>(c, vars, q_fixed, to_pose(T_W_B, "arm checker T_W_B"), world);
             }),
             py::arg("collision"), py::arg("arm_variables"), py::arg("q_fixed"), py::arg("T_W_B"),
             py::arg("world").none(true), py::keep_alive<1, 2>())
        .def(
            "add_box",
            [](ArmChecker& c, const Eigen::Matrix4d& T, const Eigen::Vector3d& size) {
                c.add_box(to_pose(T, "obstacle box T_W_box"), size);
            },
            py::arg("T_W_box"), py::arg("size"))
        .def(
            "at_base",
            [](const ArmChecker& c, const Eigen::Matrix4d& T) { return c.at_base(to_pose(T, "T_W_B")); },
            py::arg("T_W_B"), py::keep_alive<0, 1>())
        .def_property_readonly("box_count", &ArmChecker::box_count)
        .def_property_readonly("T_W_B", [](const ArmChecker& c) { return to_matrix(c.T_W_B()); })
        .def_property_readonly("arm_dof", &ArmChecker::arm_dof)
        .def_property_readonly("arm_variables", &ArmChecker::arm_variables)
        .def_property_readonly("smallest_extent", &ArmChecker::smallest_extent)
        .def("full", &ArmChecker::full, py::arg("q_arm"))
        .def("arm", &ArmChecker::arm, py::arg("q_full"))
        .def("check", &ArmChecker::check, py::arg("q_arm"))
        .def("check_segment",
             [](const ArmChecker& c, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double res) {
                 int n = 0;
                 StateCheck s;
                 {
                     py::gil_scoped_release nogil;
                     s = c.check_segment(a, b, res, &n);
                 }
                 return py::make_tuple(s, n);
             },
             py::arg("a"), py::arg("b"), py::arg("resolution"));

    py::class_<ArmPlanParams>(m, "ArmPlanParams", "RRT-Connect limits (s), fine re-check resolution (m).")
        .def(py::init<>())
        .def_readwrite("time_limit", &ArmPlanParams::time_limit)
        .def_readwrite("simplify_time", &ArmPlanParams::simplify_time)
        .def_readwrite("range", &ArmPlanParams::range)
        .def_readwrite("motion_check_fraction", &ArmPlanParams::motion_check_fraction)
        .def_readwrite("fine_resolution", &ArmPlanParams::fine_resolution)
        .def_readwrite("goal_ik_attempts", &ArmPlanParams::goal_ik_attempts);
    bind_enum(m, "PlanStatus", kPlanStatusNames);
    py::class_<ArmPlan>(m, "ArmPlan")
        .def_readonly("status", &ArmPlan::status)
        .def_property_readonly("success", &ArmPlan::success)
        .def_readonly("path", &ArmPlan::path)
        .def_readonly("start_check", &ArmPlan::start_check)
        .def_readonly("goal_check", &ArmPlan::goal_check)
        .def_readonly("planning_seconds", &ArmPlan::planning_seconds)
        .def_readonly("simplify_seconds", &ArmPlan::simplify_seconds)
        .def_readonly("total_seconds", &ArmPlan::total_seconds)
        .def_readonly("fine_states_checked", &ArmPlan::fine_states_checked)
        .def_readonly("fine_resolution", &ArmPlan::fine_resolution)
        .def_readonly("joint_path_length", &ArmPlan::joint_path_length)
        .def_readonly("duration", &ArmPlan::duration)
        .def_readonly("message", &ArmPlan::message);
    m.def("plan_arm", &plan_arm, py::arg("checker"), py::arg("q_start"), py::arg("q_goal"),
          py::arg("params") = ArmPlanParams{}, py::arg("seed") = 0, py::call_guard<py::gil_scoped_release>());
    m.def("plan_arm_to_pose",
          [](const ArmChecker& c, const robot::IkSolver& ik, const Eigen::VectorXd& q_start, const Eigen::Matrix4d& T,
             const ArmPlanParams& p, std::uint64_t seed) {
              const Pose goal = to_pose(T, "arm plan goal T_W_tip");
              py::gil_scoped_release nogil;
              return plan_arm_to_pose(c, ik, q_start, goal, p, seed);
          },
          py::arg("checker"), py::arg("ik"), py::arg("q_start"), py::arg("T_W_tip"),
          py::arg("params") = ArmPlanParams{}, py::arg("seed") = 0);

    py::class_<CartesianParams>(m, "CartesianParams", "Straight-line waypoint steps (m, rad) and continuity bound (rad).")
        .def(py::init<>())
        .def_readwrite("step", &CartesianParams::step)
        .def_readwrite("angle_step", &CartesianParams::angle_step)
        .def_readwrite("max_joint_step", &CartesianParams::max_joint_step);
    py::class_<CartesianPath>(m, "CartesianPath")
        .def_readonly("success", &CartesianPath::success)
        .def_readonly("failed_waypoint", &CartesianPath::failed_waypoint)
        .def_readonly("message", &CartesianPath::message)
        .def_property_readonly("waypoints", [](const CartesianPath& p) { return to_matrices(p.waypoints); })
        .def_readonly("q", &CartesianPath::q);
    m.def("cartesian_path",
          [](const robot::IkSolver& ik, const Eigen::VectorXd& q_start, const Eigen::Matrix4d& T, const CartesianParams& p) {
              const Pose to = to_pose(T, "Cartesian goal T_B_tip");
              py::gil_scoped_release nogil;
              return cartesian_path(ik, q_start, to, p);
          },
          py::arg("ik"), py::arg("q_start"), py::arg("T_B_to"), py::arg("params") = CartesianParams{});

    m.def("correct_grasp_pose", [](const Eigen::Matrix4d& Tc, const Eigen::Matrix4d& G0) {
              return to_matrix(correct_grasp_pose(to_pose(Tc, "T_corr"), to_pose(G0, "T_W_G0")));
          }, py::arg("T_corr"), py::arg("T_W_G0"));
    m.def("correct_base_pose", [](const Eigen::Matrix4d& Tc, const Eigen::Matrix4d& B0, const Eigen::Matrix4d& G0, bool planar) {
              const Pose c = to_pose(Tc, "T_corr"), b = to_pose(B0, "T_W_B0"), g = to_pose(G0, "T_W_G0");
              return to_matrix(planar ? correct_base_pose_planar(c, b, g) : correct_base_pose(c, b, g));
          }, py::arg("T_corr"), py::arg("T_W_B0"), py::arg("T_W_G0"), py::arg("planar") = false);
}

void bind_bases(py::module_& m) {
    py::class_<BaseSampleStats>(m, "BaseSampleStats")
        .def_readonly("sampled", &BaseSampleStats::sampled)
        .def_readonly("out_of_reach", &BaseSampleStats::out_of_reach)
        .def_readonly("not_free", &BaseSampleStats::not_free)
        .def_readonly("ik_failed", &BaseSampleStats::ik_failed)
        .def_readonly("kept", &BaseSampleStats::kept);
    py::class_<ModellingBasePose>(m, "ModellingBasePose")
        .def_readonly("view", &ModellingBasePose::view)
        .def_property_readonly("T_W_B", [](const ModellingBasePose& b) { return to_matrix(b.T_W_B); })
        .def_readonly("q", &ModellingBasePose::q);
    m.def("modelling_base_poses",
          [](const robot::IkSolver& ik, const std::vector<Eigen::Matrix4d>& views, const Eigen::Vector3d& box,
             const mapping::WorldOctree* world, const std::vector<Eigen::Vector2d>& polygon, double height,
             double clearance, const Eigen::VectorXd& q_seed, int samples_per_view, int keep_per_view,
             std::uint64_t seed) {
              const auto V = to_poses(views, "view T_W_E");
              const BaseFootprint fp = footprint(polygon, height, clearance);
              ModellingBaseParams p;
              p.samples_per_view = samples_per_view;
              p.keep_per_view = keep_per_view;
              BaseSampleStats st;
              std::vector<ModellingBasePose> out;
              {
                  py::gil_scoped_release nogil;
                  out = modelling_base_poses(ik, V, box, world, fp, q_seed, p, seed, &st);
              }
              return py::make_tuple(out, st);
          },
          py::arg("ik"), py::arg("views_W"), py::arg("box_center_W"), py::arg("world").none(true), py::arg("footprint"),
          py::arg("footprint_height"), py::arg("floor_clearance"), py::arg("q_seed"), py::arg("samples_per_view"),
          py::arg("keep_per_view"), py::arg("seed"));
    m.def("modelling_circle_radius", &modelling_circle_radius, py::arg("d_A"), py::arg("z_A"), py::arg("z_view"));
    m.def("sample_grasp_base_poses",
          [](const Eigen::Vector3d& obj, int samples, double inner, double outer, std::uint64_t seed,
             const mapping::WorldOctree* world, const std::vector<Eigen::Vector2d>& polygon, double height,
             double clearance) {
              GraspBaseParams p{samples, inner, outer};
              BaseSampleStats st;
              std::vector<Pose> out;
              if (world) {
                  const BaseFootprint fp = footprint(polygon, height, clearance);
                  out = sample_grasp_base_poses(obj, p, seed, world, &fp, &st);
              } else {
                  out = sample_grasp_base_poses(obj, p, seed, nullptr, nullptr, &st);
              }
              return py::make_tuple(to_matrices(out), st);
          },
          py::arg("object_W"), py::arg("samples"), py::arg("inner_radius"), py::arg("outer_radius"), py::arg("seed"),
          py::arg("world").none(true), py::arg("footprint"), py::arg("footprint_height"), py::arg("floor_clearance"));
    m.def("base_pose_free", [](const mapping::WorldOctree& w, const std::vector<Eigen::Vector2d>& polygon, double height,
                               double clearance, const Eigen::Matrix4d& T) {
              return base_pose_free(w, footprint(polygon, height, clearance), to_pose(T, "T_W_B"));
          }, py::arg("world"), py::arg("footprint"), py::arg("footprint_height"), py::arg("floor_clearance"),
          py::arg("T_W_B"));

    py::class_<ReachParams>(m, "ReachParams", "Straight-line and IK settings of the grasp reachability test.")
        .def(py::init<>())
        .def_readwrite("line", &ReachParams::line)
        .def_readwrite("pregrasp_tries", &ReachParams::pregrasp_tries)
        .def_readwrite("ik_attempts", &ReachParams::ik_attempts);
    py::class_<RankedBase>(m, "RankedBase")
        .def_readonly("sample", &RankedBase::sample)
        .def_property_readonly("T_W_B", [](const RankedBase& b) { return to_matrix(b.T_W_B); })
        .def_readonly("rank", &RankedBase::rank)
        .def_readonly("reachable", &RankedBase::reachable)
        .def_readonly("reservoir_rank", &RankedBase::reservoir_rank)
        .def_readonly("clones_reaching", &RankedBase::clones_reaching);
    m.def("grasp_reachable",
          [](const robot::IkSolver& ik, const Eigen::Matrix4d& B, const Eigen::Matrix4d& Gp, const Eigen::Matrix4d& Gf,
             const Eigen::VectorXd& q_seed, const ReachParams& p, std::uint64_t seed) {
              const GraspPair g{to_pose(Gp, "T_W_Gp"), to_pose(Gf, "T_W_Gf")};
              const Pose base = to_pose(B, "T_W_B");
              py::gil_scoped_release nogil;
              return grasp_reachable(ik, base, g, q_seed, p, seed);
          },
          py::arg("ik"), py::arg("T_W_B"), py::arg("T_W_Gp"), py::arg("T_W_Gf"), py::arg("q_seed"),
          py::arg("params") = ReachParams{}, py::arg("seed") = 0);
    m.def("rank_grasp_base_poses",
          [](const robot::IkSolver& ik, const std::vector<Eigen::Matrix4d>& bases, const std::vector<Eigen::Matrix4d>& Gp,
             const std::vector<Eigen::Matrix4d>& Gf, const Eigen::VectorXd& q_seed, const ReachParams& p,
             const std::optional<std::vector<Eigen::Vector3d>>& clones, std::uint64_t seed, int threads,
             const std::optional<std::vector<const ArmChecker*>>& checkers) {
              const auto B = to_poses(bases, "T_W_B");
              const auto G = to_grasps(Gp, Gf);
              py::gil_scoped_release nogil;
              return rank_grasp_base_poses(ik, B, G, q_seed, p, clones ? &*clones : nullptr, seed, threads,
                                           checkers ? &*checkers : nullptr);
          },
          py::arg("ik"), py::arg("bases_W"), py::arg("T_W_Gp"), py::arg("T_W_Gf"), py::arg("q_seed"), py::arg("params"),
          py::arg("clone_offsets_W").none(true), py::arg("seed"), py::arg("threads") = 0,
          py::arg("checkers").none(true) = py::none());

    py::class_<ReservoirParams>(m, "ReservoirParams", "Clone box (m), spacing (m), clones kept.")
        .def(py::init<>())
        .def_readwrite("box", &ReservoirParams::box)
        .def_readwrite("spacing", &ReservoirParams::spacing)
        .def_readwrite("keep", &ReservoirParams::keep);
    m.def("clone_grid", &clone_grid, py::arg("params"));
    m.def("reservoir_sample", &reservoir_sample, py::arg("n"), py::arg("k"), py::arg("seed"));
    m.def("reservoir_clones", &reservoir_clones, py::arg("params"), py::arg("seed"));
}

void bind_navigation(py::module_& m) {
    py::class_<CostmapParams>(m, "CostmapParams", "Costmap resolution, obstacle heights, inflation (m).")
        .def(py::init<>())
        .def_readwrite("resolution", &CostmapParams::resolution)
        .def_readwrite("min_height", &CostmapParams::min_height)
        .def_readwrite("max_height", &CostmapParams::max_height)
        .def_readwrite("inflation_radius", &CostmapParams::inflation_radius);
    bind_enum(m, "CostCell", kCostCellNames);
    py::class_<Costmap>(m, "Costmap", "2D costmap of W (x, y in W, m).")
        .def_static("from_world", &Costmap::from_world, py::arg("world"), py::arg("params") = CostmapParams{},
                    py::call_guard<py::gil_scoped_release>())
        .def_property_readonly("width", &Costmap::width)
        .def_property_readonly("height", &Costmap::height)
        .def_property_readonly("origin", &Costmap::origin)
        .def_property_readonly("resolution", [](const Costmap& c) { return c.params().resolution; })
        .def("at", py::overload_cast<const Eigen::Vector2d&>(&Costmap::at, py::const_), py::arg("p_W"))
        .def("centre_free", &Costmap::centre_free, py::arg("p_W"))
        .def("footprint_free", &Costmap::footprint_free, py::arg("polygon"), py::arg("x"), py::arg("y"), py::arg("yaw"))
        .def("footprint_clear", &Costmap::footprint_clear, py::arg("polygon"), py::arg("x"), py::arg("y"), py::arg("yaw"))
        .def("seen", [](const Costmap& c, const Eigen::Vector2d& p) {
            const Eigen::Vector2i k = c.cell_of(p);
            return c.seen(k.x(), k.y());
        }, py::arg("p_W"))
        .def("count", &Costmap::count, py::arg("state"))
        .def("grid", [](const Costmap& c) {
            Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> g(c.height(), c.width());
            std::copy(c.cells().begin(), c.cells().end(), g.data());
            return g;
        });
    py::class_<NavParams>(m, "NavParams",
                          "Base speed limits (m/s, rad/s); the footprint (B frame, m; empty: the centre only), "
                          "its clearance cost, the straight final approach (m) and the start escape (m).")
        .def(py::init<>())
        .def_readwrite("max_speed", &NavParams::max_speed)
        .def_readwrite("max_turn_rate", &NavParams::max_turn_rate)
        .def_readwrite("footprint", &NavParams::footprint)
        .def_readwrite("clearance_cost", &NavParams::clearance_cost)
        .def_readwrite("approach", &NavParams::approach)
        .def_readwrite("start_escape", &NavParams::start_escape,
                       "m: a start on an inflated cell leaves by a straight move to the nearest free cell this close "
                       "(body clear of seen obstacles); 0: such a start is start_blocked");
    bind_enum(m, "NavStatus", kNavStatusNames);
    py::class_<NavPath>(m, "NavPath")
        .def_readonly("status", &NavPath::status)
        .def_property_readonly("success", &NavPath::success)
        .def_readonly("waypoints", &NavPath::waypoints)
        .def_readonly("length", &NavPath::length)
        .def_readonly("rotation", &NavPath::rotation)
        .def_readonly("duration", &NavPath::duration)
        .def_readonly("expanded", &NavPath::expanded)
        .def_readonly("message", &NavPath::message)
        .def_readonly("escaped", &NavPath::escaped, "the start was on an inflated cell and the path leaves it first")
        .def_readonly("escape", &NavPath::escape, "where the escape move ends (W, m); the waypoint after the start");
    m.def("plan_base", &plan_base, py::arg("costmap"), py::arg("start"), py::arg("goal"), py::arg("params") = NavParams{},
          py::call_guard<py::gil_scoped_release>());
}

}  // namespace

void bind_planning(py::module_& m) {
    bind_arm(m);
    bind_bases(m);
    bind_navigation(m);
}

}  // namespace taskgrasp::bindings
