#include "taskgrasp/robot/robot_collision.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "taskgrasp/core/error.hpp"

namespace taskgrasp::robot {

namespace {

using Geometry = std::shared_ptr<fcl::CollisionGeometry<double>>;

struct Shape {
    Geometry geometry;
    Pose T_link_shape;
    double radius = 0.0;  ///< bounding sphere about the shape's origin (m): a cheap pre-test
};

double bounding_radius(const CollisionShape& s, double pad) {
    switch (s.kind) {
        case CollisionShape::Kind::kBox:
            return 0.5 * (s.size + Eigen::Vector3d::Constant(2 * pad)).norm();
        case CollisionShape::Kind::kCylinder:
            return std::hypot(s.size.x() + pad, 0.5 * s.size.y() + pad);
        case CollisionShape::Kind::kSphere:
            return s.size.x() + pad;
    }
    return 0.0;
}

Geometry make_geometry(const CollisionShape& s, double pad) {
    switch (s.kind) {
        case CollisionShape::Kind::kBox:
            return std::make_shared<fcl::Boxd>(s.size.x() + 2 * pad, s.size.y() + 2 * pad, s.size.z() + 2 * pad);
        case CollisionShape::Kind::kCylinder:
            return std::make_shared<fcl::Cylinderd>(s.size.x() + pad, s.size.y() + 2 * pad);
        case CollisionShape::Kind::kSphere:
            return std::make_shared<fcl::Sphered>(s.size.x() + pad);
    }
    return nullptr;
}

double smallest(const CollisionShape& s, double pad) {
    switch (s.kind) {
        case CollisionShape::Kind::kBox:
            return s.size.minCoeff() + 2 * pad;
        case CollisionShape::Kind::kCylinder:
            return std::min(2 * (s.size.x() + pad), s.size.y() + 2 * pad);
        case CollisionShape::Kind::kSphere:
            return 2 * (s.size.x() + pad);
    }
    return 0.0;
}

}  // namespace

struct RobotCollision::Impl {
    const RobotModel* model = nullptr;
    double padding = 0.0;
    std::vector<std::vector<Shape>> shapes;  // per link
    std::vector<int> with_geometry;
    std::vector<std::pair<int, int>> pairs;
    double smallest = std::numeric_limits<double>::infinity();

    bool collide(int a, const Pose& Ta, int b, const Pose& Tb) const {
        for (const Shape& sa : shapes[a]) {
            const Pose Pa = Ta * sa.T_link_shape;
            const fcl::CollisionObjectd oa(sa.geometry, Pa);
            for (const Shape& sb : shapes[b]) {
                const Pose Pb = Tb * sb.T_link_shape;
                if ((Pa.translation() - Pb.translation()).norm() > sa.radius + sb.radius) continue;
                const fcl::CollisionObjectd ob(sb.geometry, Pb);
                fcl::CollisionRequestd req;
                fcl::CollisionResultd res;
                if (fcl::collide(&oa, &ob, req, res) > 0) return true;
            }
        }
        return false;
    }
};

RobotCollision::RobotCollision(const RobotModel& model, double padding,
                               const std::vector<std::pair<std::string, std::string>>& disabled_pairs)
    : impl_(std::make_unique<Impl>()) {
    if (!(padding >= 0) || !std::isfinite(padding)) throw InvalidInput("collision padding must be finite and >= 0 (m)");
    Impl& I = *impl_;
    I.model = &model;
    I.padding = padding;
    const int n = static_cast<int>(model.links().size());
    I.shapes.resize(n);
    for (int l = 0; l < n; ++l) {
        for (const CollisionShape& s : model.links()[l].collision) {
            I.shapes[l].push_back({make_geometry(s, padding), s.T_link_shape, bounding_radius(s, padding)});
            I.smallest = std::min(I.smallest, smallest(s, padding));
        }
        if (!I.shapes[l].empty()) I.with_geometry.push_back(l);
    }
    // Nearest ancestor with geometry (adjacency through links without shapes).
    const auto geometric_parent = [&](int l) {
        for (int p = l; model.links()[p].parent_joint >= 0;) {
            p = model.joints()[model.links()[p].parent_joint].parent_link;
            if (!I.shapes[p].empty()) return p;
        }
        return -1;
    };
    std::set<std::pair<int, int>> disabled;
    for (const auto& [na, nb] : disabled_pairs) {
        const int a = model.link_index(na), b = model.link_index(nb);
        disabled.insert({std::min(a, b), std::max(a, b)});
    }
    for (std::size_t i = 0; i < I.with_geometry.size(); ++i) {
        for (std::size_t k = i + 1; k < I.with_geometry.size(); ++k) {
            const int a = I.with_geometry[i], b = I.with_geometry[k];
            if (model.rigid_root(a) == model.rigid_root(b)) continue;
            if (geometric_parent(a) == b || geometric_parent(b) == a) continue;
            if (disabled.count({std::min(a, b), std::max(a, b)})) continue;
            I.pairs.push_back({std::min(a, b), std::max(a, b)});
        }
    }
}

RobotCollision::~RobotCollision() = default;
RobotCollision::RobotCollision(RobotCollision&&) noexcept = default;
RobotCollision& RobotCollision::operator=(RobotCollision&&) noexcept = default;

const RobotModel& RobotCollision::model() const { return *impl_->model; }
double RobotCollision::padding() const { return impl_->padding; }
const std::vector<int>& RobotCollision::links_with_geometry() const { return impl_->with_geometry; }
const std::vector<std::pair<int, int>>& RobotCollision::self_pairs() const { return impl_->pairs; }
double RobotCollision::smallest_extent() const { return impl_->smallest; }

std::vector<std::pair<std::shared_ptr<fcl::CollisionGeometry<double>>, Pose>> RobotCollision::link_geometry(
    int link) const {
    std::vector<std::pair<std::shared_ptr<fcl::CollisionGeometry<double>>, Pose>> out;
    for (const Shape& s : impl_->shapes.at(link)) out.push_back({s.geometry, s.T_link_shape});
    return out;
}

std::pair<int, int> RobotCollision::first_self_collision(const std::vector<Pose>& link_poses) const {
    if (link_poses.size() != impl_->shapes.size()) throw InvalidInput("self collision: one pose per link expected");
    for (const auto& [a, b] : impl_->pairs) {
        if (impl_->collide(a, link_poses[a], b, link_poses[b])) return {a, b};
    }
    return {-1, -1};
}

int RobotCollision::first_world_collision(const fcl::CollisionObject<double>& world, const Pose& T_W_root,
                                          const std::vector<Pose>& link_poses, const std::vector<int>& links) const {
    if (link_poses.size() != impl_->shapes.size()) throw InvalidInput("world collision: one pose per link expected");
    for (int l : links) {
        for (const Shape& s : impl_->shapes.at(l)) {
            const fcl::CollisionObjectd o(s.geometry, T_W_root * link_poses[l] * s.T_link_shape);
            fcl::CollisionRequestd req;
            fcl::CollisionResultd res;
            if (fcl::collide(&o, &world, req, res) > 0) return l;
        }
    }
    return -1;
}

bool RobotCollision::bounds(const Pose& T_W_root, const std::vector<Pose>& link_poses, const std::vector<int>& links,
                            Eigen::Vector3d* lo, Eigen::Vector3d* hi) const {
    bool any = false;
    Eigen::Vector3d a = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d b = -a;
    for (int l : links) {
        for (const Shape& s : impl_->shapes.at(l)) {
            fcl::CollisionObjectd o(s.geometry, T_W_root * link_poses.at(l) * s.T_link_shape);
            o.computeAABB();
            const auto& box = o.getAABB();
            a = a.cwiseMin(box.min_);
            b = b.cwiseMax(box.max_);
            any = true;
        }
    }
    if (lo) *lo = a;
    if (hi) *hi = b;
    return any;
}

}  // namespace taskgrasp::robot
