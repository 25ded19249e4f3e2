#include <gtest/gtest.h>

#include <cmath>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/core/random.hpp"
#include "taskgrasp/perception/filters.hpp"
#include "taskgrasp/perception/normals.hpp"
#include "taskgrasp/perception/table.hpp"

using namespace taskgrasp;
using namespace taskgrasp::perception;

namespace {

// Points on the square [0, size]^2 at height z, jittered on a grid of `step`.
PointCloud plane_grid(double size, double step, double z, std::uint64_t seed, double jitter = 0.0) {
    const int n = static_cast<int>(size / step);
    PointCloud c;
    c.points.resize(n * n, 3);
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
            const int k = i * n + j;
            c.points.row(k) << i * step, j * step, z + jitter * standard_normal(seed, k);
        }
    }
    return c;
}

}  // namespace

TEST(VoxelDownsample, OnePointPerOccupiedVoxel) {
    // 1 mm grid on a 10 x 10 cm square; 1 cm voxels aligned with it -> 100 voxels.
    const PointCloud c = plane_grid(0.1, 0.001, 0.0, 1);
    const PointCloud d = voxel_downsample(c, 0.01);
    EXPECT_NEAR(static_cast<double>(d.size()), 100.0, 22.0);  // grid/voxel alignment
    const Eigen::RowVector3d lo = c.points.colwise().minCoeff(), hi = c.points.colwise().maxCoeff();
    for (Eigen::Index i = 0; i < d.points.rows(); ++i) {
        EXPECT_TRUE((d.points.row(i).array() >= lo.array() - 1e-6).all());
        EXPECT_TRUE((d.points.row(i).array() <= hi.array() + 1e-6).all());
    }
}

TEST(VoxelDownsample, AveragesAndRenormalisesNormals) {
    PointCloud c = plane_grid(0.05, 0.002, 0.0, 2);
    c.normals.resize(c.points.rows(), 3);
    for (Eigen::Index i = 0; i < c.normals.rows(); ++i) c.normals.row(i) << 0, 0, 1;
    const PointCloud d = voxel_downsample(c, 0.01);
    ASSERT_TRUE(d.has_normals());
    for (Eigen::Index i = 0; i < d.normals.rows(); ++i) {
        EXPECT_NEAR(d.normals(i, 2), 1.0, 1e-6);
    }
}

TEST(VoxelDownsample, OpposedNormalsInOneVoxelKeepAnInputNormal) {
    // Two sides of a 2 mm thin plate fall into the same 1 cm voxels: their normals cancel.
    PointCloud c = plane_grid(0.05, 0.005, 0.001, 3);
    const Eigen::Index n = c.points.rows();
    c.points.conservativeResize(2 * n, 3);
    c.normals.resize(2 * n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
        c.points.row(n + i) = c.points.row(i);
        c.points(n + i, 2) = 0.003;
        c.normals.row(i) << 0, 0, -1;
        c.normals.row(n + i) << 0, 0, 1;
    }
    const PointCloud d = voxel_downsample(c, 0.01);
    ASSERT_GT(d.size(), 0u);
    for (Eigen::Index i = 0; i < d.normals.rows(); ++i) {
        EXPECT_NEAR(std::abs(d.normals(i, 2)), 1.0, 1e-9);  // one of the input normals, unit
    }
}

TEST(VoxelDownsample, RejectsBadInput) {
    const PointCloud c = plane_grid(0.05, 0.01, 0.0, 3);
    EXPECT_THROW(voxel_downsample(c, 0.0), InvalidInput);
    EXPECT_THROW(voxel_downsample(c, -1.0), InvalidInput);
    EXPECT_THROW(voxel_downsample(PointCloud(), 0.01), InvalidInput);
    PointCloud huge = c;
    huge.points.row(0) << 1000, 1000, 1000;
    EXPECT_THROW(voxel_downsample(huge, 1e-4), ResourceLimit);
}

TEST(StatisticalOutliers, RemovesFarPointsKeepsSurface) {
    PointCloud c = plane_grid(0.2, 0.005, 0.0, 4, 0.0005);
    const Eigen::Index n = c.points.rows();
    c.points.conservativeResize(n + 5, 3);
    for (int k = 0; k < 5; ++k) c.points.row(n + k) << 0.1, 0.1, 0.3 + 0.1 * k;
    const OutlierRemoval r = remove_statistical_outliers(c, 12, 2.0);
    for (int idx : r.kept_indices) EXPECT_LT(idx, n) << "an outlier survived";
    EXPECT_EQ(r.removed + r.kept.size(), c.size());
    EXPECT_GT(static_cast<double>(r.kept.size()), 0.97 * static_cast<double>(n));
    EXPECT_THROW(remove_statistical_outliers(c, 0, 2.0), InvalidInput);
    EXPECT_THROW(remove_statistical_outliers(c, 12, 0.0), InvalidInput);
}

TEST(CropBox, KeepsExactlyTheInside) {
    const PointCloud c = plane_grid(0.2, 0.01, 0.0, 5);
    Pose T = Pose::Identity();
    T.translation() << 0.1, 0.1, 0.0;
    const PointCloud inside = crop_box(c, T, Eigen::Vector3d(0.05, 0.05, 0.01));
    for (Eigen::Index i = 0; i < inside.points.rows(); ++i) {
        EXPECT_LE(std::abs(inside.points(i, 0) - 0.1), 0.025 + 1e-12);
        EXPECT_LE(std::abs(inside.points(i, 1) - 0.1), 0.025 + 1e-12);
    }
    EXPECT_EQ(inside.size(), 25u);  // x, y in {0.08, 0.09, 0.10, 0.11, 0.12}
    EXPECT_THROW(crop_box(c, T, Eigen::Vector3d(0, 1, 1)), InvalidInput);
}

TEST(Normals, PlaneNormalsFaceTheSensor) {
    const PointCloud c = plane_grid(0.1, 0.005, 0.3, 6, 0.0003);
    for (double sensor_z : {1.0, -1.0}) {
        Points vp(1, 3);
        vp << 0.05, 0.05, sensor_z;
        const NormalEstimation r = estimate_normals(c, vp, 12, 2);
        EXPECT_EQ(r.dropped, 0u);
        ASSERT_EQ(r.cloud.size(), c.size());
        for (Eigen::Index i = 0; i < r.cloud.normals.rows(); ++i) {
            EXPECT_GT(r.cloud.normals(i, 2) * (sensor_z > 0 ? 1 : -1), 0.98);
        }
    }
}

TEST(Normals, SphereNormalsAreRadialAndPerPointViewpoints) {
    // Points on a sphere of radius 0.1; viewpoints outside along each point's radius.
    const int n = 4000;
    PointCloud c;
    c.points.resize(n, 3);
    Points vp(n, 3);
    for (int i = 0; i < n; ++i) {
        Eigen::Vector3d d(standard_normal(9, 3 * i), standard_normal(9, 3 * i + 1), standard_normal(9, 3 * i + 2));
        d.normalize();
        c.points.row(i) = 0.1 * d.transpose();
        vp.row(i) = 2.0 * d.transpose();
    }
    const NormalEstimation r = estimate_normals(c, vp, 16);
    ASSERT_EQ(r.cloud.size() + r.dropped, c.size());
    for (Eigen::Index k = 0; k < r.cloud.points.rows(); ++k) {
        const Eigen::Vector3d radial = r.cloud.points.row(k).transpose().normalized();
        EXPECT_GT(r.cloud.normals.row(k).dot(radial), 0.95);
    }
    EXPECT_THROW(estimate_normals(c, vp.topRows(2), 16), InvalidInput);
    EXPECT_THROW(estimate_normals(c, vp, 2), InvalidInput);
}

TEST(TablePlane, FindsTheTrueTableWithin5mm) {
    // Table at z = 0.72 with 2 mm noise (5 sigma inside the 1 cm band), a box-shaped object on it, a floor patch below it
    // (smaller than the table so the table is the largest plane).
    PointCloud table = plane_grid(0.8, 0.01, 0.72, 7, 0.002);
    PointCloud floor = plane_grid(0.5, 0.01, 0.0, 8, 0.003);
    const int obj = 400;
    PointCloud c;
    c.points.resize(table.points.rows() + floor.points.rows() + obj, 3);
    c.points.topRows(table.points.rows()) = table.points;
    c.points.middleRows(table.points.rows(), floor.points.rows()) = floor.points;
    for (int i = 0; i < obj; ++i) {
        c.points.row(table.points.rows() + floor.points.rows() + i)
            << 0.4 + 0.05 * uniform01(10, 3 * i), 0.4 + 0.05 * uniform01(10, 3 * i + 1),
            0.75 + 0.15 * uniform01(10, 3 * i + 2);
    }
    TableParams params;
    params.seed = 3;
    const TableSegmentation r = segment_table_plane(c, params);
    EXPECT_NEAR(r.plane.head<3>().dot(Eigen::Vector3d::UnitZ()), 1.0, 1e-3);
    EXPECT_NEAR(-r.plane.w(), 0.72, 0.005);
    EXPECT_GT(static_cast<double>(r.inliers.size()), 0.95 * static_cast<double>(table.size()));
    // Every object point (>= 3 cm above) is "above"; no floor or table point is.
    EXPECT_EQ(r.above.size(), static_cast<std::size_t>(obj));
    for (int idx : r.above_indices) EXPECT_GE(idx, table.points.rows() + floor.points.rows());
    // The same seed gives the same plane.
    const TableSegmentation again = segment_table_plane(c, params);
    EXPECT_EQ(again.plane, r.plane);
}

TEST(TablePlane, RejectsBadInputAndReportsNoPlane) {
    PointCloud two;
    two.points.resize(2, 3);
    two.points << 0, 0, 0, 1, 1, 1;
    EXPECT_THROW(segment_table_plane(two, TableParams{}), InvalidInput);
    TableParams bad;
    bad.distance_threshold = 0.0;
    EXPECT_THROW(segment_table_plane(plane_grid(0.1, 0.01, 0, 1), bad), InvalidInput);
    // A vertical wall only: no plane within 15 deg of up.
    PointCloud wall = plane_grid(0.3, 0.01, 0.0, 11);
    wall.points.col(2) = wall.points.col(1);
    wall.points.col(1).setZero();
    EXPECT_THROW(segment_table_plane(wall, TableParams{}), Error);
}
