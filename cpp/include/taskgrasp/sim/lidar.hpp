// Lidar models: a range sensor casts a fixed beam pattern from one or more sensor poses
// (lines), with seeded Gaussian range noise, a range window and a grazing-incidence cut-off.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "taskgrasp/sim/raycaster.hpp"

namespace taskgrasp::sim {

constexpr double kDegree = M_PI / 180.0;

/// What a beam return obeys. Ranges in m, angles in rad.
struct RangeModel {
    double min_range = 0.02;
    double max_range = 5.6;
    double range_sigma = 0.01;       ///< standard deviation of Gaussian range noise
    double max_incidence = 80.0 * kDegree;  ///< no return when the beam meets the surface more
                                     ///< obliquely than this (angle to the normal; 80 deg)
};

/// Hokuyo URG-04LX on the wrist, swept about the sensor's y axis to make a 3D scan. The scan
/// plane is the x-y plane of frame E, beams from -fov/2 to +fov/2 about +x (x looks at the
/// object, thesis 3.3).
struct HokuyoParams {
    int beams = 682;
    double fov = 239.77 * kDegree;
    double sweep = 40.0 * kDegree;         ///< total wrist pan, centred on the view pose
    double sweep_step = 0.25 * kDegree;    ///< pan between consecutive lines
    double scan_rate_hz = 10.0;      ///< lines per second (gives the sweep's duration)
    RangeModel range{};
};

/// Velodyne HDL-32E: 32 lasers from min to max elevation, a full turn in azimuth steps.
/// Frame V: x forward, z up.
struct VelodyneParams {
    int lasers = 32;
    double min_elevation = -30.67 * kDegree;
    double max_elevation = 10.67 * kDegree;
    int azimuth_steps = 2250;         ///< 0.16 deg, a full turn
    RangeModel range{0.5, 70.0, 0.02, 85.0 * kDegree};
};

/// Returns counted by what became of their ray; nothing is dropped uncounted.
struct ScanStats {
    std::size_t rays = 0;
    std::size_t returns = 0;
    std::size_t no_hit = 0;        ///< nothing within max_range along the ray
    std::size_t out_of_range = 0;  ///< hit, but the noisy range fell outside [min, max]
    std::size_t grazing = 0;       ///< hit beyond the incidence cut-off
};

/// One scan: every return with the pose it was taken from.
struct Scan {
    std::vector<Pose> sensor_poses;  ///< T_W_E of every line
    Points points_E;                 ///< return i in the frame of sensor_poses[line(i)] (m)
    Eigen::VectorXi line;            ///< line (sensor pose) of each return
    Eigen::VectorXi beam;            ///< beam index within its line
    Eigen::VectorXi element_id;      ///< scene element hit (ground truth)
    Points true_normals_W;           ///< true surface normal at the hit (ground truth)
    ScanStats stats;
    double duration_s = 0.0;         ///< time the sensor needs for the scan

    std::size_t size() const { return static_cast<std::size_t>(points_E.rows()); }
    /// Returns mapped into W.
    Points points_W() const;
    /// Sensor origin in W of every return.
    Points origins_W() const;
};

/// Casts `directions_E` (unit, sensor frame) from every pose in `poses` (one line each).
/// Noise for ray (line l, beam b) is draw l * B + b of `seed`, so the scan is the same for a
/// seed whatever the thread count. Throws InvalidInput for empty poses or directions, or an
/// invalid range model.
Scan simulate_scan(const RayCaster& caster, const std::vector<Pose>& poses,
                   const Points& directions_E, const RangeModel& range, std::uint64_t seed,
                   int threads = 0);

/// Unit beam directions of one Hokuyo line in frame E, ordered by angle.
Points hokuyo_directions(const HokuyoParams& params);
/// Sensor pose of every line of a sweep centred on T_W_E (rotations about E's y axis).
std::vector<Pose> hokuyo_sweep_poses(const Pose& T_W_E, const HokuyoParams& params);
/// A full wrist sweep from the view pose T_W_E.
Scan hokuyo_sweep(const RayCaster& caster, const Pose& T_W_E, const HokuyoParams& params,
                  std::uint64_t seed, int threads = 0);

/// Unit beam directions of the Velodyne in frame V, laser-major.
Points velodyne_directions(const VelodyneParams& params);
/// One full Velodyne turn from T_W_V.
Scan velodyne_scan(const RayCaster& caster, const Pose& T_W_V, const VelodyneParams& params,
                   std::uint64_t seed, int threads = 0);

}  // namespace taskgrasp::sim
