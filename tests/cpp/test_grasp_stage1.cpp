// Stage 1 (normal histograms, orientation search) and the gripper-grid rasterisation.
#include <gtest/gtest.h>

#include <cmath>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/grasp/normal_histogram.hpp"
#include "taskgrasp/grasp/orientation_search.hpp"
#include "taskgrasp/grasp/voxel_grid.hpp"

using namespace taskgrasp;
using namespace taskgrasp::grasp;

namespace {

constexpr double kPi = 3.14159265358979323846;
const double kBin = kPi / 6;

Eigen::Vector3d spherical(double theta_deg, double phi_deg) {
    const double t = theta_deg * kPi / 180, p = phi_deg * kPi / 180;
    return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

// Two opposed fingertips closing along y plus a palm contact along z (a lateral grasp).
GraspType lateral() {
    GraspType t;
    t.name = "lateral";
    ContactVector a, b, palm;
    a.start = {0, -0.055, 0};
    a.direction = a.normal = {0, 1, 0};
    b.start = {0, 0.055, 0};
    b.direction = b.normal = {0, -1, 0};
    palm.start = {0, 0, -0.055};
    palm.direction = palm.normal = {0, 0, 1};
    t.fingers = {a, b};
    t.has_palm_contact = true;
    t.palm = palm;
    t.constraints = {{Eigen::Vector3d(-0.06, -0.06, -0.17), Eigen::Vector3d(0.06, 0.06, -0.07)}};
    return t;
}

}  // namespace

TEST(NormalHistogram, BinsAreCentredOnMultiplesOfTheBinWidth) {
    const NormalHistogram h(kBin);
    EXPECT_EQ(h.rows(), 7);           // centres 0, 30, ..., 180 deg
    EXPECT_EQ(h.azimuth_bins(), 12);  // centres 0, 30, ..., 330 deg
    EXPECT_EQ(h.size(), 2 + 5 * 12);
    // +x: theta 90 (row 3), phi 0; +y: phi 90 (azimuth 3); -x: phi 180.
    EXPECT_EQ(h.row_of(h.bin_of({1, 0, 0})), 3);
    EXPECT_EQ(h.azimuth_of(h.bin_of({1, 0, 0})), 0);
    EXPECT_EQ(h.azimuth_of(h.bin_of({0, 1, 0})), 3);
    EXPECT_EQ(h.azimuth_of(h.bin_of({-1, 0, 0})), 6);
    EXPECT_EQ(h.azimuth_of(h.bin_of({0, -1, 0})), 9);
    // Within half a bin of a centre stays in it, on both sides (no edge at the axes).
    EXPECT_EQ(h.bin_of(spherical(90 + 14, 0 - 14)), h.bin_of({1, 0, 0}));
    EXPECT_EQ(h.bin_of(spherical(90 - 14, 0 + 14)), h.bin_of({1, 0, 0}));
    EXPECT_NE(h.bin_of(spherical(90 + 16, 0)), h.bin_of({1, 0, 0}));
    // Azimuth wraps: 350 deg is the 0 deg bin.
    EXPECT_EQ(h.bin_of(spherical(90, 350)), h.bin_of({1, 0, 0}));
}

TEST(NormalHistogram, PolesAreSingleCapBinsWhateverTheAzimuth) {
    const NormalHistogram h(kBin);
    EXPECT_EQ(h.bin_of({0, 0, 1}), 0);
    EXPECT_EQ(h.bin_of({0, 0, -1}), h.size() - 1);
    for (double phi = 0; phi < 360; phi += 37) {
        EXPECT_EQ(h.bin_of(spherical(14.9, phi)), 0) << phi;
        EXPECT_EQ(h.bin_of(spherical(180 - 14.9, phi)), h.size() - 1) << phi;
        EXPECT_NE(h.bin_of(spherical(15.1, phi)), 0) << phi;
    }
}

TEST(NormalHistogram, CountsAndBadInput) {
    NormalHistogram h(kPi / 12);
    Points n(3, 3);
    n << 1, 0, 0, 1, 0, 0, 0, 0, 1;
    h.add_all(n);
    EXPECT_DOUBLE_EQ(h.count(h.bin_of({1, 0, 0})), 2.0);
    EXPECT_DOUBLE_EQ(h.count(0), 1.0);
    Points bad(1, 3);
    bad << std::nan(""), 0, 0;
    EXPECT_THROW(h.add_all(bad), InvalidInput);
    EXPECT_THROW(NormalHistogram{0.4}, InvalidInput);       // 22.9 deg does not divide 180
    EXPECT_THROW(NormalHistogram{kPi}, InvalidInput);       // wider than 90 deg
    EXPECT_NO_THROW(NormalHistogram{kPi / 7});               // the thesis's figure 4.5
}

TEST(NormalHistogram, SoftBinsCountNormalsNearAnEdgeOnBothSides) {
    // The library cone's sides: normals 15.4 deg above horizontal, polar angle 74.6 deg, just
    // inside the 60 deg row whose edge is at 75 deg.
    const Eigen::Vector3d side = spherical(74.6, 0), horizontal(1, 0, 0);
    NormalHistogram hard(kBin), soft(kBin, 5 * kPi / 180);
    hard.add(side);
    soft.add(side);
    EXPECT_DOUBLE_EQ(hard.count(hard.bin_of(horizontal)), 0.0);
    EXPECT_DOUBLE_EQ(soft.count(soft.bin_of(horizontal)), 1.0);
    EXPECT_DOUBLE_EQ(soft.count(soft.bin_of(side)), 1.0);
    // Near a corner a normal counts in up to four bins; in the middle of a bin in one.
    NormalHistogram corner(kBin, 5 * kPi / 180);
    corner.add(spherical(74, 14));
    double total = 0;
    for (int b = 0; b < corner.size(); ++b) total += corner.count(b);
    EXPECT_DOUBLE_EQ(total, 4.0);
    NormalHistogram middle(kBin, 5 * kPi / 180);
    middle.add(spherical(60, 30));
    total = 0;
    for (int b = 0; b < middle.size(); ++b) total += middle.count(b);
    EXPECT_DOUBLE_EQ(total, 1.0);
    // Next to a cap: the cap and the ring row.
    NormalHistogram cap(kBin, 5 * kPi / 180);
    cap.add(spherical(13, 0));
    EXPECT_DOUBLE_EQ(cap.count(0), 1.0);
    EXPECT_DOUBLE_EQ(cap.count(cap.bin_of(spherical(30, 0))), 1.0);
    EXPECT_THROW((NormalHistogram{kBin, kBin}), InvalidInput);
}

TEST(OrientationSearch, ThesisRangeHas576CombinationsAndApproachFollowsPitchAndYaw) {
    const auto roll = angle_range(0, 2 * kPi, kBin), pitch = angle_range(-kPi / 2, kPi / 6, kBin),
               yaw = angle_range(0, 2 * kPi, kBin);
    EXPECT_EQ(roll.size() * pitch.size() * yaw.size(), 576u);
    EXPECT_THROW(angle_range(0, 1, 0), InvalidInput);
    EXPECT_THROW(angle_range(1, 0, 0.1), InvalidInput);
    for (double p : {-kPi / 2, -kPi / 6, 0.0, kPi / 6}) {
        for (double y : {0.0, kPi / 3, 4.0}) {
            const Eigen::Matrix3d R = search_rotation(0.7, p, y);
            const Eigen::Vector3d approach = R.col(2);
            EXPECT_NEAR((approach - Eigen::Vector3d(std::cos(p) * std::cos(y), std::cos(p) * std::sin(y), std::sin(p))).norm(), 0, 1e-12);
            EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
        }
    }
    // Roll spins the hand about its approach axis.
    const Eigen::Matrix3d R0 = search_rotation(0, 0, 0), R1 = search_rotation(kPi / 2, 0, 0);
    EXPECT_NEAR((R0.col(2) - R1.col(2)).norm(), 0, 1e-12);
    EXPECT_NEAR(R0.col(1).dot(R1.col(1)), 0, 1e-12);
}

TEST(OrientationSearch, TopDownRepeatsAreDropped) {
    std::size_t dup = 0;
    const auto o = distinct_orientations({angle_range(0, 2 * kPi, kBin), {-kPi / 2}, angle_range(0, 2 * kPi, kBin)}, &dup);
    // At pitch -90 deg only roll - yaw matters: 144 combinations are 12 rotations.
    EXPECT_EQ(o.size(), 12u);
    EXPECT_EQ(dup, 132u);
    const auto side = distinct_orientations({angle_range(0, 2 * kPi, kBin), {0.0}, angle_range(0, 2 * kPi, kBin)}, &dup);
    EXPECT_EQ(side.size(), 144u);
    EXPECT_EQ(dup, 0u);
    EXPECT_THROW(distinct_orientations({{}, {0.0}, {0.0}}), InvalidInput);
}

TEST(Stage1, BoxKeepsExactlyTheFaceAlignedOrientationsForLateral) {
    // Normals of a complete axis-aligned box: every face normal, many times.
    Points normals(60, 3);
    const Eigen::Vector3d faces[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (int i = 0; i < 60; ++i) normals.row(i) = faces[i % 6].transpose();
    NormalHistogram h(kBin);
    h.add_all(normals);
    const auto all = distinct_orientations({angle_range(0, 2 * kPi, kBin), angle_range(-kPi / 2, kPi / 6, kBin),
                                            angle_range(0, 2 * kPi, kBin)});
    const GraspType t = lateral();
    const auto kept = match_orientations(h, t, all);
    auto axis_aligned = [](const Eigen::Vector3d& v) { return std::abs(v.cwiseAbs().maxCoeff() - 1.0) < 1e-9; };
    std::size_t aligned = 0;
    for (const auto& o : all) {
        const bool face_aligned = axis_aligned(o.R_W_g.col(1)) && axis_aligned(o.R_W_g.col(2));
        aligned += face_aligned ? 1 : 0;
    }
    EXPECT_EQ(kept.size(), aligned);
    for (const auto& k : kept) {
        EXPECT_TRUE(axis_aligned(k.orientation.R_W_g.col(1)) && axis_aligned(k.orientation.R_W_g.col(2)));
        EXPECT_NEAR(k.rank, 3 * std::log(10.0), 1e-9);  // three contacts, ten normals per face
    }
    // A single visible face has nothing for the opposed fingers.
    NormalHistogram one_face(kBin);
    Points front(10, 3);
    front.rowwise() = Eigen::RowVector3d(-1, 0, 0);
    one_face.add_all(front);
    EXPECT_TRUE(match_orientations(one_face, t, all).empty());
}

TEST(GripperKernel, ContactsArePositiveBoxesWinAndPathsCloseInOrder) {
    const GraspType t = lateral();
    const double res = 0.01;
    const GripperKernel k = make_kernel(t, Eigen::Matrix3d::Identity(), res);
    ASSERT_EQ(k.contact_paths.size(), 3u);
    // Finger a closes along +y from y = -5.5 cm to -1.75 cm: the voxels whose centres it spans,
    // -5 .. -2 (the end at -5.5 is a voxel boundary and does not reach into -6); its spacing
    // from -7 to -5.5 cm is -7 .. -6.
    const auto& a = k.contact_paths[0];
    ASSERT_FALSE(a.empty());
    for (std::size_t i = 1; i < a.size(); ++i) EXPECT_EQ(a[i].y(), a[i - 1].y() + 1);
    EXPECT_EQ(a.front().y(), -5);
    EXPECT_EQ(a.back().y(), -2);
    int positives = 0, penalties = 0;
    for (const auto& kv : k.voxels) {
        EXPECT_TRUE(kv.value == 1 || kv.value == -255);
        (kv.value > 0 ? positives : penalties) += 1;
        if (kv.offset == Eigen::Vector3i(0, -7, 0)) {
            EXPECT_EQ(kv.value, -255);  // finger spacing
        }
        if (kv.offset == Eigen::Vector3i(0, -6, 0)) {
            EXPECT_EQ(kv.value, -255);  // the spacing starts where the contact ends
        }
        if (kv.offset == Eigen::Vector3i(0, -5, 0)) {
            EXPECT_EQ(kv.value, 1);
        }
        if (kv.offset == Eigen::Vector3i(0, 0, -12)) {
            EXPECT_EQ(kv.value, -255);  // wrist box
        }
    }
    EXPECT_EQ(positives, k.positive_count);
    EXPECT_EQ(penalties, k.negative_count);
    EXPECT_GE(k.extent.z(), 17);
    EXPECT_LE(k.extent.maxCoeff(), std::ceil(model_radius(t) / res) + 1);
    // Rotating the model rotates the kernel: a quarter turn about z maps y offsets onto -x.
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const GripperKernel kr = make_kernel(t, Rz, res);
    EXPECT_EQ(kr.positive_count, k.positive_count);
    EXPECT_EQ(kr.contact_paths[0].back(), Eigen::Vector3i(2, 0, 0));
    // A constraint box over a contact takes the contact's voxels away from it.
    GraspType boxed = t;
    boxed.constraints.push_back({Eigen::Vector3d(-0.01, -0.035, -0.01), Eigen::Vector3d(0.01, -0.025, 0.01)});
    const GripperKernel kb = make_kernel(boxed, Eigen::Matrix3d::Identity(), res);
    // The box spans y in [-3.5, -2.5] cm: it fills voxel -3 and only touches -4 and -2.
    ASSERT_EQ(kb.contact_paths[0].size(), k.contact_paths[0].size() - 1);
    for (const auto& o : kb.contact_paths[0]) EXPECT_NE(o.y(), -3) << o.transpose();
    // A rotated 12 x 12 x 10 cm box marks at least its volume (1440 voxels of 1 cm) and at most
    // the volume of the box grown by half a voxel on every side (13 x 13 x 11), plus the finger's
    // spacing voxels.
    const Eigen::Matrix3d Rx = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    GraspType only_box = t;
    only_box.fingers.resize(1);
    only_box.has_palm_contact = false;
    int box_voxels = 0;
    for (const auto& kv : make_kernel(only_box, Rx, res).voxels) box_voxels += kv.value < 0 ? 1 : 0;
    EXPECT_GE(box_voxels, 1440);
    EXPECT_LE(box_voxels, 13 * 13 * 11 + 2);
    EXPECT_THROW(make_kernel(t, Eigen::Matrix3d::Identity(), 0.0), InvalidInput);
    EXPECT_THROW(make_kernel(t, Eigen::Matrix3d::Identity(), res, 1), InvalidInput);
}

TEST(GraspType, ValidationNamesTheBadField) {
    GraspType t = lateral();
    EXPECT_NO_THROW(t.validate());
    EXPECT_EQ(t.contact_count(), 3);
    GraspType bad = t;
    bad.fingers[0].direction = {0, 2, 0};
    EXPECT_THROW(bad.validate(), InvalidInput);
    bad = t;
    bad.fingers[1].length = -0.01;
    EXPECT_THROW(bad.validate(), InvalidInput);
    bad = t;
    bad.constraints[0].max.x() = -1;
    EXPECT_THROW(bad.validate(), InvalidInput);
    bad = t;
    bad.fingers.clear();
    EXPECT_THROW(bad.validate(), InvalidInput);
    GripperModel g{"g", {t, t}};
    EXPECT_THROW(g.validate(), InvalidInput);  // duplicate names
    g.types.pop_back();
    EXPECT_THROW(g.type("power"), UnknownName);
}
