#include "taskgrasp/sim/lidar.hpp"

#include <cmath>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/random.hpp"

namespace taskgrasp::sim {
namespace {

void check_range(const RangeModel& r) {
    if (!(r.min_range >= 0.0) || !(r.max_range > r.min_range) || !std::isfinite(r.max_range)) {
        throw InvalidInput("lidar range model: need 0 <= min_range < max_range < inf (m)");
    }
    if (!(r.range_sigma >= 0.0) || !std::isfinite(r.range_sigma)) {
        throw InvalidInput("lidar range model: range_sigma must be finite and >= 0 (m)");
    }
    if (!(r.max_incidence > 0.0 && r.max_incidence <= M_PI / 2)) {
        throw InvalidInput("lidar range model: max_incidence must be in (0, pi/2] rad");
    }
}

}  // namespace

Points Scan::points_W() const {
    Points out(points_E.rows(), 3);
    for (Eigen::Index i = 0; i < points_E.rows(); ++i) {
        out.row(i) = (sensor_poses[static_cast<std::size_t>(line(i))] *
                      Eigen::Vector3d(points_E.row(i).transpose()))
                         .transpose();
    }
    return out;
}

Points Scan::origins_W() const {
    Points out(points_E.rows(), 3);
    for (Eigen::Index i = 0; i < points_E.rows(); ++i) {
        out.row(i) = sensor_poses[static_cast<std::size_t>(line(i))].translation().transpose();
    }
    return out;
}

Scan simulate_scan(const RayCaster& caster, const std::vector<Pose>& poses,
                   const Points& directions_E, const RangeModel& range, std::uint64_t seed,
                   int threads) {
    if (poses.empty()) throw InvalidInput("simulate_scan: no sensor poses");
    if (directions_E.rows() == 0) throw InvalidInput("simulate_scan: no beam directions");
    check_range(range);
    const Eigen::Index beams = directions_E.rows();
    // Unit beams once, so that ranges, incidence and points all use the same directions.
    Points unit_E = directions_E;
    for (Eigen::Index b = 0; b < beams; ++b) {
        const double n = unit_E.row(b).norm();
        if (!(n > 1e-12) || !std::isfinite(n)) {
            throw InvalidInput("simulate_scan: beam direction " + std::to_string(b) +
                               " is zero or not finite");
        }
        unit_E.row(b) /= n;
    }
    const Eigen::Index rays = static_cast<Eigen::Index>(poses.size()) * beams;
    Points origins(rays, 3), dirs(rays, 3);
    for (std::size_t l = 0; l < poses.size(); ++l) {
        const Eigen::Matrix3d R = poses[l].linear();
        const Eigen::RowVector3d o = poses[l].translation().transpose();
        const auto base = static_cast<Eigen::Index>(l) * beams;
        dirs.middleRows(base, beams) = unit_E * R.transpose();
        origins.middleRows(base, beams).rowwise() = o;
    }
    // Cast to the longest range noise could still bring inside the window (+5 sigma) and
    // classify afterwards, so out-of-range returns are counted, not silently lost.
    const RayHits hits =
        caster.cast(origins, dirs, 0.0, range.max_range + 5.0 * range.range_sigma + 1e-6, threads);
    const double cos_max = std::cos(range.max_incidence);
    const std::uint64_t stream = derive_seed(seed, 0x6C696461ULL);

    Scan scan;
    scan.sensor_poses = poses;
    scan.stats.rays = static_cast<std::size_t>(rays);
    std::vector<Eigen::Index> kept;
    std::vector<double> kept_range;
    kept.reserve(hits.hits);
    for (Eigen::Index i = 0; i < rays; ++i) {
        if (hits.element_id(i) < 0) {
            ++scan.stats.no_hit;
            continue;
        }
        const double cos_incidence = -dirs.row(i).dot(hits.normal.row(i));  // dirs are unit
        if (cos_incidence < cos_max) {  // includes back faces (cos < 0)
            ++scan.stats.grazing;
            continue;
        }
        const double r = hits.distance(i) +
                         range.range_sigma * standard_normal(stream, static_cast<std::uint64_t>(i));
        if (r < range.min_range || r > range.max_range) {
            ++scan.stats.out_of_range;
            continue;
        }
        kept.push_back(i);
        kept_range.push_back(r);
    }
    const auto m = static_cast<Eigen::Index>(kept.size());
    scan.points_E.resize(m, 3);
    scan.line.resize(m);
    scan.beam.resize(m);
    scan.element_id.resize(m);
    scan.true_normals_W.resize(m, 3);
    for (Eigen::Index k = 0; k < m; ++k) {
        const Eigen::Index i = kept[static_cast<std::size_t>(k)];
        scan.line(k) = static_cast<int>(i / beams);
        scan.beam(k) = static_cast<int>(i % beams);
        scan.points_E.row(k) = kept_range[static_cast<std::size_t>(k)] * unit_E.row(scan.beam(k));
        scan.element_id(k) = hits.element_id(i);
        scan.true_normals_W.row(k) = hits.normal.row(i);
    }
    scan.stats.returns = static_cast<std::size_t>(m);
    return scan;
}

Points hokuyo_directions(const HokuyoParams& p) {
    if (p.beams < 2) throw InvalidInput("Hokuyo: beams must be >= 2");
    if (!(p.fov > 0.0 && p.fov < 2 * M_PI)) throw InvalidInput("Hokuyo: fov must be in (0, 2 pi) rad");
    Points dirs(p.beams, 3);
    const double step = p.fov / (p.beams - 1);
    for (int b = 0; b < p.beams; ++b) {
        const double a = -0.5 * p.fov + b * step;
        dirs.row(b) << std::cos(a), std::sin(a), 0.0;
    }
    return dirs;
}

std::vector<Pose> hokuyo_sweep_poses(const Pose& T_W_E, const HokuyoParams& p) {
    if (!(p.sweep >= 0.0 && p.sweep < M_PI)) throw InvalidInput("Hokuyo: sweep must be in [0, pi) rad");
    if (!(p.sweep_step > 0.0)) throw InvalidInput("Hokuyo: sweep_step must be > 0 rad");
    const int lines = static_cast<int>(std::floor(p.sweep / p.sweep_step + 1e-9)) + 1;
    if (lines > 100000) throw ResourceLimit("Hokuyo: more than 100000 sweep lines requested");
    std::vector<Pose> poses;
    poses.reserve(static_cast<std::size_t>(lines));
    const double start = -0.5 * (lines - 1) * p.sweep_step;
    for (int l = 0; l < lines; ++l) {
        Pose T = T_W_E;
        T.linear() = T_W_E.linear() *
                     Eigen::AngleAxisd(start + l * p.sweep_step, Eigen::Vector3d::UnitY()).toRotationMatrix();
        poses.push_back(T);
    }
    return poses;
}

Scan hokuyo_sweep(const RayCaster& caster, const Pose& T_W_E, const HokuyoParams& p,
                  std::uint64_t seed, int threads) {
    if (!(p.scan_rate_hz > 0.0)) throw InvalidInput("Hokuyo: scan_rate_hz must be > 0");
    Scan scan = simulate_scan(caster, hokuyo_sweep_poses(T_W_E, p), hokuyo_directions(p), p.range,
                              seed, threads);
    scan.duration_s = static_cast<double>(scan.sensor_poses.size()) / p.scan_rate_hz;
    return scan;
}

Points velodyne_directions(const VelodyneParams& p) {
    if (p.lasers < 1 || p.azimuth_steps < 1) throw InvalidInput("Velodyne: lasers and azimuth_steps must be >= 1");
    if (!(p.max_elevation >= p.min_elevation) || std::abs(p.min_elevation) >= M_PI / 2 ||
        std::abs(p.max_elevation) >= M_PI / 2) {
        throw InvalidInput("Velodyne: need -pi/2 < min_elevation <= max_elevation < pi/2 rad");
    }
    Points dirs(static_cast<Eigen::Index>(p.lasers) * p.azimuth_steps, 3);
    const double el_step = p.lasers > 1 ? (p.max_elevation - p.min_elevation) / (p.lasers - 1) : 0.0;
    for (int l = 0; l < p.lasers; ++l) {
        const double el = p.min_elevation + l * el_step;
        for (int a = 0; a < p.azimuth_steps; ++a) {
            const double az = 2 * M_PI * a / p.azimuth_steps;
            dirs.row(static_cast<Eigen::Index>(l) * p.azimuth_steps + a)
                << std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el);
        }
    }
    return dirs;
}

Scan velodyne_scan(const RayCaster& caster, const Pose& T_W_V, const VelodyneParams& p,
                   std::uint64_t seed, int threads) {
    Scan scan = simulate_scan(caster, {T_W_V}, velodyne_directions(p), p.range, seed, threads);
    scan.duration_s = 0.1;  // one turn at the HDL-32E's 10 Hz
    return scan;
}

}  // namespace taskgrasp::sim
