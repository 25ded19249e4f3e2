#include "taskgrasp/mapping/object_grid.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/core/threads.hpp"

namespace taskgrasp::mapping {

namespace {

float log_odds(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }

void check_probability(double p, const char* what) {
    if (!(p > 0.0 && p < 1.0)) throw InvalidInput(std::string("object grid ") + what + " must be a probability in (0, 1)");
}

constexpr std::uint8_t kMarkFree = 1, kMarkHit = 2;

// Visits the cells of the segment a -> b (cell coordinates, a and b inside [0, dims]) with the
// Amanatides-Woo traversal; calls visit(cell) for each, in order, the last being b's cell.
template <class Visit>
void traverse(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3i& dims, Visit&& visit) {
    Eigen::Vector3i cell = a.array().floor().cast<int>().min((dims.array() - 1)).max(0);
    const Eigen::Vector3i last = b.array().floor().cast<int>().min((dims.array() - 1)).max(0);
    const Eigen::Vector3d d = b - a;
    Eigen::Vector3i step;
    Eigen::Vector3d t_max, t_delta;
    for (int i = 0; i < 3; ++i) {
        if (d[i] > 0) {
            step[i] = 1;
            t_delta[i] = 1.0 / d[i];
            t_max[i] = (cell[i] + 1 - a[i]) / d[i];
        } else if (d[i] < 0) {
            step[i] = -1;
            t_delta[i] = -1.0 / d[i];
            t_max[i] = (cell[i] - a[i]) / d[i];
        } else {
            step[i] = 0;
            t_delta[i] = 1e300;
            t_max[i] = 1e300;
        }
    }
    // A segment crosses at most dx + dy + dz + 1 cells; the bound guards against rounding.
    const int max_steps = (last - cell).cwiseAbs().sum() + 3;
    for (int s = 0; s < max_steps; ++s) {
        if (!visit(cell)) return;
        if (cell == last) return;
        int axis = 0;
        if (t_max[1] < t_max[axis]) axis = 1;
        if (t_max[2] < t_max[axis]) axis = 2;
        if (t_max[axis] > 1.0) return;  // left the segment
        cell[axis] += step[axis];
        t_max[axis] += t_delta[axis];
        if (cell[axis] < 0 || cell[axis] >= dims[axis]) return;
    }
}

}  // namespace

std::optional<std::pair<double, double>> clip_segment_to_box(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                            const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    double t0 = 0.0, t1 = 1.0;
    const Eigen::Vector3d d = b - a;
    for (int i = 0; i < 3; ++i) {
        if (std::abs(d[i]) < 1e-15) {
            if (a[i] < lo[i] || a[i] > hi[i]) return std::nullopt;
            continue;
        }
        double ta = (lo[i] - a[i]) / d[i], tb = (hi[i] - a[i]) / d[i];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1) return std::nullopt;
    }
    return std::make_pair(t0, t1);
}

ObjectGrid::ObjectGrid(const Pose& T_W_O, const Eigen::Vector3d& size, const ObjectGridParams& p)
    : T_W_O_(pose_from_matrix(T_W_O.matrix(), "object grid T_W_O")), size_(size), params_(p) {
    T_O_W_ = T_W_O_.inverse();
    if (!size.allFinite() || (size.array() <= 0).any()) throw InvalidInput("object grid size must be positive (m)");
    if (!(p.resolution > 0.0) || !std::isfinite(p.resolution)) throw InvalidInput("object grid resolution must be > 0 m");
    check_probability(p.prob_hit, "prob_hit");
    check_probability(p.prob_miss, "prob_miss");
    check_probability(p.clamp_min, "clamp_min");
    check_probability(p.clamp_max, "clamp_max");
    check_probability(p.free_below, "free_below");
    check_probability(p.occupied_above, "occupied_above");
    if (!(p.prob_hit > 0.5 && p.prob_miss < 0.5)) throw InvalidInput("object grid needs prob_hit > 0.5 > prob_miss");
    if (!(p.clamp_min < p.clamp_max)) throw InvalidInput("object grid needs clamp_min < clamp_max");
    if (!(p.free_below <= 0.5 && p.occupied_above >= 0.5 && p.free_below < p.occupied_above)) {
        throw InvalidInput("object grid needs free_below <= 0.5 <= occupied_above");
    }
    if (!(p.max_range > 0.0)) throw InvalidInput("object grid max_range must be > 0 m");
    const Eigen::Vector3d n = (size / p.resolution).array().ceil();
    if (n.prod() > double(1 << 28)) {
        // The count as a double: beyond 2^63 the cast to an integer would overflow (negative).
        std::ostringstream cells;
        cells.precision(3);
        cells << n.prod();
        throw ResourceLimit("object grid of " + cells.str() + " cells exceeds 2^28; use a coarser resolution or a "
                            "smaller box");
    }
    dims_ = n.cast<int>();
    lo_ = -size / 2;
    l_hit_ = log_odds(p.prob_hit);
    l_miss_ = log_odds(p.prob_miss);
    l_min_ = log_odds(p.clamp_min);
    l_max_ = log_odds(p.clamp_max);
    l_free_ = log_odds(p.free_below);
    l_occ_ = log_odds(p.occupied_above);
    const auto cells = static_cast<std::size_t>(dims_.x()) * dims_.y() * dims_.z();
    log_odds_.assign(cells, 0.0f);
    observed_.assign(cells, 0);
    states_.assign(cells, CellState::kUnknown);
    counts_.unknown = static_cast<std::int64_t>(cells);
}

Eigen::Vector3i ObjectGrid::cell_of_linear(std::int64_t i) const {
    const std::int64_t nx = dims_.x(), ny = dims_.y();
    return {static_cast<int>(i % nx), static_cast<int>((i / nx) % ny), static_cast<int>(i / (nx * ny))};
}

Eigen::Vector3i ObjectGrid::cell_of(const Eigen::Vector3d& p_W) const {
    return ((T_O_W_ * p_W - lo_) / params_.resolution).array().floor().cast<int>();
}

Eigen::Vector3d ObjectGrid::center_W(const Eigen::Vector3i& c) const {
    return T_W_O_ * (lo_ + (c.cast<double>().array() + 0.5).matrix() * params_.resolution);
}

double ObjectGrid::probability(const Eigen::Vector3i& cell) const {
    const double l = log_odds_[linear(cell)];
    return 1.0 / (1.0 + std::exp(-l));
}

InsertStats ObjectGrid::insert_rays(const Points& origins, const Points& endpoints,
                                    const std::vector<std::uint8_t>& is_return, int threads) {
    const Eigen::Index n = endpoints.rows();
    if (origins.rows() != 1 && origins.rows() != n) {
        throw InvalidInput("object grid insertion needs one origin or one per endpoint (" + std::to_string(n) + ")");
    }
    if (static_cast<Eigen::Index>(is_return.size()) != n) throw InvalidInput("object grid insertion needs one return flag per ray");
    if (!origins.allFinite() || !endpoints.allFinite()) throw InvalidInput("object grid rays must be finite");
    InsertStats st;
    st.rays = n;
    const double res = params_.resolution;
    const Eigen::Vector3d hi = -lo_;
    std::vector<std::uint8_t> marks(log_odds_.size(), 0);
    std::int64_t in_box = 0, hits = 0;
    const int nt = resolve_threads(threads);
#pragma omp parallel for schedule(dynamic, 256) num_threads(nt) reduction(+ : in_box, hits)
    for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Vector3d o = T_O_W_ * Eigen::Vector3d(origins.row(origins.rows() == 1 ? 0 : i).transpose());
        Eigen::Vector3d e = T_O_W_ * Eigen::Vector3d(endpoints.row(i).transpose());
        bool hit = is_return[static_cast<std::size_t>(i)] != 0;
        const double len = (e - o).norm();
        if (len > params_.max_range) {
            e = o + (e - o) * (params_.max_range / len);
            hit = false;  // beyond the sensor model's range: free space only
        }
        const auto clip = clip_segment_to_box(o, e, lo_, hi);
        if (!clip) continue;
        ++in_box;
        const bool end_inside = hit && clip->second >= 1.0;
        const Eigen::Vector3d a = (o + clip->first * (e - o) - lo_) / res;
        const Eigen::Vector3d b = (o + clip->second * (e - o) - lo_) / res;
        const Eigen::Vector3i end_cell = b.array().floor().cast<int>().min(dims_.array() - 1).max(0);
        traverse(a, b, dims_, [&](const Eigen::Vector3i& c) {
            const std::uint8_t m = (end_inside && c == end_cell) ? kMarkHit : kMarkFree;
            std::uint8_t& slot = marks[static_cast<std::size_t>(linear(c))];
#pragma omp atomic update
            slot |= m;
            return true;
        });
        if (end_inside) ++hits;
    }
    st.rays_in_box = in_box;
    st.hits_in_box = hits;
    std::int64_t updated = 0;
    const auto cells = static_cast<std::int64_t>(marks.size());
#pragma omp parallel for schedule(static) num_threads(nt) reduction(+ : updated)
    for (std::int64_t c = 0; c < cells; ++c) {
        const std::uint8_t m = marks[static_cast<std::size_t>(c)];
        if (m == 0) continue;
        float& l = log_odds_[static_cast<std::size_t>(c)];
        l = std::clamp(l + ((m & kMarkHit) ? l_hit_ : l_miss_), l_min_, l_max_);
        observed_[static_cast<std::size_t>(c)] = 1;
        ++updated;
    }
    st.cells_updated = updated;
    classify(threads);
    return st;
}

void ObjectGrid::classify(int threads) {
    const auto cells = static_cast<std::int64_t>(log_odds_.size());
    const int nt = resolve_threads(threads);
#pragma omp parallel for schedule(static) num_threads(nt)
    for (std::int64_t c = 0; c < cells; ++c) {
        const auto i = static_cast<std::size_t>(c);
        const float l = log_odds_[i];
        states_[i] = !observed_[i]    ? CellState::kUnknown
                     : l < l_free_    ? CellState::kFree
                     : l > l_occ_     ? CellState::kOccupied
                                      : CellState::kUnknown;
    }
    std::int64_t fr = 0, fo = 0, oc = 0, un = 0;
    const int nx = dims_.x(), ny = dims_.y(), nz = dims_.z();
    const std::int64_t sy = nx, sz = static_cast<std::int64_t>(nx) * ny;
    std::vector<CellState> out(states_);
#pragma omp parallel for schedule(static) num_threads(nt) reduction(+ : fr, fo, oc, un)
    for (int z = 0; z < nz; ++z) {
        for (int y = 0; y < ny; ++y) {
            for (int x = 0; x < nx; ++x) {
                const std::int64_t c = x + sy * y + sz * z;
                const CellState s = states_[static_cast<std::size_t>(c)];
                if (s == CellState::kFree) {
                    ++fr;
                    continue;
                }
                if (s == CellState::kOccupied) {
                    ++oc;
                    continue;
                }
                // Unknown: a frontier when never observed and a face neighbour is free. Cells
                // observed with a probability between the thresholds are unknown too (they stop
                // rays) but not frontiers: with 1 cm range noise on 0.8 cm cells the surface layer
                // is such, and counting it kept every view's frontier count up forever.
                const bool frontier = !observed_[static_cast<std::size_t>(c)] && ((x > 0 && states_[c - 1] == CellState::kFree) ||
                                      (x + 1 < nx && states_[c + 1] == CellState::kFree) ||
                                      (y > 0 && states_[c - sy] == CellState::kFree) ||
                                      (y + 1 < ny && states_[c + sy] == CellState::kFree) ||
                                      (z > 0 && states_[c - sz] == CellState::kFree) ||
                                      (z + 1 < nz && states_[c + sz] == CellState::kFree));
                if (frontier) {
                    out[static_cast<std::size_t>(c)] = CellState::kFrontier;
                    ++fo;
                } else {
                    ++un;
                }
            }
        }
    }
    states_ = std::move(out);
    counts_ = {fr, oc, un, fo};
}

Points ObjectGrid::centers_W(CellState state) const {
    std::vector<std::int64_t> idx;
    for (std::size_t i = 0; i < states_.size(); ++i) {
        if (states_[i] == state) idx.push_back(static_cast<std::int64_t>(i));
    }
    Points out(static_cast<Eigen::Index>(idx.size()), 3);
    for (std::size_t k = 0; k < idx.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = center_W(cell_of_linear(idx[k])).transpose();
    return out;
}

std::optional<CellState> ObjectGrid::first_non_free(const Eigen::Vector3d& origin_W, const Eigen::Vector3d& dir_W,
                                                    double max_dist, Eigen::Vector3i* cell_out) const {
    const Eigen::Vector3d o = T_O_W_ * origin_W;
    const Eigen::Vector3d e = T_O_W_ * Eigen::Vector3d(origin_W + dir_W * max_dist);
    const auto clip = clip_segment_to_box(o, e, lo_, -lo_);
    if (!clip) return std::nullopt;
    const double res = params_.resolution;
    const Eigen::Vector3d a = (o + clip->first * (e - o) - lo_) / res;
    const Eigen::Vector3d b = (o + clip->second * (e - o) - lo_) / res;
    std::optional<CellState> found;
    traverse(a, b, dims_, [&](const Eigen::Vector3i& c) {
        const CellState s = states_[static_cast<std::size_t>(linear(c))];
        if (s == CellState::kFree) return true;
        found = s;
        if (cell_out) *cell_out = c;
        return false;
    });
    return found;
}

}  // namespace taskgrasp::mapping
