// Robot model: URDF loading, forward kinematics against hand-computed poses of
// hardware/urdf/taskgrasp_robot.urdf, Jacobian against finite differences, IK round trips,
// unreachable goals, self- and world collision, typed errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision_object.h>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/core/random.hpp"
#include "taskgrasp/robot/ik.hpp"
#include "taskgrasp/robot/robot_collision.hpp"
#include "taskgrasp/robot/robot_model.hpp"

using namespace taskgrasp;
using namespace taskgrasp::robot;

#ifndef TASKGRASP_SOURCE_DIR
#define TASKGRASP_SOURCE_DIR "."
#endif

namespace {

const std::string kUrdf = std::string(TASKGRASP_SOURCE_DIR) + "/hardware/urdf/taskgrasp_robot.urdf";

const RobotModel& the_robot() {
    static const RobotModel m = load_urdf(kUrdf);
    return m;
}

Eigen::VectorXd arm(double q1, double q2, double q3, double q4, double q5, double q6) {
    const RobotModel& m = the_robot();
    Eigen::VectorXd q = Eigen::VectorXd::Zero(m.dof());
    const double v[6] = {q1, q2, q3, q4, q5, q6};
    for (int i = 0; i < 6; ++i) q[m.variable_index("arm_joint_" + std::to_string(i + 1))] = v[i];
    return q;
}

Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }
Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }

// DESIGN.md: A on the deck at (0.10, 0, 0.48); shoulder 0.250 above A, elbow 0.408, wrist
// 0.3165, flange 0.1927, G 0.15 in front of the palm (at the flange).
constexpr double kAx = 0.10, kAz = 0.48, kShoulder = 0.25, kUpper = 0.408, kFore = 0.3165, kFlange = 0.1927,
                 kGrasp = 0.15;

void expect_pose(const Pose& T, const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
    EXPECT_LT((T.translation() - p).norm(), 1e-9) << T.translation().transpose() << " vs " << p.transpose();
    EXPECT_LT((T.linear() - R).norm(), 1e-9);
}

}  // namespace

TEST(RobotModel, LoadsTheUrdf) {
    const RobotModel& m = the_robot();
    // 6 arm joints + knuckle (its mirror is a mimic) + 3 x (proximal, distal) finger joints.
    EXPECT_EQ(m.dof(), 13);
    for (const char* link : {"base_footprint", "arm_base_link", "hokuyo_frame", "grasp_frame", "velodyne_link",
                             "sick_link", "sdh_thumb_distal"}) {
        EXPECT_TRUE(m.has_link(link)) << link;
    }
    EXPECT_EQ(m.root_link(), "base_footprint");
    const int j2 = m.variable_index("arm_joint_2");
    EXPECT_DOUBLE_EQ(m.lower_limits()[j2], -1.97);
    EXPECT_DOUBLE_EQ(m.upper_limits()[m.variable_index("arm_joint_1")], 3.14);
    EXPECT_DOUBLE_EQ(m.max_velocities()[j2], 2.0);
}

TEST(RobotModel, ForwardKinematicsMatchesHandComputedPoses) {
    const RobotModel& m = the_robot();
    const double top = kAz + kShoulder + kUpper + kFore + kFlange + kGrasp;
    expect_pose(m.fk(arm(0, 0, 0, 0, 0, 0), "grasp_frame"), {kAx, 0, top}, Rz(-M_PI / 2));  // G: palm yaw -90 deg (+y_G = +x_palm)
    expect_pose(m.fk(arm(0, 0, 0, 0, 0, 0), "arm_base_link"), {kAx, 0, kAz}, Eigen::Matrix3d::Identity());
    // Shoulder pitched forward by 90 deg: the arm lies along +x at shoulder height.
    const double reach = kUpper + kFore + kFlange + kGrasp;
    expect_pose(m.fk(arm(0, M_PI / 2, 0, 0, 0, 0), "grasp_frame"), {kAx + reach, 0, kAz + kShoulder},
                Ry(M_PI / 2) * Rz(-M_PI / 2));
    // ... and turned by joint 1 to +y.
    expect_pose(m.fk(arm(M_PI / 2, M_PI / 2, 0, 0, 0, 0), "grasp_frame"), {kAx, reach, kAz + kShoulder},
                Rz(M_PI / 2) * Ry(M_PI / 2) * Rz(-M_PI / 2));
    // Elbow at 90 deg: forearm horizontal at elbow height.
    expect_pose(m.fk(arm(0, 0, M_PI / 2, 0, 0, 0), "grasp_frame"),
                {kAx + kFore + kFlange + kGrasp, 0, kAz + kShoulder + kUpper}, Ry(M_PI / 2) * Rz(-M_PI / 2));
    // Wrist roll turns G about the approach only.
    expect_pose(m.fk(arm(0, 0, 0, 0, 0, 0.3), "grasp_frame"), {kAx, 0, top}, Rz(0.3 - M_PI / 2));
    // E: on link 6 at (0.085, 0, 0.15 + 0.02) from the wrist, x_E along the approach.
    expect_pose(m.fk(arm(0, 0, 0, 0, 0, 0), "hokuyo_frame"), {kAx + 0.085, 0, kAz + kShoulder + kUpper + kFore + 0.17},
                Ry(-M_PI / 2));
    expect_pose(m.fk(arm(0, 0, 0, 0, 0, 0), "velodyne_link"), {-0.40, 0, 1.80}, Eigen::Matrix3d::Identity());
}

TEST(RobotModel, MimicJointMirrorsTheKnuckle) {
    const RobotModel& m = the_robot();
    Eigen::VectorXd q = Eigen::VectorXd::Zero(m.dof());
    q[m.variable_index("sdh_knuckle_joint")] = 0.4;
    const auto poses = m.link_poses(q);
    const Pose T_palm = poses[m.link_index("sdh_palm")];
    const Pose k1 = T_palm.inverse() * poses[m.link_index("sdh_finger_1_knuckle")];
    const Pose k2 = T_palm.inverse() * poses[m.link_index("sdh_finger_2_knuckle")];
    EXPECT_LT((k1.linear() - Rz(M_PI + 0.4)).norm(), 1e-9);
    EXPECT_LT((k2.linear() - Rz(M_PI - 0.4)).norm(), 1e-9);
}

TEST(RobotModel, JacobianMatchesFiniteDifferences) {
    const RobotModel& m = the_robot();
    const int g = m.link_index("grasp_frame");
    const Eigen::VectorXd q = arm(0.3, -0.7, 1.1, 0.4, -0.9, 0.2);
    const auto J = m.jacobian(q, g);
    const double h = 1e-6;
    const Pose T0 = m.fk(q, g);
    for (int v = 0; v < m.dof(); ++v) {
        Eigen::VectorXd qh = q;
        qh[v] += h;
        const Pose T1 = m.fk(qh, g);
        const Eigen::Vector3d dp = (T1.translation() - T0.translation()) / h;
        const Eigen::AngleAxisd dR(T1.linear() * T0.linear().transpose());
        const Eigen::Vector3d w = dR.angle() * dR.axis() / h;
        EXPECT_LT((J.block<3, 1>(0, v) - dp).norm(), 1e-5) << "variable " << v;
        EXPECT_LT((J.block<3, 1>(3, v) - w).norm(), 1e-5) << "variable " << v;
    }
    // The finger joints do not move G.
    EXPECT_EQ(J.col(m.variable_index("sdh_thumb_distal_joint")).norm(), 0.0);
}

TEST(RobotIk, RoundTripOnRandomReachablePoses) {
    const RobotModel& m = the_robot();
    IkParams p;
    p.time_budget = 0.0;  // deterministic: bounded by attempts only
    const IkSolver ik(m, "grasp_frame", p);
    ASSERT_EQ(ik.chain().size(), 6u);
    const Eigen::VectorXd seed = arm(0, 0.5, 1.0, 0, 0.5, 0);
    int solved = 0;
    const int n = 1000;
    for (int i = 0; i < n; ++i) {
        Eigen::VectorXd q = Eigen::VectorXd::Zero(m.dof());
        for (int v : ik.chain()) {
            const double u = uniform01(derive_seed(7, i), v);
            q[v] = m.lower_limits()[v] + u * (m.upper_limits()[v] - m.lower_limits()[v]);
        }
        const Pose goal = m.fk(q, "grasp_frame");
        const IkResult r = ik.solve(goal, seed, i);
        EXPECT_TRUE(m.within_limits(r.q)) << "solution " << i << " outside the joint limits";
        if (r.success) {
            ++solved;
            const auto [ep, eo] = ik.errors(r.q, goal);
            EXPECT_LE(ep, p.position_tolerance);
            EXPECT_LE(eo, p.orientation_tolerance);
            EXPECT_NEAR(ep, r.position_error, 1e-12);
        }
    }
    RecordProperty("solved", solved);
    EXPECT_GE(solved, 990) << solved << " of " << n << " reachable poses solved";
}

TEST(RobotIk, SameSeedSameSolution) {
    const RobotModel& m = the_robot();
    IkParams p;
    p.time_budget = 0.0;
    const IkSolver ik(m, "grasp_frame", p);
    const Pose goal = m.fk(arm(1.0, 0.8, 0.6, -0.5, 0.9, 1.2), "grasp_frame");
    const Eigen::VectorXd seed = Eigen::VectorXd::Zero(m.dof());
    const IkResult a = ik.solve(goal, seed, 3), b = ik.solve(goal, seed, 3);
    ASSERT_TRUE(a.success);
    EXPECT_EQ((a.q - b.q).norm(), 0.0);
}

TEST(RobotIk, UnreachableGoalsFailWithinTheBudget) {
    const RobotModel& m = the_robot();
    const Eigen::VectorXd seed = Eigen::VectorXd::Zero(m.dof());
    // Farther than the links reach: rejected before iterating.
    const IkSolver ik(m, "grasp_frame");
    const IkResult far = ik.solve(pose_from_xyz_rpy({3.0, 0, 0.7}, {0, 0, 0}), seed, 0);
    EXPECT_FALSE(far.success);
    EXPECT_EQ(far.status, IkStatus::kOutOfReach);
    EXPECT_EQ(far.iterations, 0);
    // Inside the reach bound of joint 1 (1.317 m) but 1.275 m from the shoulder (reach 1.067 m):
    // every attempt fails until the time budget stops the restarts.
    IkParams p;
    p.max_attempts = 1000000;
    p.time_budget = 0.02;
    const IkSolver budget(m, "grasp_frame", p);
    const IkResult r = budget.solve(pose_from_xyz_rpy({kAx + 1.25, 0, kAz}, {0, M_PI / 2, 0}), seed, 0);
    EXPECT_FALSE(r.success);
    EXPECT_EQ(r.status, IkStatus::kTimeBudget);
    EXPECT_LT(r.attempts, p.max_attempts);
    EXPECT_GT(r.position_error, p.position_tolerance);
}

TEST(RobotCollisionTest, SelfCollision) {
    const RobotModel& m = the_robot();
    const RobotCollision c(m, 0.0);
    EXPECT_FALSE(c.self_pairs().empty());
    EXPECT_FALSE(c.in_self_collision(m.link_poses(arm(0, 0, 0, 0, 0, 0))));
    EXPECT_FALSE(c.in_self_collision(m.link_poses(arm(0.5, 0.8, 1.0, 0.3, 0.7, 0))));
    // The elbow alone folds to its limit freely (the tubes stop short of the elbow module) ...
    EXPECT_FALSE(c.in_self_collision(m.link_poses(arm(0, 0, 1.97, 0, 0, 0))));
    // ... but folding the wrist too brings the thumb back onto the arm's column.
    const auto pair = c.first_self_collision(m.link_poses(arm(0, 0, 1.97, 0, 1.97, 0)));
    ASSERT_GE(pair.first, 0);
    EXPECT_EQ(m.links()[pair.first].name, "arm_link_1");
    EXPECT_EQ(m.links()[pair.second].name, "sdh_thumb_distal");
    // Shoulder and elbow folded forward: the forearm comes down onto the base.
    EXPECT_TRUE(c.in_self_collision(m.link_poses(arm(0, 1.97, 1.97, 0, 0, 0))));
    // The shoulder pitched back to its limit: the arm comes down onto the deck and the mast.
    EXPECT_TRUE(c.in_self_collision(m.link_poses(arm(0, -1.97, 0, 0, 0, 0))));
    // Disabling that pair is honoured.
    const RobotCollision d(m, 0.0, {{"arm_link_1", "sdh_thumb_distal"}});
    EXPECT_LT(d.self_pairs().size(), c.self_pairs().size());
}

TEST(RobotCollisionTest, WorldCollisionAndPadding) {
    const RobotModel& m = the_robot();
    const RobotCollision c(m, 0.0), padded(m, 0.06);
    const auto poses = m.link_poses(arm(0, 0, 0, 0, 0, 0));
    std::vector<int> links;
    for (int l : c.links_with_geometry()) links.push_back(l);
    // A 10 cm cube whose face is 11 cm from the forearm axis: 5 cm from the forearm's and the
    // wrist module's 6 cm collision radius; a 6 cm padding closes the gap.
    auto box = std::make_shared<fcl::Boxd>(0.1, 0.1, 0.1);
    const fcl::CollisionObjectd near(box, Pose(Eigen::Translation3d(kAx + 0.16, 0, kAz + 0.9)));
    EXPECT_EQ(c.first_world_collision(near, Pose::Identity(), poses, links), -1);
    EXPECT_GE(padded.first_world_collision(near, Pose::Identity(), poses, links), 0);
    // Moving the robot onto the box collides.
    const Pose T_W_B(Eigen::Translation3d(0.16, 0, 0));
    EXPECT_GE(c.first_world_collision(near, T_W_B, poses, links), 0);
    EXPECT_GT(c.smallest_extent(), 0.0);
    EXPECT_LT(c.smallest_extent(), 0.05);
}

TEST(RobotErrors, BadInputIsTyped) {
    const RobotModel& m = the_robot();
    EXPECT_THROW(m.fk(Eigen::VectorXd::Zero(3), "grasp_frame"), InvalidInput);
    Eigen::VectorXd nan = Eigen::VectorXd::Zero(m.dof());
    nan[0] = std::nan("");
    EXPECT_THROW(m.fk(nan, "grasp_frame"), InvalidInput);
    EXPECT_THROW(m.fk(Eigen::VectorXd::Zero(m.dof()), "no_such_link"), UnknownName);
    EXPECT_THROW(IkSolver(m, "no_such_link"), UnknownName);
    const IkSolver ik(m, "grasp_frame");
    Pose scaled = Pose::Identity();
    scaled.linear() *= 2.0;
    EXPECT_THROW(ik.solve(scaled, Eigen::VectorXd::Zero(m.dof())), InvalidInput);
    Pose inf = Pose::Identity();
    inf.translation().x() = INFINITY;
    EXPECT_THROW(ik.solve(inf, Eigen::VectorXd::Zero(m.dof())), InvalidInput);
    EXPECT_THROW(parse_urdf("<robot name='x'><link name='a'/><joint name='j' type='revolute'>"), MalformedFile);
    EXPECT_THROW(parse_urdf("not xml at all"), MalformedFile);
    EXPECT_THROW(parse_urdf("<robot name='x'><link name='a'/><link name='b'/><joint name='j' type='floating'>"
                            "<parent link='a'/><child link='b'/></joint></robot>"),
                 MalformedFile);
    EXPECT_THROW(load_urdf("/no/such/file.urdf"), IoError);
    IkParams bad;
    bad.max_attempts = 0;
    EXPECT_THROW(IkSolver(m, "grasp_frame", bad), InvalidInput);
}
