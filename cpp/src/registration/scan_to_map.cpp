// Base localisation against W's fixed structure (see scan_to_map.hpp). The only TU with PCL's
// ICP, normal estimation and voxel filter for it.
#include "taskgrasp/registration/scan_to_map.hpp"

#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation_point_to_plane.h>
#include <pcl/registration/warp_point_rigid_3d.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_set>
#include <vector>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/core/threads.hpp"

namespace taskgrasp::registration {

namespace {

using PointN = pcl::PointNormal;
using CloudN = pcl::PointCloud<PointN>;
using Boxes = Eigen::Matrix<double, Eigen::Dynamic, 6>;

void check_positive(double v, const char* name) {
    if (!(std::isfinite(v) && v > 0.0))
        throw InvalidInput(std::string("ScanToMapParams.") + name + " must be finite and > 0, got " +
                           std::to_string(v));
}

void check_unit(double v, const char* name) {
    if (!(std::isfinite(v) && v >= 0.0 && v <= 1.0))
        throw InvalidInput(std::string("ScanToMapParams.") + name + " must be in [0, 1], got " +
                           std::to_string(v));
}

bool excluded(const Eigen::Vector3d& p, const Boxes& boxes) {
    for (Eigen::Index i = 0; i < boxes.rows(); ++i) {
        if ((p.array() >= boxes.row(i).head<3>().transpose().array()).all() &&
            (p.array() <= boxes.row(i).tail<3>().transpose().array()).all())
            return true;
    }
    return false;
}

// The points in the height band and outside every box, shifted so that the believed base
// origin `c` (x, y) is the origin: yaw is then estimated about the base, and float is precise.
CloudN::Ptr select(const Points& P, const Eigen::Vector3d& c, const Boxes& boxes, const ScanToMapParams& p) {
    CloudN::Ptr out(new CloudN);
    out->reserve(static_cast<std::size_t>(P.rows()));
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
        const Eigen::Vector3d q = P.row(i).transpose();
        if (q.z() < p.min_height || q.z() > p.max_height || excluded(q, boxes)) continue;
        PointN pt;
        pt.x = static_cast<float>(q.x() - c.x());
        pt.y = static_cast<float>(q.y() - c.y());
        pt.z = static_cast<float>(q.z());
        pt.normal_x = pt.normal_y = pt.normal_z = 0.0f;
        out->push_back(pt);
    }
    return out;
}

// Olson-style correlative search: the map's horizontal footprint as a grid of the likelihood
// exp(-d^2 / 2 sigma^2) of its nearest point (d the distance), and every (yaw, x, y) of the
// window scored by the mean likelihood of the scan's columns. Returns (dx, dy, dyaw) and the
// score; ties go to the smaller correction (the odometry is the prior).
struct Coarse {
    Eigen::Vector3d delta = Eigen::Vector3d::Zero();
    double score = 0.0;
};

Coarse correlative_search(const CloudN& source, const CloudN& target, const ScanToMapParams& p) {
    const double cell = p.grid_cell;
    // Columns: scan points on a wall at several heights count once per source leaf of floor.
    std::vector<Eigen::Vector2d> src;
    {
        std::unordered_set<std::int64_t> seen;
        for (const auto& q : source.points) {
            const auto ix = static_cast<std::int64_t>(std::floor(q.x / p.source_leaf));
            const auto iy = static_cast<std::int64_t>(std::floor(q.y / p.source_leaf));
            if (seen.insert((ix << 32) ^ (iy & 0xffffffff)).second) src.emplace_back(q.x, q.y);
        }
    }
    Eigen::Vector2d lo(std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
    Eigen::Vector2d hi = -lo;
    for (const auto& q : target.points) {
        lo = lo.cwiseMin(Eigen::Vector2d(q.x, q.y));
        hi = hi.cwiseMax(Eigen::Vector2d(q.x, q.y));
    }
    const double margin = 3.0 * p.sigma + cell;
    lo.array() -= margin;
    hi.array() += margin;
    const long nx = static_cast<long>(std::ceil((hi.x() - lo.x()) / cell)) + 1;
    const long ny = static_cast<long>(std::ceil((hi.y() - lo.y()) / cell)) + 1;
    if (nx * ny > 50'000'000L)
        throw ResourceLimit("localise_scan: the map's likelihood grid would exceed 5e7 cells; use a coarser "
                            "grid_cell or a smaller map");
    std::vector<float> L(static_cast<std::size_t>(nx * ny), 0.0f);
    const int r = static_cast<int>(std::ceil(3.0 * p.sigma / cell));
    const double inv2s2 = 1.0 / (2.0 * p.sigma * p.sigma);
    for (const auto& q : target.points) {
        const long cx = static_cast<long>(std::floor((q.x - lo.x()) / cell));
        const long cy = static_cast<long>(std::floor((q.y - lo.y()) / cell));
        for (long i = std::max(0L, cx - r); i <= std::min(nx - 1, cx + r); ++i) {
            for (long j = std::max(0L, cy - r); j <= std::min(ny - 1, cy + r); ++j) {
                const double dx = lo.x() + (i + 0.5) * cell - q.x, dy = lo.y() + (j + 0.5) * cell - q.y;
                float& v = L[static_cast<std::size_t>(i * ny + j)];
                v = std::max(v, static_cast<float>(std::exp(-(dx * dx + dy * dy) * inv2s2)));
            }
        }
    }
    const int n_off = static_cast<int>(std::floor(p.max_offset / cell + 1e-9));
    const int n_yaw = static_cast<int>(std::floor(p.max_yaw / p.yaw_step + 1e-9));
    const int side = 2 * n_off + 1;
    struct Best {
        double score = -1.0;
        long prior = std::numeric_limits<long>::max();
        int yaw = 0, i = 0, j = 0;
    };
    std::vector<Best> best(static_cast<std::size_t>(2 * n_yaw + 1));
    const int threads = resolve_threads(p.threads);
#pragma omp parallel for schedule(dynamic) num_threads(threads)
    for (int k = -n_yaw; k <= n_yaw; ++k) {
        const double a = k * p.yaw_step, ca = std::cos(a), sa = std::sin(a);
        std::vector<long> ci(src.size()), cj(src.size());
        for (std::size_t s = 0; s < src.size(); ++s) {
            const double x = ca * src[s].x() - sa * src[s].y(), y = sa * src[s].x() + ca * src[s].y();
            ci[s] = static_cast<long>(std::floor((x - lo.x()) / cell));
            cj[s] = static_cast<long>(std::floor((y - lo.y()) / cell));
        }
        Best b;
        std::vector<double> score(static_cast<std::size_t>(side * side), 0.0);
        for (std::size_t s = 0; s < src.size(); ++s) {
            for (int i = -n_off; i <= n_off; ++i) {
                const long x = ci[s] + i;
                if (x < 0 || x >= nx) continue;
                const float* row = &L[static_cast<std::size_t>(x * ny)];
                double* out = &score[static_cast<std::size_t>((i + n_off) * side)];
                for (int j = -n_off; j <= n_off; ++j) {
                    const long y = cj[s] + j;
                    if (y >= 0 && y < ny) out[j + n_off] += row[y];
                }
            }
        }
        for (int i = -n_off; i <= n_off; ++i) {
            for (int j = -n_off; j <= n_off; ++j) {
                const double v = score[static_cast<std::size_t>((i + n_off) * side + j + n_off)];
                const long prior = std::abs(i) + std::abs(j) + std::abs(k);
                if (v > b.score + 1e-9 || (std::abs(v - b.score) <= 1e-9 && prior < b.prior)) b = {v, prior, k, i, j};
            }
        }
        best[static_cast<std::size_t>(k + n_yaw)] = b;
    }
    Best b;
    for (const auto& c : best)
        if (c.score > b.score + 1e-9 || (std::abs(c.score - b.score) <= 1e-9 && c.prior < b.prior)) b = c;
    Coarse out;
    out.delta = Eigen::Vector3d(b.i * cell, b.j * cell, b.yaw * p.yaw_step);
    out.score = src.empty() ? 0.0 : b.score / static_cast<double>(src.size());
    return out;
}

Eigen::Matrix4f planar(const Eigen::Vector3d& d) {
    Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
    const float c = static_cast<float>(std::cos(d.z())), s = static_cast<float>(std::sin(d.z()));
    T(0, 0) = c;
    T(0, 1) = -s;
    T(1, 0) = s;
    T(1, 1) = c;
    T(0, 3) = static_cast<float>(d.x());
    T(1, 3) = static_cast<float>(d.y());
    return T;
}

// PCL's ICP, exposing the iterations it made.
class Icp : public pcl::IterativeClosestPoint<PointN, PointN> {
   public:
    int iterations() const { return nr_iterations_; }
};

}  // namespace

void ScanToMapParams::validate() const {
    check_positive(source_leaf, "source_leaf");
    check_positive(max_offset, "max_offset");
    check_positive(grid_cell, "grid_cell");
    check_positive(yaw_step, "yaw_step");
    check_positive(sigma, "sigma");
    check_positive(max_correspondence, "max_correspondence");
    check_positive(min_correspondence, "min_correspondence");
    check_positive(transformation_epsilon, "transformation_epsilon");
    check_positive(inlier_distance, "inlier_distance");
    check_unit(min_inlier_fraction, "min_inlier_fraction");
    check_unit(min_information, "min_information");
    if (!(std::isfinite(min_height) && std::isfinite(max_height) && min_height < max_height))
        throw InvalidInput("ScanToMapParams: min_height must be finite and below max_height");
    if (!(std::isfinite(max_yaw) && max_yaw >= 0.0 && max_yaw <= M_PI))
        throw InvalidInput("ScanToMapParams.max_yaw must be in [0, pi], got " + std::to_string(max_yaw));
    if (min_correspondence > max_correspondence)
        throw InvalidInput("ScanToMapParams.min_correspondence must not exceed max_correspondence");
    if (max_offset / grid_cell > 1000.0 || max_yaw / yaw_step > 1000.0)
        throw ResourceLimit("ScanToMapParams: more than 1000 search steps each side of the window; use "
                            "coarser steps");
    if (normals_k < 3) throw InvalidInput("ScanToMapParams.normals_k must be >= 3");
    if (max_iterations < 1 || max_iterations > 100000)
        throw InvalidInput("ScanToMapParams.max_iterations must be in [1, 100000]");
    if (min_points < 1) throw InvalidInput("ScanToMapParams.min_points must be >= 1");
    if (threads < 0) throw InvalidInput("ScanToMapParams.threads must be >= 0");
}

ScanToMapResult localise_scan(const Points& scan_W, const Points& map_W, const Pose& T_W_B, const Boxes& exclude,
                              const ScanToMapParams& params) {
    params.validate();
    if (scan_W.rows() == 0) throw InvalidInput("localise_scan: the scan is empty; give (N, 3) points, N >= 1");
    if (map_W.rows() == 0) throw InvalidInput("localise_scan: the map is empty; give (M, 3) points, M >= 1");
    require_finite(scan_W, "localise_scan scan");
    require_finite(map_W, "localise_scan map");
    pose_from_matrix(T_W_B.matrix(), "localise_scan T_W_B");
    if (!exclude.allFinite()) throw InvalidInput("localise_scan: exclusion boxes must be finite");
    for (Eigen::Index i = 0; i < exclude.rows(); ++i)
        if ((exclude.row(i).head<3>().array() > exclude.row(i).tail<3>().array()).any())
            throw InvalidInput("localise_scan: exclusion box " + std::to_string(i) + " has min > max");

    const Eigen::Vector3d c(T_W_B.translation().x(), T_W_B.translation().y(), 0.0);
    ScanToMapResult res;
    res.T_W_B = T_W_B;

    CloudN::Ptr raw = select(scan_W, c, exclude, params);
    CloudN::Ptr source(new CloudN);
    if (!raw->empty()) {
        pcl::VoxelGrid<PointN> grid;
        const auto leaf = static_cast<float>(params.source_leaf);
        grid.setLeafSize(leaf, leaf, leaf);
        grid.setInputCloud(raw);
        grid.filter(*source);
    }
    CloudN::Ptr target = select(map_W, c, exclude, params);
    res.source_points = static_cast<int>(source->size());
    res.target_points = static_cast<int>(target->size());
    if (res.source_points < params.min_points || res.target_points < std::max(params.min_points, params.normals_k + 1))
        return res;  // kTooFewPoints, the believed pose

    // Map normals (PCA of the k nearest leaf centres); a leaf without one cannot be a plane.
    {
        pcl::NormalEstimation<PointN, PointN> ne;
        pcl::search::KdTree<PointN>::Ptr tree(new pcl::search::KdTree<PointN>);
        ne.setSearchMethod(tree);
        ne.setKSearch(params.normals_k);
        ne.setInputCloud(target);
        CloudN normals;
        ne.compute(normals);
        CloudN::Ptr kept(new CloudN);
        for (std::size_t i = 0; i < target->size(); ++i) {
            if (!std::isfinite(normals[i].normal_x)) continue;
            PointN q = (*target)[i];
            q.normal_x = normals[i].normal_x;
            q.normal_y = normals[i].normal_y;
            q.normal_z = normals[i].normal_z;
            kept->push_back(q);
        }
        target = kept;
        res.target_points = static_cast<int>(target->size());
        if (res.target_points < params.min_points) return res;
    }

    Eigen::Vector3d start = Eigen::Vector3d::Zero();
    if (params.coarse) {
        const Coarse co = correlative_search(*source, *target, params);
        start = co.delta;
        res.coarse = co.delta;
        res.coarse_score = co.score;
    }

    // Point-to-plane ICP in x, y, yaw (WarpPointRigid3D), correspondence distance halved per
    // stage from max to min: the wide first stage pulls in, the tight last one ignores clutter.
    Eigen::Matrix4f T = planar(start);
    {
        using Estimation = pcl::registration::TransformationEstimationPointToPlane<PointN, PointN, float>;
        using Warp = pcl::registration::WarpPointRigid3D<PointN, PointN, float>;
        auto te = std::make_shared<Estimation>();
        te->setWarpFunction(std::make_shared<Warp>());
        Icp icp;
        icp.setTransformationEstimation(te);
        icp.setInputSource(source);
        icp.setInputTarget(target);
        icp.setMaximumIterations(params.max_iterations);
        icp.setTransformationEpsilon(params.transformation_epsilon);
        CloudN aligned;
        double d = params.max_correspondence;
        while (true) {
            icp.setMaxCorrespondenceDistance(d);
            icp.align(aligned, T);
            T = icp.getFinalTransformation();
            res.iterations += icp.iterations();
            if (d <= params.min_correspondence) break;
            d = std::max(0.5 * d, params.min_correspondence);
        }
    }

    // Inliers and the information matrix of the final problem, in (x, y, yaw * 1 m).
    pcl::KdTreeFLANN<PointN> kd;
    kd.setInputCloud(target);
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    double sq = 0.0;
    std::vector<int> idx(1);
    std::vector<float> d2(1);
    const double gate2 = params.min_correspondence * params.min_correspondence;
    for (const auto& s : source->points) {
        PointN q;
        const Eigen::Vector4f v = T * Eigen::Vector4f(s.x, s.y, s.z, 1.0f);
        q.x = v.x();
        q.y = v.y();
        q.z = v.z();
        if (kd.nearestKSearch(q, 1, idx, d2) < 1 || d2[0] > gate2) continue;
        const PointN& t = (*target)[static_cast<std::size_t>(idx[0])];
        const Eigen::Vector3d n(t.normal_x, t.normal_y, t.normal_z);
        const Eigen::Vector3d p(q.x, q.y, q.z);
        const double r = n.dot(p - Eigen::Vector3d(t.x, t.y, t.z));
        if (std::abs(r) > params.inlier_distance) continue;
        const Eigen::Vector3d J(n.x(), n.y(), p.x() * n.y() - p.y() * n.x());
        H += J * J.transpose();
        sq += r * r;
        ++res.inliers;
    }
    res.inlier_fraction = static_cast<double>(res.inliers) / static_cast<double>(res.source_points);
    if (res.inliers > 0) {
        res.rmse = std::sqrt(sq / res.inliers);
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(H / res.inliers);
        res.information = eig.eigenvalues();
        res.weakest = eig.eigenvectors().col(0);
    }

    // Back to W: C = translate(t) * rotate_z(yaw) about the base origin c, with the yaw read
    // from the float rotation (so that the result is rigid to double precision).
    const Eigen::Matrix4d Td = T.cast<double>();
    const double yaw = std::atan2(Td(1, 0), Td(0, 0));
    const Eigen::Isometry3d Cw = Eigen::Translation3d(c + Eigen::Vector3d(Td(0, 3), Td(1, 3), 0.0)) *
                                 Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(-c);
    res.correction = Cw;
    res.delta = Eigen::Vector3d(Td(0, 3), Td(1, 3), yaw);
    res.T_W_B = Cw * T_W_B;

    if (res.inliers < params.min_points)
        res.status = LocalisationStatus::kTooFewPoints;
    else if (res.information(0) < params.min_information)
        res.status = LocalisationStatus::kDegenerate;
    else if (res.inlier_fraction < params.min_inlier_fraction)
        res.status = LocalisationStatus::kPoorFit;
    else if (res.delta.head<2>().norm() > params.max_offset + params.min_correspondence ||
             std::abs(yaw) > params.max_yaw + params.yaw_step)
        res.status = LocalisationStatus::kOutsideWindow;
    else
        res.status = LocalisationStatus::kTrusted;
    if (!res.trusted()) res.T_W_B = T_W_B;  // an untrusted estimate is reported in delta only
    return res;
}

}  // namespace taskgrasp::registration
