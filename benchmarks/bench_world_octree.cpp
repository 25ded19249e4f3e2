// World octree W throughput: initialisation of the room (every leaf occupied), a full Velodyne
// turn and a full Hokuyo wrist sweep from the simulator inserted into W, and the queries of the
// planners. Reports rays/s as counters; never asserts timings.
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/mapping/world_octree.hpp"
#include "taskgrasp/mapping/world_octree_fcl.hpp"
#include "taskgrasp/sim/lidar.hpp"
#include "taskgrasp/sim/scene_builder.hpp"

using namespace taskgrasp;
using namespace taskgrasp::mapping;

namespace {

const sim::Scene& tin_can_scene() {
    static const sim::Scene scene = [] {
        sim::Scene s("tin_can");
        sim::add_room(s, sim::RoomSpec{});
        sim::add_table(s, sim::TableSpec{});
        sim::add_object_on_table(s, "tin_can", sim::make_library_object("tin_can"), Eigen::Vector2d(1.3, 0.0));
        sim::set_default_object_region(s, Eigen::Vector3d(0.7, 0.7, 0.5));
        return s;
    }();
    return scene;
}

const sim::RayCaster& caster() {
    static const sim::RayCaster c(tin_can_scene());
    return c;
}

// The default room of RoomSpec (6 x 6 m around (1, 0), walls 2.5 m).
const Eigen::Vector3d kRoomMin(-2.0, -3.0, 0.0), kRoomMax(4.0, 3.0, 2.5);
// PowerBot footprint of appendix B (x -0.545 .. 0.370, y -0.35 .. 0.35) and the volume above it.
const WorldBox kFootprint{Pose(Eigen::Translation3d(-0.0875, 0.0, 1.0)), Eigen::Vector3d(0.915, 0.70, 2.0)};

WorldOctree fresh_world(const Eigen::Vector3d& lo = kRoomMin, const Eigen::Vector3d& hi = kRoomMax) {
    WorldOctree w(lo, hi);
    w.free_box(kFootprint);
    w.free_box(tin_can_scene().object_region().T_W_B, tin_can_scene().object_region().size);
    return w;
}

const sim::Scan& velodyne() {
    static const sim::Scan s = sim::velodyne_scan(caster(), Pose(Eigen::Translation3d(0.0, 0.0, 1.8)),
                                                  sim::VelodyneParams{}, 1);
    return s;
}

const sim::Scan& hokuyo() {
    static const sim::Scan s = [] {
        const Pose view = view_pose_around(tin_can_scene().object_region().T_W_B.translation(), M_PI,
                                           30.0 * sim::kDegree, 1.2);
        return sim::hokuyo_sweep(caster(), view, sim::HokuyoParams{}, 1);
    }();
    return s;
}

void BM_InitRoom(benchmark::State& state) {
    // Arg: room edge scale (1: the 6 x 6 x 2.5 m room; 4: 24 x 24 x 2.5 m).
    const double k = static_cast<double>(state.range(0));
    const Eigen::Vector3d lo(-3.0 * k + 1.0, -3.0 * k, 0.0), hi(3.0 * k + 1.0, 3.0 * k, 2.5);
    std::size_t nodes = 0, bytes = 0;
    std::int64_t cells = 0;
    for (auto _ : state) {
        WorldOctree w(lo, hi);
        nodes = w.tree_nodes();
        bytes = w.memory_bytes();
        cells = w.room_cells();
        benchmark::DoNotOptimize(nodes);
    }
    state.counters["leaves"] = static_cast<double>(cells);
    state.counters["tree_nodes"] = static_cast<double>(nodes);
    state.counters["memory_kib"] = static_cast<double>(bytes) / 1024.0;
}

// The naive initialisation for comparison: every leaf set one by one, then pruned.
void BM_InitRoomLeafByLeaf(benchmark::State& state) {
    const double k = static_cast<double>(state.range(0));
    const Eigen::Vector3d lo(-3.0 * k + 1.0, -3.0 * k, 0.0), hi(3.0 * k + 1.0, 3.0 * k, 2.5);
    const float l = octomap::logodds(0.7);
    std::size_t nodes = 0, bytes = 0;
    for (auto _ : state) {
        octomap::OcTree tree(0.1);
        for (double z = lo.z() + 0.05; z < hi.z(); z += 0.1) {
            for (double y = lo.y() + 0.05; y < hi.y(); y += 0.1) {
                for (double x = lo.x() + 0.05; x < hi.x(); x += 0.1) tree.setNodeValue(x, y, z, l, true);
            }
        }
        tree.updateInnerOccupancy();
        tree.prune();
        nodes = tree.size();
        bytes = tree.memoryUsage();
        benchmark::DoNotOptimize(nodes);
    }
    state.counters["tree_nodes"] = static_cast<double>(nodes);
    state.counters["memory_kib"] = static_cast<double>(bytes) / 1024.0;
}

void insert_bench(benchmark::State& state, const sim::Scan& scan) {
    const int threads = static_cast<int>(state.range(0));
    const Points origins = scan.origins_W(), points = scan.points_W();
    const WorldOctree base = fresh_world();
    for (auto _ : state) {
        state.PauseTiming();
        WorldOctree w = base.clone();
        state.ResumeTiming();
        auto s = w.insert_scan(origins, points, {}, {}, SelfFilter::kDropRay, threads);
        benchmark::DoNotOptimize(s.cells_freed);
    }
    state.counters["rays_per_s"] =
        benchmark::Counter(static_cast<double>(origins.rows()), benchmark::Counter::kIsIterationInvariantRate);
    state.counters["rays"] = static_cast<double>(origins.rows());
    state.counters["threads"] = threads;
}

void BM_InsertVelodyneScan(benchmark::State& state) { insert_bench(state, velodyne()); }
void BM_InsertHokuyoSweep(benchmark::State& state) { insert_bench(state, hokuyo()); }

const WorldOctree& scanned_world() {
    static const WorldOctree w = [] {
        WorldOctree x = fresh_world();
        x.insert_scan(velodyne().origins_W(), velodyne().points_W());
        x.insert_scan(hokuyo().origins_W(), hokuyo().points_W());
        return x;
    }();
    return w;
}

// The footprint volume at the robot's own (notch-filtered) pose: free, so every one of its
// 10 x 7 x 20 leaves is looked up (the worst case; a blocked box returns at its first
// non-free leaf). Arg 1: yawed by 0.4 rad (an oriented box, separating-axis tests).
void BM_IsBoxFreeFootprint(benchmark::State& state) {
    const WorldOctree& w = scanned_world();
    WorldBox box = kFootprint;
    if (state.range(0) == 1) box.size = Eigen::Vector3d(0.6, 0.5, 1.8);
    if (state.range(0) == 1) box.T_W_B = box.T_W_B * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ());
    bool free = false;
    for (auto _ : state) {
        free = w.is_box_free(box);
        benchmark::DoNotOptimize(free);
    }
    state.counters["free"] = free ? 1.0 : 0.0;
}

void BM_RaysBlocked(benchmark::State& state) {
    // 300 views x 100 rays of about 1.2 m towards the object box (the NBV test).
    const int threads = static_cast<int>(state.range(0));
    const WorldOctree& w = scanned_world();
    const Eigen::Vector3d c = tin_can_scene().object_region().T_W_B.translation();
    Points origins(30000, 3), targets(30000, 3);
    for (int i = 0; i < 30000; ++i) {
        const double az = 2.0 * M_PI * (i / 100) / 300.0, el = 0.3 + 0.002 * (i % 100);
        origins.row(i) = (c + 1.2 * Eigen::Vector3d(std::cos(az) * std::cos(el), std::sin(az) * std::cos(el), std::sin(el))).transpose();
        targets.row(i) = c.transpose();
    }
    for (auto _ : state) {
        auto b = w.rays_blocked(origins, targets, 0.35, threads);
        benchmark::DoNotOptimize(b.data());
    }
    state.counters["rays_per_s"] = benchmark::Counter(30000.0, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["threads"] = threads;
}

void BM_FclExport(benchmark::State& state) {
    const WorldOctree& w = scanned_world();
    for (auto _ : state) {
        auto obj = to_fcl_collision_object(w);
        benchmark::DoNotOptimize(obj.get());
    }
}

}  // namespace

BENCHMARK(BM_InitRoom)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InitRoomLeafByLeaf)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InsertVelodyneScan)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_InsertHokuyoSweep)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_IsBoxFreeFootprint)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RaysBlocked)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FclExport)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
