// Clouds as sensors write them: an organised PCD with NaN for no return, float32 or float64,
// with a VIEWPOINT, written and read back as it was (read_point_cloud's strict checks are the
// caller's; this reader keeps NaN and the image layout).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/raw_cloud_io.hpp"

using namespace taskgrasp;

namespace {

std::string temp_path(const std::string& name) {
    return (std::filesystem::temp_directory_path() / ("taskgrasp_raw_" + name)).string();
}

Points organised(int width, int height) {
    Points p(width * height, 3);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (int i = 0; i < width * height; ++i) {
        if (i % 3 == 1) {
            p.row(i) << nan, nan, nan;  // no return
        } else {
            p.row(i) << 0.1 * (i % width) + 1e-9 * i, -0.2 * (i / width), 0.75 + 0.001 * i;
        }
    }
    return p;
}

}  // namespace

TEST(RawCloudIo, OrganisedFloat64RoundTripKeepsNaNLayoutAndViewpoint) {
    const std::string path = temp_path("f64.pcd");
    const Points p = organised(5, 4);
    const Eigen::Vector4d q = Eigen::Vector4d(0.5, 0.5, -0.5, 0.5);
    write_raw_pcd(path, p, 5, 4, Eigen::Vector3d(1.0, 2.0, 3.0), q, /*float32=*/false);
    const RawCloudFile r = read_raw_point_cloud(path);
    EXPECT_EQ(r.width, 5u);
    EXPECT_EQ(r.height, 4u);
    EXPECT_EQ(r.xyz_type, "float64");
    EXPECT_TRUE(r.has_viewpoint);
    EXPECT_EQ(r.normals.rows(), 0);
    EXPECT_NEAR((r.viewpoint_origin - Eigen::Vector3d(1.0, 2.0, 3.0)).norm(), 0.0, 1e-6);
    EXPECT_NEAR(std::abs(r.viewpoint_orientation.dot(q)), 1.0, 1e-6);  // q and -q are one rotation
    ASSERT_EQ(r.points.rows(), p.rows());
    for (Eigen::Index i = 0; i < p.rows(); ++i) {
        if (std::isnan(p(i, 0))) {
            EXPECT_TRUE(std::isnan(r.points(i, 0)) && std::isnan(r.points(i, 2))) << i;
        } else {
            EXPECT_EQ(r.points.row(i), p.row(i)) << i;  // float64: exact
        }
    }
}

TEST(RawCloudIo, Float32RoundTripIsFloatExact) {
    const std::string path = temp_path("f32.pcd");
    const Points p = organised(7, 3);
    write_raw_pcd(path, p, 7, 3, Eigen::Vector3d::Zero(), Eigen::Vector4d(1, 0, 0, 0));
    const RawCloudFile r = read_raw_point_cloud(path);
    EXPECT_EQ(r.xyz_type, "float32");
    for (Eigen::Index i = 0; i < p.rows(); ++i) {
        for (int c = 0; c < 3; ++c) {
            if (!std::isnan(p(i, c))) {
                EXPECT_EQ(r.points(i, c), static_cast<double>(static_cast<float>(p(i, c))));
            }
        }
    }
}

TEST(RawCloudIo, PcdWithoutViewpointLineSaysSo) {
    const std::string path = temp_path("novp.pcd");
    std::ofstream(path) << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                           "POINTS 2\nDATA ascii\n0 0 1\nnan nan nan\n";
    const RawCloudFile r = read_raw_point_cloud(path);
    EXPECT_FALSE(r.has_viewpoint);
    EXPECT_EQ(r.width, 2u);
    EXPECT_TRUE(std::isnan(r.points(1, 0)));
}

TEST(RawCloudIo, BadWritesThrow) {
    const Points p = organised(2, 2);
    EXPECT_THROW(write_raw_pcd(temp_path("a.pcd"), p, 3, 2, Eigen::Vector3d::Zero(), Eigen::Vector4d(1, 0, 0, 0)),
                 InvalidInput);
    EXPECT_THROW(write_raw_pcd(temp_path("a.pcd"), p, 2, 2, Eigen::Vector3d::Zero(), Eigen::Vector4d(2, 0, 0, 0)),
                 InvalidInput);
    EXPECT_THROW(write_raw_pcd(temp_path("a.ply"), p, 2, 2, Eigen::Vector3d::Zero(), Eigen::Vector4d(1, 0, 0, 0)),
                 InvalidInput);
}
