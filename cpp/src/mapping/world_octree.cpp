// World octree W on OctoMap: coarse initial fill, notch filters, scan insertion with
// self-filter boxes, and the queries of the planners.
#include "taskgrasp/mapping/world_octree.hpp"

#include <octomap/OcTree.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/core/threads.hpp"

namespace taskgrasp::mapping {

namespace {

constexpr unsigned kTreeDepth = 16;          // OctoMap's fixed depth
constexpr double kTouchTolerance = 1e-7;     // m: a leaf that only touches a box face is outside

double log_odds(double p) { return std::log(p / (1.0 - p)); }

std::string vec_str(const Eigen::Vector3d& v) {
    return "(" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) + ")";
}

// octomap::OcTree that can create its root node, so that the room can be filled top-down with
// coarse nodes instead of leaf by leaf.
class RoomTree : public octomap::OcTree {
   public:
    using octomap::OcTree::OcTree;
    RoomTree(const RoomTree&) = default;
    octomap::OcTreeNode* make_root() {
        if (root == nullptr) {
            root = new octomap::OcTreeNode();
            ++tree_size;
            size_changed = true;
        }
        return root;
    }
};

void check_params(const WorldOctreeParams& p) {
    const auto prob = [](double v, const char* name) {
        if (!(v > 0.0 && v < 1.0)) {
            throw InvalidInput(std::string("WorldOctree: ") + name + " = " + std::to_string(v) +
                               "; accepted: a probability in (0, 1)");
        }
    };
    prob(p.prob_hit, "prob_hit");
    prob(p.prob_miss, "prob_miss");
    prob(p.clamp_min, "clamp_min");
    prob(p.clamp_max, "clamp_max");
    prob(p.occupancy_threshold, "occupancy_threshold");
    prob(p.initial_occupancy, "initial_occupancy");
    if (!(p.prob_miss < p.occupancy_threshold && p.prob_hit > p.occupancy_threshold)) {
        throw InvalidInput("WorldOctree: need prob_miss < occupancy_threshold < prob_hit");
    }
    if (!(p.clamp_min < p.occupancy_threshold && p.clamp_max >= p.occupancy_threshold)) {
        throw InvalidInput("WorldOctree: need clamp_min < occupancy_threshold <= clamp_max");
    }
    if (!(p.initial_occupancy >= p.occupancy_threshold && p.initial_occupancy <= p.clamp_max)) {
        throw InvalidInput("WorldOctree: initial_occupancy must be in [occupancy_threshold, clamp_max] "
                           "(unseen space is an obstacle)");
    }
    if (!(p.resolution > 0.0 && p.resolution <= 10.0)) {
        throw InvalidInput("WorldOctree: resolution " + std::to_string(p.resolution) +
                           " m; accepted: 0 < resolution <= 10 m");
    }
    if (!(p.max_range > 0.0 && std::isfinite(p.max_range))) {
        throw InvalidInput("WorldOctree: max_range must be finite and > 0");
    }
}

// Oriented box prepared for leaf-overlap tests (separating-axis theorem, box vs cube).
struct BoxTest {
    Eigen::Vector3d c, a;    // centre (W), half extents
    Eigen::Matrix3d R;       // columns: box axes in W
    Eigen::Vector3d aabb_half;
    std::vector<Eigen::Vector3d> cross_axes;

    BoxTest(const Pose& T_W_B, const Eigen::Vector3d& size) : c(T_W_B.translation()), a(0.5 * size), R(T_W_B.linear()) {
        aabb_half = R.cwiseAbs() * a;
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                const Eigen::Vector3d L = Eigen::Vector3d::Unit(i).cross(R.col(j));
                if (L.norm() > 1e-9) cross_axes.push_back(L.normalized());
            }
        }
    }

    // Does the cube of half edge h centred at q overlap the box's interior?
    bool overlaps_cube(const Eigen::Vector3d& q, double h) const {
        const Eigen::Vector3d T = q - c;
        for (int i = 0; i < 3; ++i) {
            if (std::abs(T[i]) >= h + aabb_half[i] - kTouchTolerance) return false;
        }
        for (int j = 0; j < 3; ++j) {
            const double rb = h * R.col(j).cwiseAbs().sum();
            if (std::abs(T.dot(R.col(j))) >= a[j] + rb - kTouchTolerance) return false;
        }
        for (const auto& L : cross_axes) {
            const double ra = a[0] * std::abs(L.dot(R.col(0))) + a[1] * std::abs(L.dot(R.col(1))) +
                              a[2] * std::abs(L.dot(R.col(2)));
            const double rb = h * L.cwiseAbs().sum();
            if (std::abs(T.dot(L)) >= ra + rb - kTouchTolerance) return false;
        }
        return true;
    }

    bool contains(const Eigen::Vector3d& p) const {
        const Eigen::Vector3d q = R.transpose() * (p - c);
        return (q.cwiseAbs().array() <= a.array()).all();
    }
};

void check_box(const Pose& T_W_B, const Eigen::Vector3d& size, const std::string& what) {
    pose_from_matrix(T_W_B.matrix(), what + " pose");
    if (!size.allFinite() || (size.array() <= 0.0).any()) {
        throw InvalidInput(what + ": size " + vec_str(size) + "; accepted: three finite edge lengths > 0 m");
    }
}

void check_point(const Eigen::Vector3d& p, const std::string& what) {
    if (!p.allFinite()) throw InvalidInput(what + ": point " + vec_str(p) + " is not finite");
}

}  // namespace

struct WorldOctree::Impl {
    WorldOctreeParams params;
    Eigen::Vector3d room_min, room_max;
    std::array<int, 3> kmin{}, kmax{}, dims{};  // inclusive key range of the room's leaves
    float l_hit = 0, l_miss = 0, l_min = 0, l_max = 0, l_occ = 0, l_init = 0;
    RoomTree tree;

    Impl(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const WorldOctreeParams& p)
        : params(p), room_min(lo), room_max(hi), tree(p.resolution) {
        l_hit = static_cast<float>(log_odds(p.prob_hit));
        l_miss = static_cast<float>(log_odds(p.prob_miss));
        l_min = static_cast<float>(log_odds(p.clamp_min));
        l_max = static_cast<float>(log_odds(p.clamp_max));
        l_occ = static_cast<float>(log_odds(p.occupancy_threshold));
        l_init = std::min(static_cast<float>(log_odds(p.initial_occupancy)), l_max);
        tree.setProbHit(p.prob_hit);
        tree.setProbMiss(p.prob_miss);
        tree.setClampingThresMin(p.clamp_min);
        tree.setClampingThresMax(p.clamp_max);
        tree.setOccupancyThres(p.occupancy_threshold);
        const double res = p.resolution;
        const double limit = 0.5 * res * 32767.0;  // OctoMap's coordinate range at this resolution
        if ((lo.cwiseAbs().array() >= limit).any() || (hi.cwiseAbs().array() >= limit).any()) {
            throw InvalidInput("WorldOctree: room corner beyond OctoMap's range of +-" + std::to_string(limit) +
                               " m at this resolution");
        }
        std::int64_t cells = 1;
        for (int a = 0; a < 3; ++a) {
            kmin[a] = tree.coordToKey(lo[a]);
            int k = tree.coordToKey(hi[a]);
            if ((k - 32768) * res >= hi[a] - kTouchTolerance) --k;  // max on a leaf face: exclude
            kmax[a] = std::max(k, kmin[a]);
            dims[a] = kmax[a] - kmin[a] + 1;
            cells *= dims[a];
        }
        if (cells > (std::int64_t{1} << 31)) {
            throw ResourceLimit("WorldOctree: the room needs " + std::to_string(cells) +
                                " leaves, more than 2^31; use a coarser resolution or a smaller room");
        }
        fill(tree.make_root(), 0, {0, 0, 0});
    }

    // Node at `depth` covering keys [o, o + s) per axis, s = 2^(16 - depth).
    void fill(octomap::OcTreeNode* node, unsigned depth, const std::array<int, 3>& o) {
        const int s = 1 << (kTreeDepth - depth);
        bool inside = true;
        for (int a = 0; a < 3; ++a) inside = inside && o[a] >= kmin[a] && o[a] + s - 1 <= kmax[a];
        if (inside) {
            node->setLogOdds(l_init);  // a coarse leaf: all its volume is an obstacle
            return;
        }
        const int half = s / 2;
        float max_child = -std::numeric_limits<float>::infinity();
        for (unsigned i = 0; i < 8; ++i) {
            const std::array<int, 3> co{o[0] + ((i & 1) ? half : 0), o[1] + ((i & 2) ? half : 0),
                                        o[2] + ((i & 4) ? half : 0)};
            bool overlap = true;
            for (int a = 0; a < 3; ++a) overlap = overlap && co[a] <= kmax[a] && co[a] + half - 1 >= kmin[a];
            if (!overlap) continue;
            octomap::OcTreeNode* child = tree.createNodeChild(node, i);
            fill(child, depth + 1, co);
            max_child = std::max(max_child, child->getLogOdds());
        }
        node->setLogOdds(max_child);  // OctoMap's inner-node rule: the maximum of the children
    }

    bool key_in_room(const octomap::OcTreeKey& k) const {
        for (int a = 0; a < 3; ++a) {
            if (static_cast<int>(k[a]) < kmin[a] || static_cast<int>(k[a]) > kmax[a]) return false;
        }
        return true;
    }
    std::int64_t linear(const octomap::OcTreeKey& k) const {
        return (k[0] - kmin[0]) + static_cast<std::int64_t>(dims[0]) * ((k[1] - kmin[1]) + static_cast<std::int64_t>(dims[1]) * (k[2] - kmin[2]));
    }
    octomap::OcTreeKey key_of_linear(std::int64_t i) const {
        const auto x = static_cast<int>(i % dims[0]);
        const auto y = static_cast<int>((i / dims[0]) % dims[1]);
        const auto z = static_cast<int>(i / (static_cast<std::int64_t>(dims[0]) * dims[1]));
        return octomap::OcTreeKey(static_cast<octomap::key_type>(kmin[0] + x), static_cast<octomap::key_type>(kmin[1] + y),
                                  static_cast<octomap::key_type>(kmin[2] + z));
    }
    std::int64_t cell_count() const { return static_cast<std::int64_t>(dims[0]) * dims[1] * dims[2]; }

    WorldCell state(const octomap::OcTreeKey& k) const {
        if (!key_in_room(k)) return WorldCell::kUnknown;
        const octomap::OcTreeNode* n = tree.search(k);
        if (n == nullptr) return WorldCell::kUnknown;
        return n->getLogOdds() >= l_occ ? WorldCell::kOccupied : WorldCell::kFree;
    }
    bool blocked(const octomap::OcTreeKey& k) const { return state(k) != WorldCell::kFree; }

    // Calls f(key) for every leaf overlapping the box whose key lies in the room's key range
    // grown by `margin` leaves; stops when f returns false. Returns how many leaves it visited.
    template <typename F>
    std::int64_t for_each_box_leaf(const BoxTest& box, int margin, F&& f) const {
        const Eigen::Vector3d lo = box.c - box.aabb_half, hi = box.c + box.aabb_half;
        std::array<int, 3> a0{}, a1{};
        const double r = params.resolution;
        for (int a = 0; a < 3; ++a) {
            // Leaf index in double first, clamped, so far-away boxes cannot overflow the keys.
            const double k0 = std::floor(lo[a] / r) + 32768.0, k1 = std::floor(hi[a] / r) + 32768.0;
            a0[a] = static_cast<int>(std::clamp(k0, double(kmin[a] - margin), double(kmax[a] + margin + 1)));
            a1[a] = static_cast<int>(std::clamp(k1, double(kmin[a] - margin - 1), double(kmax[a] + margin)));
        }
        const double h = 0.5 * r;
        std::int64_t visited = 0;
        for (int z = a0[2]; z <= a1[2]; ++z) {
            for (int y = a0[1]; y <= a1[1]; ++y) {
                for (int x = a0[0]; x <= a1[0]; ++x) {
                    const Eigen::Vector3d q((x - 32768 + 0.5) * r, (y - 32768 + 0.5) * r, (z - 32768 + 0.5) * r);
                    if (!box.overlaps_cube(q, h)) continue;
                    ++visited;
                    const octomap::OcTreeKey k(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y),
                                               static_cast<octomap::key_type>(z));
                    if (!f(k)) return visited;
                }
            }
        }
        return visited;
    }

    bool segment_blocked(const Eigen::Vector3d& o, const Eigen::Vector3d& e, octomap::KeyRay& ray) const {
        const octomap::point3d po(static_cast<float>(o.x()), static_cast<float>(o.y()), static_cast<float>(o.z()));
        const octomap::point3d pe(static_cast<float>(e.x()), static_cast<float>(e.y()), static_cast<float>(e.z()));
        octomap::OcTreeKey ko, ke;
        if (!tree.coordToKeyChecked(po, ko) || !tree.coordToKeyChecked(pe, ke)) return true;  // beyond the map
        if (blocked(ko) || blocked(ke)) return true;
        if (!tree.computeRayKeys(po, pe, ray)) return true;
        for (const auto& k : ray) {
            if (blocked(k)) return true;
        }
        return false;
    }

    bool ray_blocked(const Eigen::Vector3d& o, const Eigen::Vector3d& t, double stop_short, octomap::KeyRay& ray) const {
        const Eigen::Vector3d d = t - o;
        const double len = d.norm();
        const double keep = std::max(0.0, len - stop_short);
        const Eigen::Vector3d e = len > 0.0 ? Eigen::Vector3d(o + d * (keep / len)) : o;
        return segment_blocked(o, e, ray);
    }
};

WorldOctree::WorldOctree(const Eigen::Vector3d& room_min_W, const Eigen::Vector3d& room_max_W,
                         const WorldOctreeParams& params) {
    check_params(params);
    if (!room_min_W.allFinite() || !room_max_W.allFinite()) {
        throw InvalidInput("WorldOctree: room corners " + vec_str(room_min_W) + ", " + vec_str(room_max_W) +
                           " must be finite");
    }
    if ((room_max_W.array() <= room_min_W.array()).any()) {
        throw InvalidInput("WorldOctree: room box min " + vec_str(room_min_W) + " must be below max " +
                           vec_str(room_max_W) + " on every axis");
    }
    impl_ = std::make_unique<Impl>(room_min_W, room_max_W, params);
}

WorldOctree::WorldOctree(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
WorldOctree::~WorldOctree() = default;
WorldOctree::WorldOctree(WorldOctree&&) noexcept = default;
WorldOctree& WorldOctree::operator=(WorldOctree&&) noexcept = default;

WorldOctree WorldOctree::clone() const { return WorldOctree(std::make_unique<Impl>(*impl_)); }

const WorldOctreeParams& WorldOctree::params() const { return impl_->params; }
double WorldOctree::resolution() const { return impl_->params.resolution; }
const Eigen::Vector3d& WorldOctree::room_min() const { return impl_->room_min; }
const Eigen::Vector3d& WorldOctree::room_max() const { return impl_->room_max; }
Eigen::Vector3d WorldOctree::covered_min() const {
    const double r = impl_->params.resolution;
    return Eigen::Vector3d((impl_->kmin[0] - 32768) * r, (impl_->kmin[1] - 32768) * r, (impl_->kmin[2] - 32768) * r);
}
Eigen::Vector3d WorldOctree::covered_max() const {
    const double r = impl_->params.resolution;
    return Eigen::Vector3d((impl_->kmax[0] - 32767) * r, (impl_->kmax[1] - 32767) * r, (impl_->kmax[2] - 32767) * r);
}
std::int64_t WorldOctree::room_cells() const { return impl_->cell_count(); }

std::int64_t WorldOctree::free_box(const Pose& T_W_B, const Eigen::Vector3d& size) {
    check_box(T_W_B, size, "free_box");
    Impl& m = *impl_;
    const BoxTest box(T_W_B, size);
    std::int64_t n = 0;
    m.for_each_box_leaf(box, 0, [&](const octomap::OcTreeKey& k) {
        m.tree.setNodeValue(k, m.l_min, true);
        ++n;
        return true;
    });
    if (n > 0) {
        m.tree.updateInnerOccupancy();
        m.tree.prune();
    }
    return n;
}

WorldInsertStats WorldOctree::insert_scan(const Points& origins, const Points& endpoints,
                                          const std::vector<std::uint8_t>& is_return,
                                          const std::vector<WorldBox>& ignore_boxes, SelfFilter self_filter,
                                          int threads) {
    const Eigen::Index n = endpoints.rows();
    if (n == 0) throw InvalidInput("insert_scan: the scan has no rays; accepted: at least one endpoint row");
    if (origins.rows() != 1 && origins.rows() != n) {
        throw InvalidInput("insert_scan: " + std::to_string(origins.rows()) + " origin rows for " + std::to_string(n) +
                           " endpoints; accepted: one origin row, or one per endpoint");
    }
    if (!is_return.empty() && static_cast<Eigen::Index>(is_return.size()) != n) {
        throw InvalidInput("insert_scan: " + std::to_string(is_return.size()) + " is_return flags for " +
                           std::to_string(n) + " endpoints; accepted: none (all returns) or one per endpoint");
    }
    require_finite(origins, "insert_scan origins");
    require_finite(endpoints, "insert_scan endpoints");
    std::vector<BoxTest> boxes;
    for (std::size_t b = 0; b < ignore_boxes.size(); ++b) {
        check_box(ignore_boxes[b].T_W_B, ignore_boxes[b].size, "insert_scan ignore box " + std::to_string(b));
        boxes.emplace_back(ignore_boxes[b].T_W_B, ignore_boxes[b].size);
    }
    const int nt = resolve_threads(threads);
    Impl& m = *impl_;
    const std::int64_t cells = m.cell_count();
    const double max_range = m.params.max_range;
    // Per-thread dense marks over the room's leaves: bit 0 crossed (free), bit 1 hit.
    std::vector<std::vector<std::uint8_t>> marks(static_cast<std::size_t>(nt));
    std::vector<WorldInsertStats> part(static_cast<std::size_t>(nt));
#pragma omp parallel num_threads(nt)
    {
        const auto t = static_cast<std::size_t>(omp_get_thread_num());
        auto& mark = marks[t];
        mark.assign(static_cast<std::size_t>(cells), 0);
        WorldInsertStats& st = part[t];
        octomap::KeyRay ray;
#pragma omp for schedule(static, 512)
        for (Eigen::Index i = 0; i < n; ++i) {
            const Eigen::Vector3d o = origins.row(origins.rows() == 1 ? 0 : i).transpose();
            Eigen::Vector3d e = endpoints.row(i).transpose();
            bool hit = is_return.empty() || is_return[static_cast<std::size_t>(i)] != 0;
            bool counted = false;
            if (hit && !boxes.empty()) {
                bool inside = false;
                for (const auto& b : boxes) inside = inside || b.contains(e);
                if (inside) {
                    ++st.self_filtered;
                    counted = true;
                    if (self_filter == SelfFilter::kDropRay) continue;
                    hit = false;
                }
            }
            const Eigen::Vector3d d = e - o;
            const double len = d.norm();
            if (!(len > 0.0)) {
                if (!counted) ++st.degenerate;
                continue;
            }
            if (len > max_range) {
                e = o + d * (max_range / len);
                if (hit && !counted) {
                    ++st.truncated;
                    counted = true;
                }
                hit = false;
            }
            const octomap::point3d po(static_cast<float>(o.x()), static_cast<float>(o.y()), static_cast<float>(o.z()));
            const octomap::point3d pe(static_cast<float>(e.x()), static_cast<float>(e.y()), static_cast<float>(e.z()));
            if (!m.tree.computeRayKeys(po, pe, ray)) {
                if (!counted) ++st.degenerate;
                continue;
            }
            for (const auto& k : ray) {
                if (m.key_in_room(k)) mark[static_cast<std::size_t>(m.linear(k))] |= 1;
            }
            if (hit) {
                octomap::OcTreeKey ke;
                if (m.tree.coordToKeyChecked(pe, ke) && m.key_in_room(ke)) {
                    mark[static_cast<std::size_t>(m.linear(ke))] |= 2;
                    ++st.hits;
                } else {
                    ++st.hit_outside_room;
                }
            } else if (!counted) {
                ++st.no_return;
            }
        }
        // Merge the threads' marks into marks[0].
#pragma omp for schedule(static)
        for (std::int64_t c = 0; c < cells; ++c) {
            std::uint8_t v = 0;
            for (const auto& mk : marks) {
                if (!mk.empty()) v |= mk[static_cast<std::size_t>(c)];  // OpenMP may give fewer threads
            }
            marks[0][static_cast<std::size_t>(c)] = v;
        }
    }
    WorldInsertStats stats;
    stats.rays = n;
    for (const auto& s : part) {
        stats.hits += s.hits;
        stats.no_return += s.no_return;
        stats.truncated += s.truncated;
        stats.self_filtered += s.self_filtered;
        stats.hit_outside_room += s.hit_outside_room;
        stats.degenerate += s.degenerate;
    }
    const auto& mark = marks[0];
    for (std::int64_t c = 0; c < cells; ++c) {
        const std::uint8_t v = mark[static_cast<std::size_t>(c)];
        if (v == 0) continue;
        if (v & 2) {
            m.tree.updateNode(m.key_of_linear(c), m.l_hit, true);
            ++stats.cells_hit;
        } else {
            m.tree.updateNode(m.key_of_linear(c), m.l_miss, true);
            ++stats.cells_freed;
        }
    }
    if (stats.cells_hit + stats.cells_freed > 0) {
        m.tree.updateInnerOccupancy();
        m.tree.prune();
    }
    return stats;
}

WorldCell WorldOctree::cell_at(const Eigen::Vector3d& p_W) const {
    check_point(p_W, "cell_at");
    octomap::OcTreeKey k;
    if (!impl_->tree.coordToKeyChecked(octomap::point3d(static_cast<float>(p_W.x()), static_cast<float>(p_W.y()),
                                                        static_cast<float>(p_W.z())),
                                       k)) {
        return WorldCell::kUnknown;
    }
    return impl_->state(k);
}

double WorldOctree::probability_at(const Eigen::Vector3d& p_W) const {
    check_point(p_W, "probability_at");
    octomap::OcTreeKey k;
    if (!impl_->tree.coordToKeyChecked(octomap::point3d(static_cast<float>(p_W.x()), static_cast<float>(p_W.y()),
                                                        static_cast<float>(p_W.z())),
                                       k) ||
        !impl_->key_in_room(k)) {
        return 0.5;
    }
    const octomap::OcTreeNode* n = impl_->tree.search(k);
    return n == nullptr ? 0.5 : n->getOccupancy();
}

bool WorldOctree::is_box_free(const Pose& T_W_B, const Eigen::Vector3d& size) const {
    check_box(T_W_B, size, "is_box_free");
    const Impl& m = *impl_;
    const BoxTest box(T_W_B, size);
    // Leaves one ring outside the room are visited too: a box that reaches outside the room
    // overlaps one of them (it is convex), and they are unknown. A box that overlaps no leaf of
    // the room or the ring lies wholly outside: unknown as well.
    bool free = true;
    const std::int64_t visited = m.for_each_box_leaf(box, 1, [&](const octomap::OcTreeKey& k) {
        free = m.state(k) == WorldCell::kFree;
        return free;
    });
    return free && visited > 0;
}

bool WorldOctree::ray_blocked(const Eigen::Vector3d& origin_W, const Eigen::Vector3d& target_W,
                              double stop_short) const {
    check_point(origin_W, "ray_blocked origin");
    check_point(target_W, "ray_blocked target");
    if (!(stop_short >= 0.0) || !std::isfinite(stop_short)) {
        throw InvalidInput("ray_blocked: stop_short " + std::to_string(stop_short) + "; accepted: finite and >= 0 m");
    }
    octomap::KeyRay ray;
    return impl_->ray_blocked(origin_W, target_W, stop_short, ray);
}

bool WorldOctree::ray_blocked_before_box(const Eigen::Vector3d& origin_W, const Eigen::Vector3d& target_W,
                                         const WorldBox& box) const {
    check_point(origin_W, "ray_blocked_before_box origin");
    check_point(target_W, "ray_blocked_before_box target");
    check_box(box.T_W_B, box.size, "ray_blocked_before_box box");
    // Slab test in the box frame for the entry parameter t in [0, 1] of origin + t (target - origin).
    const Pose T_B_W = box.T_W_B.inverse();
    const Eigen::Vector3d a = T_B_W * origin_W, b = T_B_W * target_W, d = b - a, h = 0.5 * box.size;
    if ((a.cwiseAbs().array() <= h.array()).all()) return false;  // origin inside the box
    double t0 = 0.0, t1 = 1.0;
    bool hits = true;
    for (int i = 0; i < 3 && hits; ++i) {
        if (std::abs(d[i]) < 1e-15) {
            hits = std::abs(a[i]) <= h[i];
        } else {
            double ta = (-h[i] - a[i]) / d[i], tb = (h[i] - a[i]) / d[i];
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta);
            t1 = std::min(t1, tb);
            hits = t0 <= t1;
        }
    }
    const Eigen::Vector3d e = hits ? Eigen::Vector3d(origin_W + t0 * (target_W - origin_W)) : target_W;
    // End just before the box face so the leaf behind the face (inside the box) is not checked.
    const Eigen::Vector3d u = (target_W - origin_W).normalized();
    const Eigen::Vector3d e_before = hits ? Eigen::Vector3d(e - 1e-6 * u) : e;
    octomap::KeyRay ray;
    return impl_->segment_blocked(origin_W, e_before, ray);
}

std::vector<std::uint8_t> WorldOctree::rays_blocked(const Points& origins, const Points& targets, double stop_short,
                                                    int threads) const {
    const Eigen::Index n = targets.rows();
    if (origins.rows() != 1 && origins.rows() != n) {
        throw InvalidInput("rays_blocked: " + std::to_string(origins.rows()) + " origin rows for " +
                           std::to_string(n) + " targets; accepted: one origin row, or one per target");
    }
    require_finite(origins, "rays_blocked origins");
    require_finite(targets, "rays_blocked targets");
    if (!(stop_short >= 0.0) || !std::isfinite(stop_short)) {
        throw InvalidInput("rays_blocked: stop_short " + std::to_string(stop_short) + "; accepted: finite and >= 0 m");
    }
    std::vector<std::uint8_t> out(static_cast<std::size_t>(n), 0);
    const Impl& m = *impl_;
#pragma omp parallel num_threads(resolve_threads(threads))
    {
        octomap::KeyRay ray;
#pragma omp for schedule(dynamic, 64)
        for (Eigen::Index i = 0; i < n; ++i) {
            const Eigen::Vector3d o = origins.row(origins.rows() == 1 ? 0 : i).transpose();
            out[static_cast<std::size_t>(i)] = m.ray_blocked(o, targets.row(i).transpose(), stop_short, ray) ? 1 : 0;
        }
    }
    return out;
}

WorldCounts WorldOctree::counts() const {
    const Impl& m = *impl_;
    WorldCounts c;
    for (auto it = m.tree.begin_leafs(), end = m.tree.end_leafs(); it != end; ++it) {
        const std::int64_t leaves = std::int64_t{1} << (3 * (kTreeDepth - it.getDepth()));
        if (it->getLogOdds() >= m.l_occ) {
            c.occupied += leaves;
        } else {
            c.free += leaves;
        }
    }
    c.unknown = m.cell_count() - c.occupied - c.free;
    return c;
}

Points WorldOctree::occupied_centers() const {
    const Impl& m = *impl_;
    const double r = m.params.resolution;
    std::vector<Eigen::Vector3d> pts;
    for (auto it = m.tree.begin_leafs(), end = m.tree.end_leafs(); it != end; ++it) {
        if (it->getLogOdds() < m.l_occ) continue;
        const octomap::point3d c = it.getCoordinate();
        const double size = it.getSize();
        const int k = static_cast<int>(std::lround(size / r));
        const Eigen::Vector3d lo(c.x() - 0.5 * size, c.y() - 0.5 * size, c.z() - 0.5 * size);
        for (int z = 0; z < k; ++z) {
            for (int y = 0; y < k; ++y) {
                for (int x = 0; x < k; ++x) pts.emplace_back(lo + r * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5));
            }
        }
    }
    Points out(static_cast<Eigen::Index>(pts.size()), 3);
    for (std::size_t i = 0; i < pts.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
    return out;
}

std::size_t WorldOctree::tree_nodes() const { return impl_->tree.size(); }
std::size_t WorldOctree::memory_bytes() const { return impl_->tree.memoryUsage(); }

std::shared_ptr<const octomap::OcTree> WorldOctree::octomap_snapshot() const {
    return std::make_shared<octomap::OcTree>(static_cast<const octomap::OcTree&>(impl_->tree));
}

void WorldOctree::write(const std::string& path) const {
    if (!impl_->tree.write(path)) throw IoError("WorldOctree::write: cannot write '" + path + "'");
}

}  // namespace taskgrasp::mapping
