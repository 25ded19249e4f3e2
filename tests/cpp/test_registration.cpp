#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/core/random.hpp"
#include "taskgrasp/perception/filters.hpp"
#include "taskgrasp/registration/gicp.hpp"
#include "taskgrasp/registration/scan_pipeline.hpp"
#include "taskgrasp/registration/transform_similarity.hpp"
#include "taskgrasp/sim/lidar.hpp"
#include "taskgrasp/sim/object_library.hpp"
#include "taskgrasp/sim/raycaster.hpp"
#include "taskgrasp/sim/scene_builder.hpp"
#include "surface_samples.hpp"

using namespace taskgrasp;
using namespace taskgrasp::registration;
using taskgrasp::testing_clouds::box_surface;

namespace {

constexpr double kDeg = M_PI / 180.0;

// The library box (9 x 6 x 15 cm) on the default table, centre of the box in W.
struct BoxWorld {
    sim::Scene scene{"box"};
    Eigen::Vector3d center;
    BoxWorld() {
        sim::add_table(scene, sim::TableSpec{});
        sim::add_object_on_table(scene, "box", sim::make_library_object("box"), Eigen::Vector2d(1.3, 0.0));
        center = Eigen::Vector3d(1.3, 0.0, 0.72 + 0.075);
    }
};

// A prepared Hokuyo sweep of the box from azimuth `az_deg` (elevation 30 deg, 1.2 m), cropped
// to a `crop` m cube around the object (some table included), in W. Range noise `sigma` (m).
PointCloud box_scan(const BoxWorld& world, double az_deg, std::uint64_t seed, double sigma = 0.01,
                   double crop = 0.3) {
    const sim::RayCaster caster(world.scene);
    const Pose T_W_E = view_pose_around(world.center, az_deg * kDeg, 30.0 * kDeg, 1.2);
    sim::HokuyoParams hp;
    hp.range.range_sigma = sigma;
    const sim::Scan scan = sim::hokuyo_sweep(caster, T_W_E, hp, seed, 2);
    PointCloud raw(scan.points_W());
    Pose T_W_O = Pose::Identity();
    T_W_O.translation() = world.center;
    const PointCloud cropped = perception::crop_box(raw, T_W_O, Eigen::Vector3d::Constant(crop));
    const Points origin = T_W_E.translation().transpose();
    return prepare_scan(cropped, origin).cloud;
}

// A rotation of `angle` about `axis` through `pivot`, then a translation `t` (W).
Pose offset_about(const Eigen::Vector3d& pivot, const Eigen::Vector3d& axis, double angle,
                  const Eigen::Vector3d& t) {
    Pose T = Pose::Identity();
    T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    T.translation() = pivot - T.linear() * pivot + t;
    return T;
}

double rotation_deg(const Pose& E) {
    return Eigen::AngleAxisd(E.linear()).angle() / kDeg;
}

GicpParams params_for(Method m) {
    GicpParams p;
    p.method = m;
    return p;
}

class BoxScans : public ::testing::TestWithParam<Method> {
   protected:
    static void SetUpTestSuite() {
        world_ = new BoxWorld();
        // Exact ranges: with the default 1 cm noise the 9 x 6 cm faces do not fix the yaw of the
        // box to a degree (see docs/registration.md); the geometry of partial overlap remains.
        target_ = new PointCloud(box_scan(*world_, 180.0, 1, 0.0));
        second_ = new PointCloud(box_scan(*world_, 225.0, 2, 0.0));
    }
    static void TearDownTestSuite() {
        delete world_;
        delete target_;
        delete second_;
    }
    static BoxWorld* world_;
    static PointCloud* target_;
    static PointCloud* second_;
};
BoxWorld* BoxScans::world_ = nullptr;
PointCloud* BoxScans::target_ = nullptr;
PointCloud* BoxScans::second_ = nullptr;

}  // namespace

TEST(Method, NamesRoundTrip) {
    EXPECT_EQ(method_from_string("gicp3p"), Method::kGicp3P);
    EXPECT_EQ(method_from_string("gicp6p"), Method::kGicp6P);
    EXPECT_STREQ(to_string(Method::kGicp6P), "gicp6p");
    EXPECT_THROW(method_from_string("icp"), UnknownName);
}

TEST_P(BoxScans, RecoversKnownOffsetBetweenOverlappingPartialScans) {
    ASSERT_GT(target_->size(), 500u);
    ASSERT_GT(second_->size(), 500u);
    // 5 cm / 10 deg offset of the second scan about the box centre.
    const Pose T_off = offset_about(world_->center, Eigen::Vector3d(0.3, -0.2, 1.0), 10.0 * kDeg,
                                    0.05 * Eigen::Vector3d(1.0, -1.0, 0.5).normalized());
    const PointCloud source = second_->transformed(T_off);
    const RegistrationResult r = register_scans(source, *target_, params_for(GetParam()));
    EXPECT_TRUE(r.converged) << r.reason;
    EXPECT_GT(r.correspondences, 300u);
    EXPECT_GT(r.iterations, 1);
    const Pose E = r.T_target_source * T_off;  // identity when exact
    const double at_object_mm = (E * world_->center - world_->center).norm() * 1e3;
    EXPECT_LT(at_object_mm, 5.0);
    EXPECT_LT(rotation_deg(E), 1.5);
    // Thesis TS (at the origin of W, 1.5 m from the box) stays far below the 5 cm failure mark.
    const double ts = transform_similarity(r.T_target_source, T_off.inverse());
    EXPECT_FALSE(registration_failed(ts));
    std::printf("[ %s ] error at the box %.2f mm, %.3f deg, TS %.2f mm, %d iterations, fitness %.3g m^2, %zu pairs, %s\n",
                to_string(GetParam()), at_object_mm, rotation_deg(E), ts * 1e3, r.iterations, r.fitness,
                r.correspondences, r.reason.c_str());
}

TEST_P(BoxScans, IdentityWhenSourceEqualsTarget) {
    const RegistrationResult r = register_scans(*target_, *target_, params_for(GetParam()));
    EXPECT_TRUE(r.converged) << r.reason;
    EXPECT_LT(r.T_target_source.translation().norm(), 1e-6);
    EXPECT_LT(rotation_deg(r.T_target_source), 1e-5);
    EXPECT_NEAR(r.fitness, 0.0, 1e-12);
    EXPECT_EQ(r.correspondences, target_->size());
}

TEST_P(BoxScans, NonConvergenceIsReported) {
    const Pose T_off = offset_about(world_->center, Eigen::Vector3d::UnitZ(), 10.0 * kDeg,
                                    Eigen::Vector3d(0.05, 0.0, 0.0));
    GicpParams p = params_for(GetParam());
    p.max_iterations = 1;
    const RegistrationResult r = register_scans(second_->transformed(T_off), *target_, p);
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.iterations, 1);
    EXPECT_NE(r.reason.find("max_iterations"), std::string::npos) << r.reason;
    // The pose after the one iteration is still returned.
    EXPECT_FALSE(r.T_target_source.isApprox(Pose::Identity()));
}

TEST_P(BoxScans, SameResultForAnyThreadCount) {
    const Pose T_off = offset_about(world_->center, Eigen::Vector3d::UnitZ(), 5.0 * kDeg,
                                    Eigen::Vector3d(0.02, 0.01, 0.0));
    const PointCloud source = second_->transformed(T_off);
    GicpParams p = params_for(GetParam());
    p.threads = 1;
    const RegistrationResult a = register_scans(source, *target_, p);
    for (const int threads : {2, 3}) {
        p.threads = threads;
        const RegistrationResult b = register_scans(source, *target_, p);
        EXPECT_EQ(a.iterations, b.iterations);
        EXPECT_EQ(a.correspondences, b.correspondences);
        EXPECT_TRUE(a.T_target_source.matrix() == b.T_target_source.matrix()) << threads << " threads";
    }
}

// The modelling loop registers every scan to the same model: a GicpTarget built once gives
// bit-identical results to building it per call, for several sources in a row.
TEST_P(BoxScans, PreparedTargetIsReusableAndGivesTheSameResult) {
    GicpParams p = params_for(GetParam());
    const GicpTarget prepared(*target_, p);
    EXPECT_EQ(prepared.size(), target_->size());
    for (const double yaw_deg : {5.0, -3.0}) {
        const Pose T_off = offset_about(world_->center, Eigen::Vector3d::UnitZ(), yaw_deg * kDeg,
                                        Eigen::Vector3d(0.02, -0.01, 0.0));
        const PointCloud source = second_->transformed(T_off);
        const RegistrationResult a = register_scans(source, *target_, p);
        const RegistrationResult b = register_scans(source, prepared, p);
        EXPECT_EQ(a.iterations, b.iterations);
        EXPECT_TRUE(a.T_target_source.matrix() == b.T_target_source.matrix()) << yaw_deg;
        EXPECT_TRUE(b.converged) << b.reason;
    }
}

TEST_P(BoxScans, TooFewPointsIsAResultNotACrash) {
    GicpParams p = params_for(GetParam());
    p.min_points = static_cast<int>(target_->size()) + 1;
    const RegistrationResult r = register_scans(*second_, *target_, p);
    EXPECT_FALSE(r.converged);
    EXPECT_NE(r.reason.find("too few points"), std::string::npos) << r.reason;
}

INSTANTIATE_TEST_SUITE_P(Methods, BoxScans, ::testing::Values(Method::kGicp3P, Method::kGicp6P),
                         [](const ::testing::TestParamInfo<Method>& p) { return std::string(to_string(p.param)); });

// Figure 3.5: a thin plate (2 cm). The target has every face; the source (what a view from
// above one corner sees: the top and two sides) is 1.4 cm too low, so in xyz its top face is
// nearer the target's bottom face (0.6 cm) than its own (1.4 cm): GICP_3P pairs the opposite
// faces and settles with the top on the bottom; in 6D the opposed normals keep them apart.
constexpr int kTopAndTwoSides = (1 << 5) | (1 << 1) | (1 << 3);

TEST(SixD, SimilarSurfacesWithDifferentNormalsTrapGicp3PButNotGicp6P) {
    const Eigen::Vector3d size(0.20, 0.15, 0.02);
    const PointCloud target = box_surface(size, 40000.0, 3);
    Pose T_off = Pose::Identity();
    T_off.translation() << 0.004, -0.003, -0.014;
    const PointCloud source = box_surface(size, 40000.0, 4, kTopAndTwoSides).transformed(T_off);
    GicpParams p;
    p.min_points = 10;
    p.method = Method::kGicp3P;
    const RegistrationResult r3 = register_scans(source, target, p);
    p.method = Method::kGicp6P;
    const RegistrationResult r6 = register_scans(source, target, p);
    const double e3 = (r3.T_target_source * T_off).translation().norm();
    const double e6 = (r6.T_target_source * T_off).translation().norm();
    std::printf("[ plate ] GICP_3P error %.2f mm (%s), GICP_6P error %.2f mm (%s)\n", e3 * 1e3,
                r3.reason.c_str(), e6 * 1e3, r6.reason.c_str());
    EXPECT_TRUE(r6.converged) << r6.reason;
    EXPECT_LT(e6, 0.001);
    EXPECT_GT(e3, 0.01);  // trapped a plate thickness away
}

// The 6D search must rotate the source normals by the current estimate: the same partial plate
// given in a source frame turned upside down (its normals flipped there), with the flip in the
// initial guess. Unrotated normals would pair the top face with the target's bottom face.
TEST(SixD, SearchUsesSourceNormalsRotatedByTheEstimate) {
    const Eigen::Vector3d size(0.20, 0.15, 0.02);
    const PointCloud target = box_surface(size, 40000.0, 5);
    Pose T_off = Pose::Identity();
    T_off.translation() << 0.003, 0.002, 0.006;
    Pose F = Pose::Identity();  // source frame S: the target frame turned by 180 deg about x
    F.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    F.translation() << 0.1, 0.075, 0.01;
    // Points in S: p_S = F^-1 T_off p.
    const PointCloud source_S =
        box_surface(size, 40000.0, 6, kTopAndTwoSides).transformed(F.inverse() * T_off);
    GicpParams p;
    p.min_points = 10;
    p.method = Method::kGicp6P;
    const RegistrationResult r = register_scans(source_S, target, p, F);
    // Ideal T_target_source = T_off^-1 F.
    const Pose E = r.T_target_source * (T_off.inverse() * F).inverse();
    EXPECT_TRUE(r.converged) << r.reason;
    EXPECT_LT(E.translation().norm(), 0.001);
    EXPECT_LT(rotation_deg(E), 0.5);
}

TEST(Registration, RejectsBadInput) {
    const PointCloud good = box_surface(Eigen::Vector3d(0.1, 0.1, 0.1), 20000.0, 7);
    GicpParams p;
    EXPECT_THROW(register_scans(PointCloud(), good, p), InvalidInput);
    EXPECT_THROW(register_scans(good, PointCloud(), p), InvalidInput);
    PointCloud nan = good;
    nan.points(3, 1) = std::nan("");
    EXPECT_THROW(register_scans(nan, good, p), InvalidInput);
    EXPECT_THROW(register_scans(good, nan, p), InvalidInput);
    // GICP_6P needs normals on both clouds; GICP_3P does not.
    const PointCloud bare(good.points);
    EXPECT_THROW(register_scans(bare, good, p), InvalidInput);
    EXPECT_THROW(register_scans(good, bare, p), InvalidInput);
    GicpParams p3;
    p3.method = Method::kGicp3P;
    EXPECT_NO_THROW(register_scans(bare, bare, p3));
    // Non-rigid initial guesses.
    Pose scaled = Pose::Identity();
    scaled.linear() *= 1.1;
    EXPECT_THROW(register_scans(good, good, p, scaled), InvalidInput);
    Pose sheared = Pose::Identity();
    sheared.linear()(0, 1) = 0.2;
    EXPECT_THROW(register_scans(good, good, p, sheared), InvalidInput);
    Pose nan_pose = Pose::Identity();
    nan_pose.translation().x() = std::nan("");
    EXPECT_THROW(register_scans(good, good, p, nan_pose), InvalidInput);
    // Parameters out of range.
    auto bad = [&](auto mutate) {
        GicpParams q;
        mutate(q);
        EXPECT_THROW(register_scans(good, good, q), InvalidInput);
    };
    bad([](GicpParams& q) { q.max_iterations = 0; });
    bad([](GicpParams& q) { q.max_correspondence_distance = 0.0; });
    bad([](GicpParams& q) { q.max_correspondence_distance = std::nan(""); });
    bad([](GicpParams& q) { q.transformation_epsilon = -1.0; });
    bad([](GicpParams& q) { q.fitness_epsilon = -1e-3; });
    bad([](GicpParams& q) { q.normal_scale = -1.0; });
    bad([](GicpParams& q) { q.normal_scale = INFINITY; });
    bad([](GicpParams& q) { q.covariance_k = 2; });
    bad([](GicpParams& q) { q.covariance_epsilon = 0.0; });
    bad([](GicpParams& q) { q.max_inner_iterations = 0; });
    bad([](GicpParams& q) { q.threads = -1; });
}

TEST(GicpTarget, RejectsParametersItWasNotBuiltWith) {
    const PointCloud good = box_surface(Eigen::Vector3d(0.1, 0.1, 0.1), 20000.0, 7);
    GicpParams p;
    const GicpTarget prepared(good, p);
    GicpParams other = p;
    other.covariance_k = 10;
    EXPECT_THROW(register_scans(good, prepared, other), InvalidInput);
    other = p;
    other.normal_scale = 2.0;
    EXPECT_THROW(register_scans(good, prepared, other), InvalidInput);
    const GicpTarget bare(PointCloud(good.points), p);
    EXPECT_THROW(register_scans(good, bare, p), InvalidInput);  // GICP_6P needs the normals
    GicpParams p3 = p;
    p3.method = Method::kGicp3P;
    EXPECT_NO_THROW(register_scans(PointCloud(good.points), bare, p3));
    EXPECT_THROW(GicpTarget(PointCloud(), p), InvalidInput);
}

TEST(TransformSimilarity, KnownAnswers) {
    const Pose I = Pose::Identity();
    EXPECT_DOUBLE_EQ(transform_similarity(I, I), 0.0);
    // Pure translation t: |t| at the origin and at any point.
    Pose T = Pose::Identity();
    T.translation() << 0.03, 0.04, 0.0;
    EXPECT_NEAR(transform_similarity(T, I), 0.05, 1e-15);
    Points pts(3, 3);
    pts << 1, 2, 3, -1, 0, 0.5, 0.2, 0.2, 0.2;
    EXPECT_NEAR(transform_similarity(T, I, pts), 0.05, 1e-15);
    // The same transform twice: 0 wherever measured.
    const Pose A = offset_about(Eigen::Vector3d(1, 0, 0.8), Eigen::Vector3d(0, 1, 1), 0.3,
                                Eigen::Vector3d(0.1, 0, 0));
    EXPECT_NEAR(transform_similarity(A, A), 0.0, 1e-15);
    // A rotation about the origin moves the origin nowhere (thesis TS = 0), but a point at
    // 1 m by 2 sin(angle / 2).
    Pose R = Pose::Identity();
    R.linear() = Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_NEAR(transform_similarity(R, I), 0.0, 1e-15);
    Points x(1, 3);
    x << 1, 0, 0;
    EXPECT_NEAR(transform_similarity(R, I, x), 2 * std::sin(5 * kDeg), 1e-12);
    // Only the difference of the two transforms' translations counts at the origin.
    Pose B = A;
    B.translation() += Eigen::Vector3d(0, 0.02, 0);
    EXPECT_NEAR(transform_similarity(A, B), 0.02, 1e-12);
}

TEST(TransformSimilarity, FailureThresholdAndBadInput) {
    EXPECT_FALSE(registration_failed(0.05));
    EXPECT_TRUE(registration_failed(0.0501));
    EXPECT_FALSE(registration_failed(0.0));
    EXPECT_TRUE(registration_failed(0.02, 0.01));
    EXPECT_THROW(registration_failed(std::nan("")), InvalidInput);
    EXPECT_THROW(registration_failed(0.01, 0.0), InvalidInput);
    Pose scaled = Pose::Identity();
    scaled.linear() *= 2.0;
    EXPECT_THROW(transform_similarity(scaled, Pose::Identity()), InvalidInput);
    EXPECT_THROW(transform_similarity(Pose::Identity(), scaled), InvalidInput);
    EXPECT_THROW(transform_similarity(Pose::Identity(), Pose::Identity(), Points(0, 3)), InvalidInput);
    Points nan(1, 3);
    nan << 0, std::nan(""), 0;
    EXPECT_THROW(transform_similarity(Pose::Identity(), Pose::Identity(), nan), InvalidInput);
}

TEST(PrepareScan, FiltersAndOrientsNormalsToTheSensor) {
    const BoxWorld world;
    const sim::RayCaster caster(world.scene);
    const Pose T_W_E = view_pose_around(world.center, 200.0 * kDeg, 30.0 * kDeg, 1.2);
    const sim::Scan scan = sim::hokuyo_sweep(caster, T_W_E, sim::HokuyoParams{}, 3, 2);
    Pose T_W_O = Pose::Identity();
    T_W_O.translation() = world.center;
    const PointCloud raw(scan.points_W());
    const PointCloud cropped = perception::crop_box(raw, T_W_O, Eigen::Vector3d::Constant(0.3));
    const Points origin = T_W_E.translation().transpose();
    const PreparedScan a = prepare_scan(cropped, origin);
    EXPECT_EQ(a.input, cropped.size());
    EXPECT_LE(a.after_voxel, a.input);
    EXPECT_EQ(a.cloud.size(), a.after_voxel - a.outliers_removed - a.normals_dropped);
    ASSERT_TRUE(a.cloud.has_normals());
    EXPECT_NO_THROW(a.cloud.validate("prepared", true));
    for (Eigen::Index i = 0; i < a.cloud.points.rows(); ++i) {
        const Eigen::Vector3d to_sensor = origin.row(0).transpose() - a.cloud.points.row(i).transpose();
        EXPECT_GE(a.cloud.normals.row(i).dot(to_sensor), 0.0);
    }
    // The prepared points are (up to voxel-boundary effects) one per 4 mm voxel.
    const PointCloud again = perception::voxel_downsample(PointCloud(a.cloud.points), 0.004);
    EXPECT_GE(static_cast<double>(again.size()), 0.95 * static_cast<double>(a.cloud.size()));
    // Per-point viewpoints (all the same here) give the same cloud.
    Points per_point(cropped.points.rows(), 3);
    per_point.rowwise() = origin.row(0);
    const PreparedScan b = prepare_scan(cropped, per_point);
    ASSERT_EQ(b.cloud.size(), a.cloud.size());
    EXPECT_TRUE(b.cloud.normals.isApprox(a.cloud.normals));
    // Bad input.
    EXPECT_THROW(prepare_scan(PointCloud(), origin), InvalidInput);
    EXPECT_THROW(prepare_scan(cropped, Points(2, 3)), InvalidInput);
    Points nan_origin = origin;
    nan_origin(0, 0) = std::nan("");
    EXPECT_THROW(prepare_scan(cropped, nan_origin), InvalidInput);
    PrepareParams bad;
    bad.voxel_leaf = 0.0;
    EXPECT_THROW(prepare_scan(cropped, origin, bad), InvalidInput);
    bad = PrepareParams{};
    bad.outlier_k = 0;
    EXPECT_THROW(prepare_scan(cropped, origin, bad), InvalidInput);
    bad = PrepareParams{};
    bad.normals_k = 2;
    EXPECT_THROW(prepare_scan(cropped, origin, bad), InvalidInput);
}

TEST(MergeIntoModel, UnionDownsampledAtTheMergeLeaf) {
    const PointCloud a = box_surface(Eigen::Vector3d(0.1, 0.1, 0.1), 100000.0, 8);
    const PointCloud b = box_surface(Eigen::Vector3d(0.1, 0.1, 0.1), 100000.0, 9).transformed(
        offset_about(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.0, Eigen::Vector3d(0.05, 0, 0)));
    const PointCloud first = merge_into_model(PointCloud(), a);
    EXPECT_EQ(first.size(), perception::voxel_downsample(a, 0.0065).size());
    const PointCloud model = merge_into_model(first, b);
    ASSERT_TRUE(model.has_normals());
    EXPECT_LT(model.size(), first.size() + b.size());
    EXPECT_GT(model.size(), first.size());
    // Every input point has a model point within a voxel diagonal.
    const Eigen::RowVector3d lo = model.points.colwise().minCoeff(), hi = model.points.colwise().maxCoeff();
    EXPECT_LE(lo.x(), 0.0065);
    EXPECT_GE(hi.x(), 0.15 - 0.0065);
    // Merging twice at the same leaf does not grow the model.
    EXPECT_LE(merge_into_model(model, model).size(), model.size() + model.size() / 20);
    // Bad input.
    EXPECT_THROW(merge_into_model(a, PointCloud()), InvalidInput);
    EXPECT_THROW(merge_into_model(a, PointCloud(b.points)), InvalidInput);
    EXPECT_THROW(merge_into_model(PointCloud(a.points), b), InvalidInput);
    EXPECT_THROW(merge_into_model(a, b, 0.0), InvalidInput);
    EXPECT_NO_THROW(merge_into_model(PointCloud(a.points), PointCloud(b.points)));
}
