// Ray caster and Hokuyo sweep throughput on the tin-can scene (room, table, can), the scene
// every mission starts with. Reports rays/s and points/s as benchmark counters; never asserts.
#include <benchmark/benchmark.h>

#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/sim/lidar.hpp"
#include "taskgrasp/sim/scene_builder.hpp"

using namespace taskgrasp;
using namespace taskgrasp::sim;

namespace {

const Scene& tin_can_scene() {
    static const Scene scene = [] {
        Scene s("tin_can");
        add_room(s, RoomSpec{});
        add_table(s, TableSpec{});
        add_object_on_table(s, "tin_can", make_library_object("tin_can"), Eigen::Vector2d(1.3, 0.0));
        set_default_object_region(s, Eigen::Vector3d(0.7, 0.7, 0.5));
        return s;
    }();
    return scene;
}

// The default view of `taskgrasp scan`: azimuth 180 deg, elevation 30 deg, 1.2 m.
Pose default_view() {
    return view_pose_around(tin_can_scene().object_region().T_W_B.translation(), 180.0 * kDegree,
                            30.0 * kDegree, 1.2);
}

void BM_RayCast(benchmark::State& state) {
    const int threads = static_cast<int>(state.range(0));
    const RayCaster caster(tin_can_scene());
    const HokuyoParams params;
    const auto poses = hokuyo_sweep_poses(default_view(), params);
    const Points dirs_E = hokuyo_directions(params);
    Points origins(static_cast<Eigen::Index>(poses.size()) * dirs_E.rows(), 3), dirs(origins.rows(), 3);
    for (std::size_t l = 0; l < poses.size(); ++l) {
        const auto base = static_cast<Eigen::Index>(l) * dirs_E.rows();
        dirs.middleRows(base, dirs_E.rows()) = dirs_E * poses[l].linear().transpose();
        origins.middleRows(base, dirs_E.rows()).rowwise() = poses[l].translation().transpose();
    }
    for (auto _ : state) {
        RayHits hits = caster.cast(origins, dirs, 0.0, 10.0, threads);
        benchmark::DoNotOptimize(hits.distance.data());
    }
    state.counters["rays_per_s"] =
        benchmark::Counter(static_cast<double>(origins.rows()), benchmark::Counter::kIsIterationInvariantRate);
    state.counters["rays"] = static_cast<double>(origins.rows());
    state.counters["threads"] = threads;
}

void BM_HokuyoSweep(benchmark::State& state) {
    const int threads = static_cast<int>(state.range(0));
    const RayCaster caster(tin_can_scene());
    const HokuyoParams params;
    const Pose view = default_view();
    std::size_t points = 0;
    for (auto _ : state) {
        Scan scan = hokuyo_sweep(caster, view, params, 0, threads);
        points = scan.size();
        benchmark::DoNotOptimize(scan.points_E.data());
    }
    state.counters["points_per_s"] =
        benchmark::Counter(static_cast<double>(points), benchmark::Counter::kIsIterationInvariantRate);
    state.counters["points"] = static_cast<double>(points);
    state.counters["threads"] = threads;
}

void BM_BuildRayCaster(benchmark::State& state) {
    for (auto _ : state) {
        RayCaster caster(tin_can_scene());
        benchmark::DoNotOptimize(caster.num_triangles());
    }
}

}  // namespace

BENCHMARK(BM_RayCast)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_HokuyoSweep)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BuildRayCaster)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
