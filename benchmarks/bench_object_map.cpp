// The object map M and NBV ranking (issue 4 targets): one full wrist-Hokuyo sweep of the tin-can
// scene inserted into M (0.70 x 0.70 x 0.50 m at 0.8 cm; target under 50 ms), and the 300
// candidate views ranked on the resulting map (target under 0.2 s).
#include <benchmark/benchmark.h>

#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/mapping/object_grid.hpp"
#include "taskgrasp/nbv/next_best_view.hpp"
#include "taskgrasp/sim/lidar.hpp"
#include "taskgrasp/sim/object_library.hpp"
#include "taskgrasp/sim/raycaster.hpp"
#include "taskgrasp/sim/scene_builder.hpp"

using namespace taskgrasp;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Setup {
    Pose T_W_O = Pose::Identity();
    Eigen::Vector3d size{0.7, 0.7, 0.5};
    Points origins, endpoints;
    std::vector<std::uint8_t> returns;
    Setup() {
        sim::Scene scene;
        sim::add_room(scene, sim::RoomSpec{});
        sim::add_table(scene, sim::TableSpec{});
        sim::add_object_on_table(scene, "tin_can", sim::make_library_object("tin_can"), {1.3, 0.0});
        T_W_O.translation() = Eigen::Vector3d(1.3, 0.0, 0.72 + 0.25 - 0.1);
        const Eigen::Vector3d c(1.3, 0.0, 0.85);
        const sim::RayCaster caster(scene);
        const sim::Scan scan = sim::hokuyo_sweep(caster, view_pose_around(c, kPi, 30 * kPi / 180, 1.2),
                                                 sim::HokuyoParams{}, 0, 0);
        endpoints = scan.points_W();
        origins = scan.origins_W();
        returns.assign(static_cast<std::size_t>(endpoints.rows()), 1);
    }
};

const Setup& setup() {
    static const Setup s;
    return s;
}

void BM_InsertSweepIntoObjectMap(benchmark::State& state) {
    const Setup& s = setup();
    for (auto _ : state) {
        mapping::ObjectGrid g(s.T_W_O, s.size);
        benchmark::DoNotOptimize(g.insert_rays(s.origins, s.endpoints, s.returns, static_cast<int>(state.range(0))));
    }
    state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(s.endpoints.rows()),
                                                      benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Rank300Views(benchmark::State& state) {
    const Setup& s = setup();
    mapping::ObjectGrid g(s.T_W_O, s.size);
    g.insert_rays(s.origins, s.endpoints, s.returns);
    const auto views = nbv::sample_views(s.T_W_O.translation(), nbv::ViewSamplingParams{});
    // The default ranking rays: every 4th of 682 beams over 239.77 deg, every 8th of 161 lines.
    const Points dirs = nbv::frustum_directions(239.77 * kPi / 180, 171, 40 * kPi / 180, 21);
    nbv::RankParams p;
    p.threads = static_cast<int>(state.range(0));
    for (auto _ : state) benchmark::DoNotOptimize(nbv::rank_views(g, views, dirs, p));
}

}  // namespace

BENCHMARK(BM_InsertSweepIntoObjectMap)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Rank300Views)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
