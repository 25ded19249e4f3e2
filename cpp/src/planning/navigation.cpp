#include "taskgrasp/planning/navigation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "taskgrasp/core/error.hpp"

namespace taskgrasp::planning {

namespace {

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

}  // namespace

Costmap Costmap::from_world(const mapping::WorldOctree& world, const CostmapParams& p) {
    if (!(p.resolution > 0) || !(p.max_height > p.min_height) || !(p.inflation_radius >= 0) ||
        !std::isfinite(p.max_height) || !std::isfinite(p.inflation_radius)) {
        throw InvalidInput("costmap: resolution > 0, max_height > min_height and inflation_radius >= 0 expected (m)");
    }
    Costmap c;
    c.params_ = p;
    const Eigen::Vector3d lo = world.covered_min(), hi = world.covered_max();
    c.origin_ = lo.head<2>();
    const double w = std::ceil((hi.x() - lo.x()) / p.resolution - 1e-9), h = std::ceil((hi.y() - lo.y()) / p.resolution - 1e-9);
    if (w * h > 1e8) throw ResourceLimit("costmap: more than 10^8 cells; use a coarser resolution");
    c.width_ = static_cast<int>(w);
    c.height_ = static_cast<int>(h);
    c.cells_.assign(static_cast<std::size_t>(c.width_) * c.height_, 0);
    // Obstacle columns, queried once per W leaf column (the costmap is finer than W).
    const double r = world.resolution();
    const int wx = static_cast<int>(std::ceil((hi.x() - lo.x()) / r - 1e-9));
    const int wy = static_cast<int>(std::ceil((hi.y() - lo.y()) / r - 1e-9));
    std::vector<std::uint8_t> column(static_cast<std::size_t>(wx) * wy, 0);
    std::vector<std::uint8_t> seen_column(column.size(), 0);
    // A leaf W has seen an obstacle in: not free, and no longer at the occupancy every leaf
    // starts with (unseen space keeps exactly that value; misses alone would have freed it, so
    // a changed occupied leaf was hit).
    const double initial = world.params().initial_occupancy;
    for (int j = 0; j < wy; ++j) {
        for (int i = 0; i < wx; ++i) {
            const double x = lo.x() + (i + 0.5) * r, y = lo.y() + (j + 0.5) * r;
            bool blocked = false, seen = false;
            // Leaf centres between min_height and max_height (the first leaf whose centre is above min).
            const double z0 = lo.z() + (std::floor((p.min_height - lo.z()) / r) + 0.5) * r;
            for (double z = z0 <= p.min_height ? z0 + r : z0; z < p.max_height && !seen; z += r) {
                const Eigen::Vector3d q(x, y, z);
                if (world.cell_at(q) == mapping::WorldCell::kFree) continue;
                blocked = true;
                seen = std::abs(world.probability_at(q) - initial) > 1e-6;
            }
            column[static_cast<std::size_t>(j) * wx + i] = blocked ? 1 : 0;
            seen_column[static_cast<std::size_t>(j) * wx + i] = seen ? 1 : 0;
        }
    }
    c.seen_.assign(c.cells_.size(), 0);
    for (int iy = 0; iy < c.height_; ++iy) {
        for (int ix = 0; ix < c.width_; ++ix) {
            const Eigen::Vector2d q = c.center_of(ix, iy);
            const int i = std::min(wx - 1, static_cast<int>((q.x() - lo.x()) / r));
            const int j = std::min(wy - 1, static_cast<int>((q.y() - lo.y()) / r));
            if (column[static_cast<std::size_t>(j) * wx + i]) c.cells_[static_cast<std::size_t>(iy) * c.width_ + ix] = 2;
            if (seen_column[static_cast<std::size_t>(j) * wx + i]) c.seen_[static_cast<std::size_t>(iy) * c.width_ + ix] = 1;
        }
    }
    // Inflation: stamp a disc around every obstacle cell that borders a non-obstacle cell.
    const int k = static_cast<int>(std::floor(p.inflation_radius / p.resolution));
    std::vector<Eigen::Vector2i> disc;
    for (int dy = -k; dy <= k; ++dy) {
        for (int dx = -k; dx <= k; ++dx) {
            if (std::hypot(dx, dy) * p.resolution <= p.inflation_radius) disc.emplace_back(dx, dy);
        }
    }
    std::vector<std::uint8_t> out = c.cells_;
    for (int iy = 0; iy < c.height_; ++iy) {
        for (int ix = 0; ix < c.width_; ++ix) {
            if (c.cells_[static_cast<std::size_t>(iy) * c.width_ + ix] != 2) continue;
            bool border = false;
            for (int d = 0; d < 4 && !border; ++d) {
                const int nx = ix + (d == 0) - (d == 1), ny = iy + (d == 2) - (d == 3);
                border = c.inside(nx, ny) && c.cells_[static_cast<std::size_t>(ny) * c.width_ + nx] != 2;
            }
            if (!border) continue;
            for (const auto& o : disc) {
                const int nx = ix + o.x(), ny = iy + o.y();
                if (!c.inside(nx, ny)) continue;
                std::uint8_t& cell = out[static_cast<std::size_t>(ny) * c.width_ + nx];
                if (cell == 0) cell = 1;
            }
        }
    }
    // Cells within the radius of the grid's edge are lethal too (outside the room is unknown).
    for (int iy = 0; iy < c.height_; ++iy) {
        for (int ix = 0; ix < c.width_; ++ix) {
            const int edge = std::min({ix, iy, c.width_ - 1 - ix, c.height_ - 1 - iy});
            std::uint8_t& cell = out[static_cast<std::size_t>(iy) * c.width_ + ix];
            if (cell == 0 && (edge + 0.5) * p.resolution < p.inflation_radius) cell = 1;
        }
    }
    c.cells_ = std::move(out);
    return c;
}

Eigen::Vector2i Costmap::cell_of(const Eigen::Vector2d& p) const {
    return {static_cast<int>(std::floor((p.x() - origin_.x()) / params_.resolution)),
            static_cast<int>(std::floor((p.y() - origin_.y()) / params_.resolution))};
}

Eigen::Vector2d Costmap::center_of(int ix, int iy) const {
    return origin_ + params_.resolution * Eigen::Vector2d(ix + 0.5, iy + 0.5);
}

CostCell Costmap::at(int ix, int iy) const {
    if (!inside(ix, iy)) return CostCell::kObstacle;
    return static_cast<CostCell>(cells_[static_cast<std::size_t>(iy) * width_ + ix]);
}

CostCell Costmap::at(const Eigen::Vector2d& p) const {
    const Eigen::Vector2i c = cell_of(p);
    return at(c.x(), c.y());
}

template <typename Blocked>
bool Costmap::polygon_over(const std::vector<Eigen::Vector2d>& polygon, double x, double y, double yaw,
                           Blocked blocked) const {
    if (polygon.size() < 3) throw InvalidInput("footprint check: a polygon of at least 3 vertices expected");
    const Eigen::Rotation2Dd R(yaw);
    std::vector<Eigen::Vector2d> P;
    Eigen::Vector2d lo(std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()), hi = -lo;
    for (const auto& v : polygon) {
        P.push_back(Eigen::Vector2d(x, y) + R * v);
        lo = lo.cwiseMin(P.back());
        hi = hi.cwiseMax(P.back());
    }
    const Eigen::Vector2i a = cell_of(lo), b = cell_of(hi);
    for (int iy = a.y(); iy <= b.y(); ++iy) {
        for (int ix = a.x(); ix <= b.x(); ++ix) {
            const Eigen::Vector2d q = center_of(ix, iy);
            // Even-odd point-in-polygon on the cell centre.
            bool in = false;
            for (std::size_t i = 0, j = P.size() - 1; i < P.size(); j = i++) {
                if (((P[i].y() > q.y()) != (P[j].y() > q.y())) &&
                    (q.x() < (P[j].x() - P[i].x()) * (q.y() - P[i].y()) / (P[j].y() - P[i].y()) + P[i].x())) {
                    in = !in;
                }
            }
            if (in && blocked(ix, iy)) return false;
        }
    }
    return true;
}

bool Costmap::footprint_free(const std::vector<Eigen::Vector2d>& polygon, double x, double y, double yaw) const {
    return polygon_over(polygon, x, y, yaw, [this](int ix, int iy) { return at(ix, iy) == CostCell::kObstacle; });
}

bool Costmap::footprint_clear(const std::vector<Eigen::Vector2d>& polygon, double x, double y, double yaw) const {
    return polygon_over(polygon, x, y, yaw, [this](int ix, int iy) { return seen(ix, iy); });
}

std::int64_t Costmap::count(CostCell c) const {
    return std::count(cells_.begin(), cells_.end(), static_cast<std::uint8_t>(c));
}

void time_path(const std::vector<Eigen::Vector3d>& wp, const NavParams& p, double* length, double* rotation,
               double* duration) {
    double L = 0.0, rot = 0.0;
    double heading = wp.empty() ? 0.0 : wp.front().z();
    for (std::size_t i = 1; i < wp.size(); ++i) {
        const Eigen::Vector2d d = wp[i].head<2>() - wp[i - 1].head<2>();
        const double len = d.norm();
        if (len > 1e-9) {
            const double h = std::atan2(d.y(), d.x());
            rot += std::abs(wrap(h - heading));
            heading = h;
            L += len;
        }
    }
    if (!wp.empty()) rot += std::abs(wrap(wp.back().z() - heading));
    if (length) *length = L;
    if (rotation) *rotation = rot;
    if (duration) *duration = L / p.max_speed + rot / p.max_turn_rate;
}

namespace {

/// Distance (m) from every cell to the nearest seen obstacle, up to `radius` (beyond: infinity).
std::vector<double> seen_distance(const Costmap& cm, double radius) {
    const int W = cm.width(), H = cm.height();
    std::vector<double> d(static_cast<std::size_t>(W) * H, std::numeric_limits<double>::infinity());
    const double res = cm.params().resolution;
    const int k = static_cast<int>(std::ceil(radius / res));
    std::vector<std::pair<Eigen::Vector2i, double>> disc;
    for (int dy = -k; dy <= k; ++dy) {
        for (int dx = -k; dx <= k; ++dx) {
            const double r = std::hypot(dx, dy) * res;
            if (r <= radius) disc.emplace_back(Eigen::Vector2i(dx, dy), r);
        }
    }
    for (int iy = 0; iy < H; ++iy) {
        for (int ix = 0; ix < W; ++ix) {
            if (!cm.seen(ix, iy)) continue;
            bool border = false;  // interior cells are no nearer to anything than their border
            for (int n = 0; n < 4 && !border; ++n) {
                const int nx = ix + (n == 0) - (n == 1), ny = iy + (n == 2) - (n == 3);
                border = cm.inside(nx, ny) && !cm.seen(nx, ny);
            }
            if (!border) {
                d[static_cast<std::size_t>(iy) * W + ix] = 0.0;
                continue;
            }
            for (const auto& [o, r] : disc) {
                const int nx = ix + o.x(), ny = iy + o.y();
                if (!cm.inside(nx, ny)) continue;
                double& v = d[static_cast<std::size_t>(ny) * W + nx];
                v = std::min(v, r);
            }
        }
    }
    return d;
}

}  // namespace

NavPath plan_base(const Costmap& cm, const Eigen::Vector3d& start, const Eigen::Vector3d& goal, const NavParams& p) {
    if (!start.allFinite() || !goal.allFinite()) throw InvalidInput("plan_base: start and goal (x, y, yaw) must be finite");
    if (!(p.max_speed > 0) || !(p.max_turn_rate > 0)) {
        throw InvalidInput("plan_base: max_speed and max_turn_rate must be > 0");
    }
    const bool body = !p.footprint.empty();
    if (body && (p.footprint.size() < 3 || !(p.clearance_cost >= 0) || !(p.approach >= 0) ||
                 !std::isfinite(p.clearance_cost) || !std::isfinite(p.approach))) {
        throw InvalidInput("plan_base: a footprint of at least 3 vertices, clearance_cost >= 0 and approach >= 0 m expected");
    }
    if (!(p.start_escape >= 0) || !std::isfinite(p.start_escape)) {
        throw InvalidInput("plan_base: start_escape must be finite and >= 0 m");
    }
    NavPath out;
    if (!cm.centre_free(start.head<2>()) && (p.start_escape == 0.0 || cm.at(start.head<2>()) == CostCell::kObstacle)) {
        out.status = NavStatus::kStartBlocked;
        out.message = "the start lies on an obstacle or inflated cell";
        return out;
    }
    if (!cm.centre_free(goal.head<2>())) {
        out.status = NavStatus::kGoalBlocked;
        out.message = "the goal lies on an obstacle or inflated cell";
        return out;
    }
    const double res = cm.params().resolution;
    double circumscribed = 0.0;
    for (const auto& v : p.footprint) circumscribed = std::max(circumscribed, v.norm());
    const std::vector<double> near = body ? seen_distance(cm, circumscribed) : std::vector<double>{};
    // The footprint at heading h along a -> b stays off seen obstacles (sampled every cell).
    const auto body_clear = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
        if (!body) return true;
        const double len = (b - a).norm();
        const double h = len > 1e-9 ? std::atan2(b.y() - a.y(), b.x() - a.x()) : 0.0;
        const int n = std::max(1, static_cast<int>(std::ceil(len / res)));
        for (int k = 0; k <= n; ++k) {
            const Eigen::Vector2d q = a + (b - a) * (static_cast<double>(k) / n);
            if (!cm.footprint_clear(p.footprint, q.x(), q.y(), h)) return false;
        }
        return true;
    };
    const auto near_at = [&](const Eigen::Vector2d& q) {
        const Eigen::Vector2i c = cm.cell_of(q);
        return cm.inside(c.x(), c.y()) ? near[static_cast<std::size_t>(c.y()) * cm.width() + c.x()] : 0.0;
    };
    // Line of sight for the centre (sampled at a quarter cell) and, with a footprint, the body;
    // with a footprint the segment also keeps at least `keep` m from seen obstacles (the
    // clearance the A* path had there), so that shortening does not undo the clearance cost.
    const auto visible = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, double keep) {
        const double len = (b - a).norm();
        const int n = std::max(1, static_cast<int>(std::ceil(len / (0.25 * res))));
        for (int k = 0; k <= n; ++k) {
            const Eigen::Vector2d q = a + (b - a) * (static_cast<double>(k) / n);
            if (!cm.centre_free(q)) return false;
            if (body && near_at(q) < keep) return false;
        }
        return body_clear(a, b);
    };
    // The escape from an inflated start: the nearest free cell centre within start_escape whose
    // straight segment keeps the centre off obstacle cells and the body off seen obstacles.
    Eigen::Vector2d from = start.head<2>();
    if (!cm.centre_free(from)) {
        const Eigen::Vector2i c0 = cm.cell_of(from);
        const int reach = static_cast<int>(std::ceil(p.start_escape / res));
        double best = std::numeric_limits<double>::infinity();
        for (int dy = -reach; dy <= reach; ++dy) {
            for (int dx = -reach; dx <= reach; ++dx) {
                const int x = c0.x() + dx, y = c0.y() + dy;
                if (cm.at(x, y) != CostCell::kFree) continue;
                const Eigen::Vector2d q = cm.center_of(x, y);
                const double d = (q - from).norm();
                if (d > p.start_escape || d >= best) continue;
                const int n = std::max(1, static_cast<int>(std::ceil(d / (0.25 * res))));
                bool ok = true;
                for (int k = 0; k <= n && ok; ++k) {
                    ok = cm.at(Eigen::Vector2d(from + (q - from) * (static_cast<double>(k) / n))) != CostCell::kObstacle;
                }
                if (ok && body_clear(from, q)) {
                    best = d;
                    out.escaped = true;
                    out.escape = q;
                }
            }
        }
        if (!out.escaped) {
            out.status = NavStatus::kStartBlocked;
            out.message = "the start lies on an inflated cell with no free cell within start_escape = " +
                          std::to_string(p.start_escape) + " m reachable by a straight move";
            return out;
        }
        from = out.escape;
    }
    const int W = cm.width(), H = cm.height();
    const auto id = [W](int x, int y) { return static_cast<std::size_t>(y) * W + x; };
    // A* from the start to `target`; the shortened polyline (start ... target), empty if none.
    const auto route = [&](const Eigen::Vector2d& target) -> std::vector<Eigen::Vector2d> {
        const Eigen::Vector2i s = cm.cell_of(from), g = cm.cell_of(target);
        std::vector<double> cost(static_cast<std::size_t>(W) * H, std::numeric_limits<double>::infinity());
        std::vector<int> parent(cost.size(), -1);
        std::vector<std::uint8_t> closed(cost.size(), 0);
        using Item = std::pair<double, int>;
        std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
        const auto h = [&](int x, int y) { return std::hypot(x - g.x(), y - g.y()); };
        cost[id(s.x(), s.y())] = 0.0;
        open.push({h(s.x(), s.y()), static_cast<int>(id(s.x(), s.y()))});
        bool found = false;
        while (!open.empty()) {
            const int cur = open.top().second;
            open.pop();
            if (closed[cur]) continue;
            closed[cur] = 1;
            ++out.expanded;
            const int cx = cur % W, cy = cur / W;
            if (cx == g.x() && cy == g.y()) {
                found = true;
                break;
            }
            for (int dy = -1; dy <= 1; ++dy) {
                for (int dx = -1; dx <= 1; ++dx) {
                    if (dx == 0 && dy == 0) continue;
                    const int nx = cx + dx, ny = cy + dy;
                    if (cm.at(nx, ny) != CostCell::kFree) continue;
                    // No corner cutting between two blocked cells.
                    if (dx != 0 && dy != 0 && (cm.at(cx + dx, cy) != CostCell::kFree || cm.at(cx, cy + dy) != CostCell::kFree)) continue;
                    const std::size_t n = id(nx, ny);
                    double step = (dx != 0 && dy != 0) ? M_SQRT2 : 1.0;
                    // Keep the body's distance from seen obstacles where there is room for it
                    // (the heuristic stays admissible: every step costs at least its length).
                    if (body && near[n] < circumscribed) step *= 1.0 + p.clearance_cost * (1.0 - near[n] / circumscribed);
                    const double c = cost[cur] + step;
                    if (c < cost[n]) {
                        cost[n] = c;
                        parent[n] = cur;
                        open.push({c + h(nx, ny), static_cast<int>(n)});
                    }
                }
            }
        }
        if (!found) return {};
        std::vector<Eigen::Vector2d> cells;
        for (int c = static_cast<int>(id(g.x(), g.y())); c >= 0; c = parent[c]) cells.push_back(cm.center_of(c % W, c / W));
        std::reverse(cells.begin(), cells.end());
        cells.front() = from;
        cells.back() = target;
        // Line-of-sight shortening: keep a corner only where the straight segment would cross a
        // non-free cell, take the body over a seen obstacle, or come nearer one than the A* path
        // between the two did (less a cell).
        std::vector<double> clear(cells.size(), 0.0);
        if (body) {
            for (std::size_t k = 0; k < cells.size(); ++k) clear[k] = std::min(near_at(cells[k]), circumscribed);
        }
        std::vector<Eigen::Vector2d> pts{cells.front()};
        std::size_t i = 0;
        std::vector<double> lowest(cells.size(), 0.0);  // min of clear[i .. j], for the current i
        while (i + 1 < cells.size()) {
            std::size_t j = cells.size() - 1;
            if (body) {
                lowest[i] = clear[i];
                for (std::size_t k = i + 1; k < cells.size(); ++k) lowest[k] = std::min(lowest[k - 1], clear[k]);
            }
            const auto keep = [&](std::size_t to) { return body ? lowest[to] - res : 0.0; };
            while (j > i + 1 && !visible(cells[i], cells[j], keep(j))) --j;
            pts.push_back(cells[j]);
            i = j;
        }
        return pts;
    };
    // The straight final approach: reach the point `approach` m behind the goal along its
    // heading, then drive forward onto it, when the centre and the body can.
    const Eigen::Vector2d dir(std::cos(goal.z()), std::sin(goal.z()));
    const Eigen::Vector2d pre = goal.head<2>() - p.approach * dir;
    const bool straight_in = body && p.approach > 0 && (from - goal.head<2>()).norm() > p.approach &&
                             cm.centre_free(pre) && visible(pre, goal.head<2>(), 0.0);
    std::vector<Eigen::Vector2d> pts = straight_in ? route(pre) : std::vector<Eigen::Vector2d>{};
    if (!pts.empty()) {
        pts.push_back(goal.head<2>());
    } else {
        pts = route(goal.head<2>());
    }
    if (pts.empty()) {
        out.status = NavStatus::kNoPath;
        out.message = "no collision-free path on the costmap (obstacles, unknown space and inflation)";
        return out;
    }
    out.waypoints.push_back(start);
    if (out.escaped) {  // the escape point, heading on towards the next
        const Eigen::Vector2d d = pts[1] - pts[0];
        out.waypoints.push_back(Eigen::Vector3d(pts[0].x(), pts[0].y(), std::atan2(d.y(), d.x())));
    }
    for (std::size_t k = 1; k + 1 < pts.size(); ++k) {
        const Eigen::Vector2d d = pts[k + 1] - pts[k];
        out.waypoints.push_back(Eigen::Vector3d(pts[k].x(), pts[k].y(), std::atan2(d.y(), d.x())));
    }
    out.waypoints.push_back(goal);
    time_path(out.waypoints, p, &out.length, &out.rotation, &out.duration);
    out.status = NavStatus::kSolved;
    return out;
}

}  // namespace taskgrasp::planning
