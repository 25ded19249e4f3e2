// GicpTarget: the target's k-d trees and plane covariances, built once per target.
#include "gicp_target.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/threads.hpp"

namespace taskgrasp::registration {
namespace detail {

std::vector<double> xyz_features(const PointCloud& c) {
    std::vector<double> f(3 * c.size());
    for (Eigen::Index i = 0; i < c.points.rows(); ++i) {
        for (int d = 0; d < 3; ++d) f[static_cast<std::size_t>(3 * i + d)] = c.points(i, d);
    }
    return f;
}

std::vector<double> six_d_features(const PointCloud& c, double scale) {
    std::vector<double> f(6 * c.size());
    for (Eigen::Index i = 0; i < c.points.rows(); ++i) {
        for (int d = 0; d < 3; ++d) {
            f[static_cast<std::size_t>(6 * i + d)] = c.points(i, d);
            f[static_cast<std::size_t>(6 * i + 3 + d)] = scale * c.normals(i, d);
        }
    }
    return f;
}

PlaneCovariances plane_covariances(const PointCloud& c, const NnIndex<3>& xyz, int k, double eps, int threads) {
    const int n = static_cast<int>(c.size());
    const auto kk = static_cast<std::size_t>(std::min(k, n));
    PlaneCovariances out;
    out.eps = eps;
    out.axes.resize(static_cast<std::size_t>(n));
#pragma omp parallel num_threads(threads)
    {
        std::vector<std::size_t> idx;
        std::vector<float> d2;
#pragma omp for schedule(static)
        for (int i = 0; i < n; ++i) {
            xyz.knn(xyz.feature(static_cast<std::size_t>(i)), kk, idx, d2);
            Eigen::Vector3d mean = Eigen::Vector3d::Zero();
            for (const auto j : idx) mean += c.points.row(static_cast<Eigen::Index>(j)).transpose();
            mean /= static_cast<double>(idx.size());
            Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
            for (const auto j : idx) {
                const Eigen::Vector3d d = c.points.row(static_cast<Eigen::Index>(j)).transpose() - mean;
                cov.noalias() += d * d.transpose();
            }
            // computeDirect: closed-form 3x3 eigen-decomposition, several times faster than the
            // iterative solver; the axes are what matters here, not the last digit.
            Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
            es.computeDirect(cov);  // ascending eigenvalues
            // U diag(eps, 1, 1) U^T = I - (1 - eps) u u^T with u the smallest axis.
            out.axes[static_cast<std::size_t>(i)] = es.eigenvectors().col(0).normalized();
        }
    }
    return out;
}

}  // namespace detail

GicpTarget::GicpTarget(const PointCloud& target, const GicpParams& params) {
    params.validate();
    target.validate("GicpTarget cloud");
    auto impl = std::make_shared<Impl>();
    impl->cloud = target;
    impl->covariance_k = params.covariance_k;
    impl->covariance_epsilon = params.covariance_epsilon;
    impl->normal_scale = params.normal_scale;
    impl->xyz = std::make_unique<detail::NnIndex<3>>(detail::xyz_features(target));
    if (target.has_normals()) {
        impl->six = std::make_unique<detail::NnIndex<6>>(detail::six_d_features(target, params.normal_scale));
    }
    impl->covariances = detail::plane_covariances(target, *impl->xyz, params.covariance_k,
                                                  params.covariance_epsilon, resolve_threads(params.threads));
    impl_ = std::move(impl);
}

const PointCloud& GicpTarget::cloud() const { return impl_->cloud; }
std::size_t GicpTarget::size() const { return impl_->cloud.size(); }
bool GicpTarget::has_normals() const { return impl_->cloud.has_normals(); }

void GicpTarget::check_compatible(const GicpParams& params) const {
    auto fail = [](const std::string& what) {
        throw InvalidInput("register_scans: the GicpTarget was built with " + what +
                           "; build a new target for these parameters");
    };
    if (params.covariance_k != impl_->covariance_k) {
        fail("covariance_k = " + std::to_string(impl_->covariance_k) + ", the parameters say " +
             std::to_string(params.covariance_k));
    }
    if (params.covariance_epsilon != impl_->covariance_epsilon) {
        fail("covariance_epsilon = " + std::to_string(impl_->covariance_epsilon) +
             ", the parameters say " + std::to_string(params.covariance_epsilon));
    }
    if (params.method == Method::kGicp6P) {
        if (!has_normals()) fail("a cloud without normals, and GICP_6P needs them");
        if (params.normal_scale != impl_->normal_scale) {
            fail("normal_scale = " + std::to_string(impl_->normal_scale) + ", the parameters say " +
                 std::to_string(params.normal_scale));
        }
    }
}

}  // namespace taskgrasp::registration
