// The grasp planner's search (stages 1, 2a, 2b) on the complete tin can + drill model of thesis
// 4.8.1 (figure 3.12 scene, ~30k points on the true surfaces), V_o 50 x 60 x 30 cm, V_res 1 cm,
// the three SDH types of 4.7.2, table 4.1's search; both correlation backends, pi/6 and pi/12.
// benchmarks/bench_grasp.py adds the per-stage breakdown and the voxel-size sweep.
#include <benchmark/benchmark.h>

#include <cmath>

#include "taskgrasp/grasp/force_closure.hpp"
#include "taskgrasp/grasp/grasp_planner.hpp"
#include "taskgrasp/sim/object_library.hpp"
#include "taskgrasp/sim/scene_builder.hpp"

using namespace taskgrasp;
using namespace taskgrasp::grasp;

namespace {

constexpr double kPi = 3.14159265358979323846;

ContactVector contact(Eigen::Vector3d start, Eigen::Vector3d dir) {
    ContactVector c;
    c.start = start;
    c.direction = c.normal = dir.normalized();
    return c;
}

// The SDH types of python/taskgrasp/grasp/grippers/sdh.yaml, written out so the benchmark needs
// no Python.
GripperModel sdh() {
    const double r = 0.055, s30 = 0.5, c30 = std::sqrt(3.0) / 2;
    const ConstraintBox wrist{Eigen::Vector3d(-0.06, -0.06, -0.17), Eigen::Vector3d(0.06, 0.06, -0.07)};
    const ContactVector palm = contact({0, 0, -r}, {0, 0, 1});
    GraspType lateral{"lateral", {contact({0, -r, 0}, {0, 1, 0}), contact({0, r, 0}, {0, -1, 0})}, true, palm, {wrist}};
    GraspType tripodal{"tripodal",
                       {contact({0, r, 0}, {0, -1, 0}), contact({-r * c30, -r * s30, 0}, {c30, s30, 0}),
                        contact({r * c30, -r * s30, 0}, {-c30, s30, 0})},
                       true, palm, {wrist}};
    GraspType power{"power",
                    {contact({0, -r * c30, -r * s30}, {0, c30, s30}), contact({0, -r * c30, r * s30}, {0, c30, -s30}),
                     contact({0, r * c30, -r * s30}, {0, -c30, s30}), contact({0, r * c30, r * s30}, {0, -c30, -s30})},
                    false, ContactVector{}, {wrist}};
    return {"sdh", {lateral, tripodal, power}};
}

struct Model {
    PointCloud cloud;
    Eigen::Vector3d center;
    Model() {
        sim::Scene scene;
        sim::add_table(scene, sim::TableSpec{});
        sim::add_object_on_table(scene, "tin_can", sim::make_library_object("tin_can"), {1.3, -0.10});
        sim::add_object_on_table(scene, "drill", sim::make_library_object("drill"), {1.32, 0.12},
                                 Eigen::AngleAxisd(kPi / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix());
        std::vector<int> ids;
        for (const auto& e : scene.elements()) {
            if (e.kind == sim::ElementKind::kObject) ids.push_back(e.id);
        }
        cloud = scene.sample_surface(30000, 0, ids);
        center = (cloud.points.colwise().minCoeff() + cloud.points.colwise().maxCoeff()).transpose() / 2;
    }
};

const Model& model() {
    static const Model m;
    return m;
}

void BM_GraspSearch(benchmark::State& state) {
    const double step = kPi / static_cast<double>(state.range(0));
    PlannerParams p;
    p.bin_rad = step;
    p.search = default_search(step);
    p.box_center = model().center;
    p.box_size = {0.5, 0.6, 0.3};
    p.backend = state.range(1) == 0 ? BackendChoice::Sparse : BackendChoice::Fft;
    p.threads = static_cast<int>(state.range(2));
    p.evaluate_quality = false;
    p.has_table = true;
    p.table_plane = {0, 0, 1, -0.72};
    const GripperModel g = sdh();
    std::size_t grasps = 0, correlations = 0;
    for (auto _ : state) {
        const PlanResult r = plan_grasps(model().cloud, g, {}, p);
        grasps = r.grasps.size();
        correlations = r.stats.correlations;
        state.SetIterationTime(r.stats.histogram_s + r.stats.correlation_s + r.stats.verification_s);
    }
    state.counters["grasps"] = static_cast<double>(grasps);
    state.counters["correlations"] = static_cast<double>(correlations);
}

// Three patch contacts around a sphere of radius 5 cm, 120 deg apart and tilted 10 deg off the
// radial: a tripodal grasp in force closure, at the planner's defaults (6 edges, 3 patch points,
// mu 0.8: 54 generator wrenches).
struct Tripod {
    Points contacts = Points(3, 3), normals = Points(3, 3);
    ForceClosureParams params;
    Tripod() {
        params.cone_edges = 6;
        params.patch_points = 3;
        for (int i = 0; i < 3; ++i) {
            const double a = 2.0 * kPi * i / 3.0;
            const Eigen::Vector3d radial(std::cos(a), std::sin(a), 0.0);
            normals.row(i) = (radial + Eigen::Vector3d(0, 0, std::tan(0.17))).normalized().transpose();
            contacts.row(i) = 0.05 * radial.transpose();
        }
    }
};

// The hull (Qhull: force closure and epsilon) against the linear programme (Clp: force closure
// alone), one call at a time on one thread.
void BM_ForceClosureHull(benchmark::State& state) {
    const Tripod t;
    for (auto _ : state) {
        benchmark::DoNotOptimize(evaluate_force_closure(t.contacts, t.normals, Eigen::Vector3d::Zero(), 0.05, t.params));
    }
}

void BM_ForceClosureLp(benchmark::State& state) {
    const Tripod t;
    for (auto _ : state) {
        benchmark::DoNotOptimize(in_force_closure(t.contacts, t.normals, Eigen::Vector3d::Zero(), 0.05, t.params));
    }
}

}  // namespace

BENCHMARK(BM_ForceClosureHull)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ForceClosureLp)->Unit(benchmark::kMicrosecond);

// Arguments: pi / step (6 or 12), backend (0 sparse, 1 fft), threads.
BENCHMARK(BM_GraspSearch)
    ->ArgNames({"pi_over", "fft", "threads"})
    ->Args({6, 0, 1})->Args({6, 0, 2})->Args({6, 1, 1})->Args({6, 1, 2})
    ->Args({12, 0, 1})->Args({12, 0, 2})->Args({12, 1, 2})
    ->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(2);

BENCHMARK_MAIN();
