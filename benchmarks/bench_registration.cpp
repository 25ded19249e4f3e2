// GICP_3P and GICP_6P (taskgrasp) side by side with PCL's pcl::GeneralizedIterativeClosestPoint
// on the same scan pairs: two prepared Hokuyo sweeps of the library box on the table, 45 deg
// apart, cropped to a 1 m cube around the box (about 10k points each), the second scan offset by
// 5 cm / 10 deg about the box centre. Counters: error of the estimate at the box centre (mm),
// rotation error (deg), thesis TS at the W origin (mm), iterations, converged, points.
// Appendix-B parameters for all three. Arg 0: range noise in mm (the simulator default is 10).
#include <benchmark/benchmark.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include "taskgrasp/core/point_cloud_io.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/perception/filters.hpp"
#include "taskgrasp/registration/gicp.hpp"
#include "taskgrasp/registration/planar_search.hpp"
#include "taskgrasp/registration/scan_pipeline.hpp"
#include "taskgrasp/registration/transform_similarity.hpp"
#include "taskgrasp/sim/lidar.hpp"
#include "taskgrasp/sim/object_library.hpp"
#include "taskgrasp/sim/raycaster.hpp"
#include "taskgrasp/sim/scene_builder.hpp"

using namespace taskgrasp;
using namespace taskgrasp::registration;

namespace {

constexpr double kDeg = M_PI / 180.0;

struct Pair {
    PointCloud source, target;
    Pose T_off;  // source = T_off * (scan in W); ideal T_target_source = T_off^-1
    Eigen::Vector3d center;
};

const Pair& pair_for(int noise_mm) {
    static std::map<int, std::unique_ptr<Pair>> cache;
    auto& slot = cache[noise_mm];
    if (slot) return *slot;
    sim::Scene scene("box");
    sim::add_table(scene, sim::TableSpec{});
    sim::add_object_on_table(scene, "box", sim::make_library_object("box"), Eigen::Vector2d(1.3, 0.0));
    const Eigen::Vector3d center(1.3, 0.0, 0.72 + 0.075);
    const sim::RayCaster caster(scene);
    sim::HokuyoParams hp;
    hp.range.range_sigma = noise_mm * 1e-3;
    auto scan = [&](double az, std::uint64_t seed) {
        const Pose T_W_E = view_pose_around(center, az * kDeg, 30.0 * kDeg, 1.2);
        const sim::Scan s = sim::hokuyo_sweep(caster, T_W_E, hp, seed, 2);
        Pose T_W_O = Pose::Identity();
        T_W_O.translation() = center;
        const PointCloud cropped = perception::crop_box(PointCloud(s.points_W()), T_W_O,
                                                        Eigen::Vector3d::Constant(1.0));
        return prepare_scan(cropped, T_W_E.translation().transpose()).cloud;
    };
    slot = std::make_unique<Pair>();
    slot->center = center;
    Pose T = Pose::Identity();
    T.linear() = Eigen::AngleAxisd(10.0 * kDeg, Eigen::Vector3d(0.3, -0.2, 1.0).normalized()).toRotationMatrix();
    T.translation() = center - T.linear() * center + 0.05 * Eigen::Vector3d(1.0, -1.0, 0.5).normalized();
    slot->T_off = T;
    slot->target = scan(180.0, 1);
    slot->source = scan(225.0, 2).transformed(T);
    return *slot;
}

void report(benchmark::State& state, const Pair& p, const Pose& T_est, int iterations, bool converged) {
    const Pose E = T_est * p.T_off;
    state.counters["err_mm"] = (E * p.center - p.center).norm() * 1e3;
    state.counters["rot_deg"] = Eigen::AngleAxisd(E.linear()).angle() / kDeg;
    state.counters["ts_mm"] = transform_similarity(T_est, p.T_off.inverse()) * 1e3;
    state.counters["iterations"] = iterations;
    state.counters["converged"] = converged ? 1 : 0;
    state.counters["src_pts"] = static_cast<double>(p.source.size());
    state.counters["tgt_pts"] = static_cast<double>(p.target.size());
}

void run_taskgrasp(benchmark::State& state, Method method) {
    const Pair& p = pair_for(static_cast<int>(state.range(0)));
    GicpParams params;
    params.method = method;
    RegistrationResult r;
    for (auto _ : state) {
        r = register_scans(p.source, p.target, params);
        benchmark::DoNotOptimize(r);
    }
    report(state, p, r.T_target_source, r.iterations, r.converged);
}

void BM_Gicp3P(benchmark::State& state) { run_taskgrasp(state, Method::kGicp3P); }
void BM_Gicp6P(benchmark::State& state) { run_taskgrasp(state, Method::kGicp6P); }

pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl(const PointCloud& c) {
    auto out = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    out->resize(c.size());
    for (Eigen::Index i = 0; i < c.points.rows(); ++i) {
        (*out)[static_cast<std::size_t>(i)].getVector3fMap() = c.points.row(i).cast<float>();
    }
    return out;
}

// Exposes the iteration count PCL keeps protected.
struct PclGicp : pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> {
    int iterations() const { return nr_iterations_; }
};

struct PclOutcome {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    bool converged = false;
    int iterations = 0;
};

/// PCL's GICP with the appendix-B parameters, from the identity.
PclOutcome pcl_gicp(const pcl::PointCloud<pcl::PointXYZ>::Ptr& src, const pcl::PointCloud<pcl::PointXYZ>::Ptr& tgt) {
    PclGicp gicp;
    gicp.setInputSource(src);
    gicp.setInputTarget(tgt);
    gicp.setMaximumIterations(200);
    gicp.setMaxCorrespondenceDistance(0.125);
    gicp.setTransformationEpsilon(1e-10);
    gicp.setEuclideanFitnessEpsilon(1e-3);
    pcl::PointCloud<pcl::PointXYZ> aligned;
    gicp.align(aligned);
    return {gicp.getFinalTransformation().cast<double>(), gicp.hasConverged(), gicp.iterations()};
}

void BM_PclGicp(benchmark::State& state) {
    const Pair& p = pair_for(static_cast<int>(state.range(0)));
    const auto src = to_pcl(p.source), tgt = to_pcl(p.target);
    PclOutcome r;
    for (auto _ : state) r = pcl_gicp(src, tgt);
    report(state, p, pose_from_matrix(r.T, "pcl", 1e-4), r.iterations, r.converged);
}

}  // namespace

// The modelling loop's registration: the box's points above the table (z > 2 cm over it) of
// the same two sweeps, the second off by a base-like planar error of (0.20, -0.10) m and 8 deg
// about the W origin; the correlative x / y / yaw search, then planar GICP_6P from its result.
struct ObjectPair {
    PointCloud source, target;
    Pose T_off;
    Eigen::Vector3d center;
};

const ObjectPair& object_pair() {
    static std::unique_ptr<ObjectPair> slot;
    if (slot) return *slot;
    const Pair& full = pair_for(10);
    auto above_table = [](const PointCloud& c) {
        std::vector<int> keep;
        for (Eigen::Index i = 0; i < c.points.rows(); ++i)
            if (c.points(i, 2) > 0.74) keep.push_back(static_cast<int>(i));
        return c.select(keep);
    };
    slot = std::make_unique<ObjectPair>();
    slot->center = full.center;
    slot->T_off = Pose::Identity();
    slot->T_off.linear() = Eigen::AngleAxisd(8.0 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    slot->T_off.translation() = Eigen::Vector3d(0.20, -0.10, 0.0);
    slot->target = above_table(full.target);
    // Undo the 6-DOF benchmark offset of the full pair, then apply the planar one.
    slot->source = above_table(full.source.transformed(full.T_off.inverse())).transformed(slot->T_off);
    return *slot;
}

void object_report(benchmark::State& state, const ObjectPair& p, const Pose& T_est) {
    const Pose E = T_est * p.T_off;
    state.counters["err_mm"] = (E * p.center - p.center).norm() * 1e3;
    state.counters["rot_deg"] = Eigen::AngleAxisd(E.linear()).angle() / kDeg;
    state.counters["src_pts"] = static_cast<double>(p.source.size());
    state.counters["tgt_pts"] = static_cast<double>(p.target.size());
}

void BM_PlanarSearch(benchmark::State& state) {
    const ObjectPair& p = object_pair();
    PlanarSearchResult r;
    for (auto _ : state) {
        r = planar_search(p.source, p.target);
        benchmark::DoNotOptimize(r);
    }
    object_report(state, p, r.T_target_source);
    state.counters["hypotheses"] = static_cast<double>(r.hypotheses);
}

void BM_PlanarSearchThenGicp6P(benchmark::State& state) {
    const ObjectPair& p = object_pair();
    GicpParams params;
    params.planar = true;
    RegistrationResult r;
    for (auto _ : state) {
        r = register_scans(p.source, p.target, params, planar_search(p.source, p.target).T_target_source);
        benchmark::DoNotOptimize(r);
    }
    object_report(state, p, r.T_target_source);
    state.counters["iterations"] = r.iterations;
    state.counters["converged"] = r.converged ? 1 : 0;
}

void BM_Gicp6PFromOdometry(benchmark::State& state) {
    const ObjectPair& p = object_pair();
    GicpParams params;
    RegistrationResult r;
    for (auto _ : state) {
        r = register_scans(p.source, p.target, params);
        benchmark::DoNotOptimize(r);
    }
    object_report(state, p, r.T_target_source);
    state.counters["converged"] = r.converged ? 1 : 0;
}

BENCHMARK(BM_PlanarSearch)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_PlanarSearchThenGicp6P)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_Gicp6PFromOdometry)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_Gicp3P)->Arg(10)->Arg(0)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_Gicp6P)->Arg(10)->Arg(0)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_PclGicp)->Arg(10)->Arg(0)->Unit(benchmark::kMillisecond)->Iterations(1);

// PCL's GICP on pairs written by benchmarks/bench_registration_peers.py (TASKGRASP_BENCH_PAIRS:
// a file of lines "index source.pcd target.pcd"), so that PCL runs on exactly the clouds the
// Python peers get; the estimate goes out as counters T0..T15 (row-major).
void pcl_on_pair(benchmark::State& state, const PointCloud& source, const PointCloud& target) {
    const auto src = to_pcl(source), tgt = to_pcl(target);
    PclOutcome r;
    for (auto _ : state) r = pcl_gicp(src, tgt);
    for (int i = 0; i < 16; ++i) state.counters["T" + std::to_string(i)] = r.T(i / 4, i % 4);
    state.counters["iterations_done"] = r.iterations;
}

int main(int argc, char** argv) {
    if (const char* list = std::getenv("TASKGRASP_BENCH_PAIRS")) {
        std::ifstream in(list);
        std::string index, source, target;
        while (in >> index >> source >> target) {
            auto s = std::make_shared<PointCloud>(read_point_cloud(source));
            auto t = std::make_shared<PointCloud>(read_point_cloud(target));
            benchmark::RegisterBenchmark(("BM_PclGicpOnPair/" + index).c_str(),
                                         [s, t](benchmark::State& st) { pcl_on_pair(st, *s, *t); })
                ->Unit(benchmark::kMillisecond)
                ->Iterations(1);
        }
    }
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
