// Embree 3 finds which triangle a ray hits first (in float); the distance is then recomputed
// in double against that triangle's plane, so analytic surfaces are reproduced to ~1e-12 m
// instead of float's ~1e-7 relative error.
#include "taskgrasp/sim/raycaster.hpp"

#include <embree3/rtcore.h>
#include <omp.h>

#include <cmath>
#include <limits>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/core/threads.hpp"

namespace taskgrasp::sim {

struct RayCaster::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<TriangleMesh> meshes_W;  // one per Embree geometry, double precision
    std::vector<Points> normals_W;       // face normals per geometry
    std::vector<int> element_of_geometry;
    std::size_t triangles = 0;

    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }

    void check_device(const char* what) const {
        const RTCError err = rtcGetDeviceError(device);
        if (err != RTC_ERROR_NONE) {
            throw Error(std::string("Embree error ") + std::to_string(static_cast<int>(err)) +
                        " while " + what);
        }
    }
};

RayCaster::RayCaster(const Scene& scene) : impl_(std::make_unique<Impl>()) {
    impl_->device = rtcNewDevice(nullptr);
    if (!impl_->device) throw Error("Embree: could not create a device");
    impl_->scene = rtcNewScene(impl_->device);
    rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
    for (const auto& element : scene.elements()) {
        for (auto& part : element.parts_W()) {
            RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
            auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
                geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                part.num_vertices()));
            auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
                geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                part.num_triangles()));
            for (Eigen::Index v = 0; v < part.vertices.rows(); ++v) {
                for (int c = 0; c < 3; ++c) vb[3 * v + c] = static_cast<float>(part.vertices(v, c));
            }
            for (Eigen::Index t = 0; t < part.triangles.rows(); ++t) {
                for (int c = 0; c < 3; ++c) ib[3 * t + c] = static_cast<unsigned>(part.triangles(t, c));
            }
            rtcCommitGeometry(geom);
            const unsigned geom_id = rtcAttachGeometry(impl_->scene, geom);
            rtcReleaseGeometry(geom);
            if (geom_id != impl_->meshes_W.size()) throw Error("Embree: unexpected geometry id");
            impl_->triangles += part.num_triangles();
            impl_->normals_W.push_back(part.face_normals());
            impl_->meshes_W.push_back(std::move(part));
            impl_->element_of_geometry.push_back(element.id);
        }
    }
    rtcCommitScene(impl_->scene);
    impl_->check_device("building the scene");
}

RayCaster::~RayCaster() = default;
RayCaster::RayCaster(RayCaster&&) noexcept = default;
RayCaster& RayCaster::operator=(RayCaster&&) noexcept = default;

std::size_t RayCaster::num_triangles() const { return impl_->triangles; }

RayHits RayCaster::cast(const Points& origins, const Points& directions, double t_min,
                        double t_max, int threads) const {
    if (origins.rows() != directions.rows()) {
        throw InvalidInput("RayCaster::cast: " + std::to_string(origins.rows()) + " origins but " +
                           std::to_string(directions.rows()) + " directions; one each per ray");
    }
    require_finite(origins, "ray origins");
    require_finite(directions, "ray directions");
    if (!(t_min >= 0.0) || !(t_max > t_min) || std::isnan(t_max)) {
        throw InvalidInput("RayCaster::cast: need 0 <= t_min < t_max (m); got t_min = " +
                           std::to_string(t_min) + ", t_max = " + std::to_string(t_max));
    }
    const Eigen::Index n = origins.rows();
    for (Eigen::Index i = 0; i < n; ++i) {
        if (directions.row(i).norm() < 1e-12) {
            throw InvalidInput("RayCaster::cast: direction " + std::to_string(i) +
                               " is zero; directions must be non-zero");
        }
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    RayHits out;
    out.distance.setConstant(n, std::numeric_limits<double>::infinity());
    out.point.setConstant(n, 3, nan);
    out.normal.setConstant(n, 3, nan);
    out.element_id.setConstant(n, -1);
    const Impl& impl = *impl_;
    const float tfar = std::isinf(t_max) ? std::numeric_limits<float>::infinity()
                                         : static_cast<float>(t_max);
    std::size_t hits = 0;

#pragma omp parallel for schedule(static, 256) num_threads(resolve_threads(threads)) reduction(+ : hits)
    for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Vector3d o = origins.row(i).transpose();
        const Eigen::Vector3d d = directions.row(i).transpose().normalized();
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        RTCRayHit rh;
        rh.ray.org_x = static_cast<float>(o.x());
        rh.ray.org_y = static_cast<float>(o.y());
        rh.ray.org_z = static_cast<float>(o.z());
        rh.ray.dir_x = static_cast<float>(d.x());
        rh.ray.dir_y = static_cast<float>(d.y());
        rh.ray.dir_z = static_cast<float>(d.z());
        rh.ray.tnear = static_cast<float>(t_min);
        rh.ray.tfar = tfar;
        rh.ray.mask = 0xFFFFFFFFu;
        rh.ray.flags = 0;
        rh.ray.time = 0.0f;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(impl.scene, &context, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;

        const auto g = static_cast<std::size_t>(rh.hit.geomID);
        const auto tri = static_cast<Eigen::Index>(rh.hit.primID);
        const Eigen::Vector3d normal = impl.normals_W[g].row(tri).transpose();
        const Eigen::Vector3d v0 =
            impl.meshes_W[g].vertices.row(impl.meshes_W[g].triangles(tri, 0)).transpose();
        const double denom = normal.dot(d);
        double t = static_cast<double>(rh.ray.tfar);
        if (std::abs(denom) > 1e-12) t = normal.dot(v0 - o) / denom;  // double-precision refine
        if (t < t_min || t > t_max) continue;  // the refinement moved it across a range limit
        out.distance(i) = t;
        out.point.row(i) = (o + t * d).transpose();
        out.normal.row(i) = normal.transpose();
        out.element_id(i) = impl.element_of_geometry[g];
        ++hits;
    }
    out.hits = hits;
    return out;
}

}  // namespace taskgrasp::sim
