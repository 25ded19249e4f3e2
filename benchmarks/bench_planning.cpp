// Robot and planning benchmarks: IK solves per second on random reachable goals, RRT-Connect in
// a cluttered room (median planning time), and the grasp base-pose ranking of 3.6 / 3.6.1 with
// 20 grasps and 50 reservoir clones over 30 base poses (the thesis' "pick planning": 43 - 192 s;
// target here under 2 s), by IK alone and checked against W and a table box. Reports, never
// asserts.
#include <benchmark/benchmark.h>

#include <cmath>

#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/core/random.hpp"
#include "taskgrasp/mapping/world_octree.hpp"
#include "taskgrasp/planning/arm_planner.hpp"
#include "taskgrasp/planning/base_poses.hpp"
#include "taskgrasp/planning/reservoir.hpp"
#include "taskgrasp/robot/ik.hpp"
#include "taskgrasp/robot/robot_collision.hpp"

using namespace taskgrasp;

namespace {

const robot::RobotModel& model() {
    static const robot::RobotModel m =
        robot::load_urdf(std::string(TASKGRASP_SOURCE_DIR) + "/hardware/urdf/taskgrasp_robot.urdf");
    return m;
}

std::vector<int> arm_vars() {
    std::vector<int> v;
    for (int i = 1; i <= 6; ++i) v.push_back(model().variable_index("arm_joint_" + std::to_string(i)));
    return v;
}

Pose at(double x, double y, double z) { return Pose(Eigen::Translation3d(x, y, z)); }

// A 6 x 5 m room observed free except a table in front (top at 0.72 m), a shelf on the left, a
// cabinet on the right and a pillar behind the robot (all left unobserved = obstacles).
mapping::WorldOctree cluttered_room() {
    mapping::WorldOctree w(Eigen::Vector3d(-2.0, -2.5, -0.1), Eigen::Vector3d(4.0, 2.5, 2.5));
    const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> keep = {
        {{0.8, -0.6, 0.0}, {1.6, 0.6, 0.72}},   // table
        {{-0.2, 0.8, 0.0}, {0.6, 1.2, 1.8}},    // shelf
        {{0.3, -1.2, 0.0}, {0.9, -0.8, 0.9}},   // cabinet
        {{-1.0, -0.3, 0.0}, {-0.7, 0.0, 2.5}},  // pillar
    };
    const double r = 0.1;
    for (int ix = 0; ix < 60; ++ix) {
        for (int iy = 0; iy < 50; ++iy) {
            const double x = -2.0 + (ix + 0.5) * r, y = -2.5 + (iy + 0.5) * r;
            int run = -1;
            for (int iz = 0; iz <= 25; ++iz) {
                bool kept = iz == 25;
                const Eigen::Vector3d c(x, y, (iz + 0.5) * r);
                for (const auto& [lo, hi] : keep) kept = kept || ((c.array() > lo.array()).all() && (c.array() < hi.array()).all());
                if (!kept && run < 0) run = iz;
                if (kept && run >= 0) {
                    w.free_box(at(x, y, 0.5 * (run + iz) * r), Eigen::Vector3d(0.5 * r, 0.5 * r, (iz - run - 0.5) * r));
                    run = -1;
                }
            }
        }
    }
    return w;
}

void BM_IkSolve(benchmark::State& state) {
    const robot::IkSolver ik(model(), "grasp_frame");
    std::vector<Pose> goals;
    const auto chain = ik.chain();
    for (int i = 0; i < 256; ++i) {
        Eigen::VectorXd q = Eigen::VectorXd::Zero(model().dof());
        for (int v : chain) {
            q[v] = model().lower_limits()[v] + uniform01(derive_seed(5, i), v) * (model().upper_limits()[v] - model().lower_limits()[v]);
        }
        goals.push_back(model().fk(q, "grasp_frame"));
    }
    const Eigen::VectorXd seed = Eigen::VectorXd::Zero(model().dof());
    std::size_t k = 0;
    int solved = 0, n = 0;
    for (auto _ : state) {
        const robot::IkResult r = ik.solve(goals[k % goals.size()], seed, k);
        ++k;
        solved += r.success ? 1 : 0;
        ++n;
        benchmark::DoNotOptimize(r.q.data());
    }
    state.counters["solves_per_s"] = benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["success"] = static_cast<double>(solved) / std::max(1, n);
}
BENCHMARK(BM_IkSolve)->Unit(benchmark::kMicrosecond);

void BM_RrtConnectCluttered(benchmark::State& state) {
    static const mapping::WorldOctree w = cluttered_room();
    static const robot::RobotCollision collision(model(), 0.0);
    Eigen::VectorXd q_fixed = Eigen::VectorXd::Zero(model().dof());
    const planning::ArmChecker checker(collision, arm_vars(), q_fixed, Pose::Identity(), &w);
    const robot::IkSolver ik(model(), "grasp_frame");
    Eigen::VectorXd home(6);
    home << 0, -0.5236, 1.8326, 0, -1.309, 0;  // the folded home of defaults.yaml
    // Goals over the table (approach +x, slightly down) and to the sides.
    const std::vector<Pose> goals = {pose_from_xyz_rpy({1.0, 0.0, 0.95}, {0, M_PI / 2, 0}),
                                     pose_from_xyz_rpy({0.9, 0.3, 1.0}, {0, 1.9, 0.3}),
                                     pose_from_xyz_rpy({0.6, -0.6, 1.2}, {0, M_PI / 2, -0.8}),
                                     pose_from_xyz_rpy({0.9, -0.3, 0.9}, {0, 2.0, -0.3})};
    planning::ArmPlanParams p;
    p.time_limit = 10.0;
    p.simplify_time = 0.2;
    std::size_t k = 0;
    int solved = 0, n = 0;
    double rrt = 0.0;
    for (auto _ : state) {
        const planning::ArmPlan plan = planning::plan_arm_to_pose(checker, ik, home, goals[k % goals.size()], p, k);
        ++k;
        ++n;
        solved += plan.success() ? 1 : 0;
        rrt += plan.planning_seconds;
    }
    state.counters["success"] = static_cast<double>(solved) / std::max(1, n);
    state.counters["rrt_connect_ms"] = 1e3 * rrt / std::max(1, n);
}
BENCHMARK(BM_RrtConnectCluttered)->Unit(benchmark::kMillisecond)->Iterations(8);

/// The ranking's inputs: 20 side grasps on an object at (1.3, 0, 0.85) over +-0.6 rad and
/// tilted down by 0 .. 0.5 rad, 30 base poses around it, 50 reservoir clones.
struct RankingScene {
    robot::IkSolver ik{model(), "grasp_frame"};
    std::vector<Eigen::Vector3d> clones = planning::reservoir_clones(planning::ReservoirParams{}, 3);
    Eigen::VectorXd seed = Eigen::VectorXd::Zero(model().dof());
    planning::ReachParams rp;
    Eigen::Vector3d obj{1.3, 0.0, 0.85};
    std::vector<planning::GraspPair> grasps;
    std::vector<Pose> bases;
    RankingScene() {
        for (int i = 0; i < 20; ++i) {
            const double az = M_PI + (i % 10 - 4.5) * 0.13, tilt = (i / 10) * 0.5;
            const Eigen::Vector3d d(-std::cos(az) * std::cos(tilt), -std::sin(az) * std::cos(tilt), -std::sin(tilt));
            Eigen::Matrix3d R;
            R.col(2) = d;
            R.col(1) = (Eigen::Vector3d::UnitZ() - d.z() * d).normalized();
            R.col(0) = R.col(1).cross(R.col(2));
            planning::GraspPair g;
            g.T_W_Gf.linear() = R;
            g.T_W_Gf.translation() = obj;
            g.T_W_Gp = g.T_W_Gf;
            g.T_W_Gp.translation() -= 0.10 * d;
            grasps.push_back(g);
        }
        planning::GraspBaseParams gp;
        gp.samples = 30;
        bases = planning::sample_grasp_base_poses(obj, gp, 7);
    }
};

void BM_GraspBaseRanking(benchmark::State& state) {
    const RankingScene sc;
    int best = 0;
    for (auto _ : state) {
        const auto ranked = planning::rank_grasp_base_poses(sc.ik, sc.bases, sc.grasps, sc.seed, sc.rp, &sc.clones,
                                                            1, static_cast<int>(state.range(0)));
        best = ranked.front().reservoir_rank;
        benchmark::DoNotOptimize(ranked.data());
    }
    state.counters["best_reservoir_rank"] = best;
    state.counters["bases"] = static_cast<double>(sc.bases.size());
}
BENCHMARK(BM_GraspBaseRanking)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

// The same ranking checked (the mission's default): an ArmChecker per base against the
// cluttered room's W and a table-top box, built inside the timing as the mission builds them.
void BM_GraspBaseRankingChecked(benchmark::State& state) {
    const RankingScene sc;
    const mapping::WorldOctree w = cluttered_room();
    const robot::RobotCollision collision(model(), 0.0);
    int best = 0, reached = 0;
    for (auto _ : state) {
        // As the mission does: one checker on W and the box, moved to every base (at_base).
        planning::ArmChecker here(collision, arm_vars(), Eigen::VectorXd::Zero(model().dof()), Pose::Identity(), &w);
        here.add_box(at(1.2, 0.0, 0.70), Eigen::Vector3d(0.8, 1.2, 0.05));
        std::vector<planning::ArmChecker> owned;
        owned.reserve(sc.bases.size());
        std::vector<const planning::ArmChecker*> checkers;
        for (const Pose& b : sc.bases) {
            owned.push_back(here.at_base(b));
            checkers.push_back(&owned.back());
        }
        const auto ranked = planning::rank_grasp_base_poses(sc.ik, sc.bases, sc.grasps, sc.seed, sc.rp, &sc.clones,
                                                            1, static_cast<int>(state.range(0)), &checkers);
        best = ranked.front().rank;
        reached = 0;
        for (const auto& r : ranked) reached += r.rank;
        benchmark::DoNotOptimize(ranked.data());
    }
    state.counters["best_rank"] = best;
    state.counters["grasps_reached"] = reached;
    state.counters["bases"] = static_cast<double>(sc.bases.size());
}
BENCHMARK(BM_GraspBaseRankingChecked)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
