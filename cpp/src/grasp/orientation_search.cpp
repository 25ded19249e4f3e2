#include "taskgrasp/grasp/orientation_search.hpp"

#include <cmath>
#include <array>
#include <map>
#include <tuple>

#include "taskgrasp/core/error.hpp"

namespace taskgrasp::grasp {

std::vector<double> angle_range(double start, double stop, double step) {
    if (!std::isfinite(start) || !std::isfinite(stop) || !std::isfinite(step)) {
        throw InvalidInput("angle range bounds and step must be finite (rad)");
    }
    if (!(step > 0.0)) throw InvalidInput("angle range step must be > 0 rad");
    if (stop < start) throw InvalidInput("angle range needs stop >= start");
    std::vector<double> values;
    // The tolerance keeps [0, 2pi) at pi/6 from gaining a 13th value through rounding.
    for (int i = 0;; ++i) {
        const double v = start + i * step;
        if (v >= stop - 1e-9 * step) break;
        values.push_back(v);
    }
    return values;
}

Eigen::Matrix3d search_rotation(double roll, double pitch, double yaw) {
    const double half_pi = 1.5707963267948966;
    return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(half_pi - pitch, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
        .toRotationMatrix();
}

std::vector<Orientation> distinct_orientations(const OrientationSearch& search,
                                               std::size_t* duplicates) {
    if (search.roll.empty() || search.pitch.empty() || search.yaw.empty()) {
        throw InvalidInput("orientation search needs at least one roll, pitch and yaw angle");
    }
    for (const auto* axis : {&search.roll, &search.pitch, &search.yaw}) {
        for (double a : *axis) {
            if (!std::isfinite(a)) throw InvalidInput("orientation search angles must be finite");
        }
    }
    // Rotations are compared by their entries rounded to 1e-6: two search angles that give the
    // same matrix up to rounding are one orientation.
    std::map<std::array<long long, 9>, int> seen;
    std::vector<Orientation> out;
    std::size_t dropped = 0;
    for (double r : search.roll) {
        for (double p : search.pitch) {
            for (double y : search.yaw) {
                Orientation o{r, p, y, search_rotation(r, p, y)};
                std::array<long long, 9> key{};
                for (int i = 0; i < 9; ++i) key[i] = std::llround(o.R_W_g(i / 3, i % 3) * 1e6);
                if (!seen.emplace(key, 0).second) {
                    ++dropped;
                    continue;
                }
                out.push_back(o);
            }
        }
    }
    if (duplicates) *duplicates = dropped;
    return out;
}

}  // namespace taskgrasp::grasp
