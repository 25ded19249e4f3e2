#include <gtest/gtest.h>

#include <cmath>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/sim/primitives.hpp"
#include "taskgrasp/sim/scene_builder.hpp"

using namespace taskgrasp;
using namespace taskgrasp::sim;

TEST(SceneBuilder, RoomTableAndObjectResting) {
    Scene scene("test");
    add_room(scene, RoomSpec{});
    TableSpec table;
    table.height = 0.7;
    add_table(scene, table);
    EXPECT_NEAR(-scene.table_plane().w(), 0.7, 1e-12);
    const ObjectModel can = make_library_object("tin_can");
    const Eigen::Matrix3d lying = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const int id = add_object_on_table(scene, "can", can, Eigen::Vector2d(1.3, 0.1), lying);
    const SceneElement& e = scene.element(id);
    EXPECT_EQ(e.kind, ElementKind::kObject);
    double min_z = 1e9, max_z = -1e9;
    for (const auto& part : e.parts_W()) {
        min_z = std::min(min_z, part.vertices.col(2).minCoeff());
        max_z = std::max(max_z, part.vertices.col(2).maxCoeff());
    }
    EXPECT_NEAR(min_z, 0.7, 1e-9);                 // rests on the table
    EXPECT_NEAR(max_z - min_z, 0.105, 1e-3);        // lying: height is the can's diameter
    EXPECT_EQ(scene.object_ids(), std::vector<int>{id});
    EXPECT_EQ(scene.element("can").id, id);
    EXPECT_THROW(scene.element("cup"), UnknownName);
    EXPECT_THROW(scene.element(99), InvalidInput);
    set_default_object_region(scene, Eigen::Vector3d(0.7, 0.7, 0.5));
    const OrientedBox& region = scene.object_region();
    EXPECT_NEAR(region.T_W_B.translation().z(), 0.7 + 0.25, 1e-12);
    EXPECT_NEAR(region.T_W_B.translation().x(), 1.3, 1e-6);
}

TEST(SceneBuilder, RejectsBadInput) {
    Scene scene("bad");
    RoomSpec room;
    room.size = Eigen::Vector2d(-1, 2);
    EXPECT_THROW(add_room(scene, room), InvalidInput);
    TableSpec table;
    table.top_thickness = 1.0;
    EXPECT_THROW(add_table(scene, table), InvalidInput);
    EXPECT_THROW(scene.table_plane(), Error);
    EXPECT_THROW(set_default_object_region(scene, Eigen::Vector3d(1, 1, 1)), Error);
    add_table(scene, TableSpec{});
    const ObjectModel box = make_library_object("box");
    add_object_on_table(scene, "box", box, Eigen::Vector2d(1.3, 0));
    EXPECT_THROW(add_object_on_table(scene, "box", box, Eigen::Vector2d(1.3, 0)), InvalidInput);
    EXPECT_THROW(scene.add_element("empty", ElementKind::kObject, Pose::Identity(), {}), InvalidInput);
    Pose skew = Pose::Identity();
    skew.matrix()(0, 1) = 0.3;
    EXPECT_THROW(scene.add_element("skew", ElementKind::kObject, skew, box.parts), InvalidInput);
    EXPECT_THROW(make_library_object("teapot"), UnknownName);
}

TEST(Scene, SampleSurfaceLiesOnTheObject) {
    Scene scene("sample");
    add_table(scene, TableSpec{});
    const int id = add_object_on_table(scene, "box", make_library_object("box"), Eigen::Vector2d(1.3, 0.0));
    std::vector<int> owner;
    const PointCloud c = scene.sample_surface(3000, 4, {}, &owner);
    ASSERT_EQ(c.size(), 3000u);
    const SceneElement& e = scene.element(id);
    const Pose T_O_W = e.T_W_O.inverse();
    const Eigen::Vector3d half = 0.5 * e.dimensions;
    for (Eigen::Index i = 0; i < c.points.rows(); ++i) {
        EXPECT_EQ(owner[static_cast<std::size_t>(i)], id);
        Eigen::Vector3d p = T_O_W * Eigen::Vector3d(c.points.row(i).transpose());
        p.z() -= half.z();  // frame O sits at the bottom centre
        const Eigen::Vector3d q = p.cwiseAbs() - half;
        EXPECT_NEAR(q.maxCoeff(), 0.0, 1e-9);  // on a face of the box
        const Eigen::Vector3d n = T_O_W.linear() * c.normals.row(i).transpose();
        EXPECT_GT(n.dot(p), 0.0);              // outward
    }
    const PointCloud again = scene.sample_surface(3000, 4);
    EXPECT_EQ(again.points, c.points);
}

TEST(Scene, MergedMeshCoversEveryElement) {
    Scene scene("merge");
    add_room(scene, RoomSpec{});
    add_table(scene, TableSpec{});
    add_box_obstacle(scene, "shelf", Eigen::Vector3d(0.4, 1.0, 1.8), Eigen::Vector2d(2.5, 1.5), 0.3);
    std::vector<int> owner;
    const TriangleMesh merged = scene.merged_mesh_W(&owner);
    EXPECT_EQ(owner.size(), merged.num_triangles());
    std::size_t expected = 0;
    for (const auto& e : scene.elements()) {
        for (const auto& part : e.parts) expected += part.num_triangles();
    }
    EXPECT_EQ(merged.num_triangles(), expected);
    const SceneElement& shelf = scene.element("shelf");
    const auto [lo, hi] = merge_meshes(shelf.parts_W()).bounds();
    EXPECT_NEAR(lo.z(), 0.0, 1e-12);
    EXPECT_NEAR(hi.z(), 1.8, 1e-12);
}

TEST(Scene, SampleSurfaceSkipsPointsHiddenInsideOtherParts) {
    // Two overlapping cubes: the faces inside the other cube are not on the union's surface.
    Scene scene("overlap");
    Pose T = Pose::Identity();
    const TriangleMesh a = make_centered_box(Eigen::Vector3d(0.2, 0.2, 0.2));
    Pose shift = Pose::Identity();
    shift.translation() << 0.1, 0, 0;
    const TriangleMesh b = a.transformed(shift);
    scene.add_element("union", ElementKind::kObject, T, {a, b});
    const PointCloud c = scene.sample_surface(4000, 2);
    ASSERT_EQ(c.size(), 4000u);
    for (Eigen::Index i = 0; i < c.points.rows(); ++i) {
        const Eigen::Vector3d p = c.points.row(i).transpose();
        const bool inside_a = (p.cwiseAbs().array() < 0.1 - 1e-9).all();
        const bool inside_b = ((p - shift.translation()).cwiseAbs().array() < 0.1 - 1e-9).all();
        EXPECT_FALSE(inside_a || inside_b) << p.transpose();
    }
}
