// URDF -> RobotModel with urdfdom. The only file that includes urdfdom.
#include <urdf_parser/urdf_parser.h>

#include <fstream>
#include <functional>
#include <sstream>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/robot/robot_model.hpp"

namespace taskgrasp::robot {

namespace {

Pose to_pose(const urdf::Pose& p) {
    Pose T = Pose::Identity();
    T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
    Eigen::Quaterniond qt(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
    if (qt.norm() < 1e-12) throw MalformedFile("URDF: zero rotation quaternion in an origin");
    T.linear() = qt.normalized().toRotationMatrix();
    return T;
}

JointType joint_type(const urdf::Joint& j) {
    switch (j.type) {
        case urdf::Joint::FIXED:
            return JointType::kFixed;
        case urdf::Joint::REVOLUTE:
            return JointType::kRevolute;
        case urdf::Joint::CONTINUOUS:
            return JointType::kContinuous;
        case urdf::Joint::PRISMATIC:
            return JointType::kPrismatic;
        default:
            throw MalformedFile("URDF joint '" + j.name +
                                "': only fixed, revolute, continuous and prismatic joints are supported");
    }
}

void add_collision(const urdf::Link& l, Link& out, int* skipped_meshes) {
    for (const auto& c : l.collision_array) {
        if (!c || !c->geometry) continue;
        CollisionShape s;
        s.T_link_shape = to_pose(c->origin);
        switch (c->geometry->type) {
            case urdf::Geometry::BOX: {
                const auto& b = static_cast<const urdf::Box&>(*c->geometry);
                s.kind = CollisionShape::Kind::kBox;
                s.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
                break;
            }
            case urdf::Geometry::CYLINDER: {
                const auto& cy = static_cast<const urdf::Cylinder&>(*c->geometry);
                s.kind = CollisionShape::Kind::kCylinder;
                s.size = Eigen::Vector3d(cy.radius, cy.length, 0.0);
                break;
            }
            case urdf::Geometry::SPHERE: {
                const auto& sp = static_cast<const urdf::Sphere&>(*c->geometry);
                s.kind = CollisionShape::Kind::kSphere;
                s.size = Eigen::Vector3d(sp.radius, 0.0, 0.0);
                break;
            }
            default:
                if (skipped_meshes) ++*skipped_meshes;
                continue;
        }
        if (!s.size.allFinite() || (s.size.array() < 0).any()) {
            throw MalformedFile("URDF link '" + l.name + "': collision geometry with a negative or non-finite size");
        }
        out.collision.push_back(s);
    }
}

}  // namespace

RobotModel parse_urdf(const std::string& xml, int* skipped_meshes) {
    if (skipped_meshes) *skipped_meshes = 0;
    urdf::ModelInterfaceSharedPtr model;
    try {
        model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
        throw MalformedFile(std::string("URDF could not be parsed: ") + e.what());
    }
    if (!model || !model->getRoot()) {
        throw MalformedFile("URDF could not be parsed (urdfdom rejected it: not a <robot> document with "
                            "one root link and a consistent tree)");
    }
    std::vector<Link> links;
    std::vector<Joint> joints;
    std::map<std::string, int> index;
    // Depth first from the root, children in the order urdfdom lists them.
    std::function<void(const urdf::LinkConstSharedPtr&, int)> visit = [&](const urdf::LinkConstSharedPtr& l,
                                                                       int parent_joint) {
        const int li = static_cast<int>(links.size());
        index[l->name] = li;
        Link out;
        out.name = l->name;
        out.parent_joint = parent_joint;
        add_collision(*l, out, skipped_meshes);
        links.push_back(out);
        for (const auto& uj : l->child_joints) {
            Joint j;
            j.name = uj->name;
            j.type = joint_type(*uj);
            j.parent_link = li;
            j.T_parent_joint = to_pose(uj->parent_to_joint_origin_transform);
            j.axis = Eigen::Vector3d(uj->axis.x, uj->axis.y, uj->axis.z);
            if (j.type == JointType::kRevolute || j.type == JointType::kPrismatic) {
                if (!uj->limits) throw MalformedFile("URDF joint '" + j.name + "' needs a <limit>");
                j.lower = uj->limits->lower;
                j.upper = uj->limits->upper;
            }
            if (uj->limits) j.max_velocity = uj->limits->velocity;
            if (uj->mimic && j.type != JointType::kFixed) {
                j.mimic = true;
                j.mimic_joint = uj->mimic->joint_name;
                j.multiplier = uj->mimic->multiplier;
                j.offset = uj->mimic->offset;
            }
            const int ji = static_cast<int>(joints.size());
            joints.push_back(j);
            const auto child = model->getLink(uj->child_link_name);
            if (!child) throw MalformedFile("URDF joint '" + j.name + "' names a missing child link");
            joints[ji].child_link = static_cast<int>(links.size());
            visit(child, ji);
            links[li].child_joints.push_back(ji);
        }
    };
    visit(model->getRoot(), -1);
    return RobotModel(model->getName(), std::move(links), std::move(joints));
}

RobotModel load_urdf(const std::string& path, int* skipped_meshes) {
    std::ifstream in(path);
    if (!in) throw IoError("URDF '" + path + "' could not be opened");
    std::stringstream ss;
    ss << in.rdbuf();
    return parse_urdf(ss.str(), skipped_meshes);
}

}  // namespace taskgrasp::robot
