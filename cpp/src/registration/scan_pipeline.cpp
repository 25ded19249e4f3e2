#include "taskgrasp/registration/scan_pipeline.hpp"

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/perception/filters.hpp"
#include "taskgrasp/perception/nearest_neighbors.hpp"
#include "taskgrasp/perception/normals.hpp"

namespace taskgrasp::registration {

PreparedScan prepare_scan(const PointCloud& scan, const Points& viewpoints, const PrepareParams& params) {
    scan.validate("prepare_scan");
    if (viewpoints.rows() != 1 && viewpoints.rows() != scan.points.rows()) {
        throw InvalidInput("prepare_scan: " + std::to_string(viewpoints.rows()) + " viewpoints for " +
                           std::to_string(scan.size()) + " points; give one viewpoint or one per point");
    }
    require_finite(viewpoints, "prepare_scan viewpoints");
    PreparedScan out;
    out.input = scan.size();
    // Input normals (if any) are replaced by the ones estimated below.
    const PointCloud voxels = perception::voxel_downsample(PointCloud(scan.points), params.voxel_leaf);
    out.after_voxel = voxels.size();
    Points voxel_viewpoints = viewpoints;
    if (viewpoints.rows() > 1) {
        // Each voxel centroid takes the viewpoint of the input point nearest to it.
        const perception::NearestNeighbors nn(scan.points);
        voxel_viewpoints.resize(voxels.points.rows(), 3);
        for (Eigen::Index i = 0; i < voxels.points.rows(); ++i) {
            voxel_viewpoints.row(i) = viewpoints.row(nn.nearest(voxels.points.row(i).transpose()));
        }
    }
    const auto inliers =
        perception::remove_statistical_outliers(voxels, params.outlier_k, params.outlier_std);
    out.outliers_removed = inliers.removed;
    Points kept_viewpoints = voxel_viewpoints;
    if (voxel_viewpoints.rows() > 1) {
        kept_viewpoints.resize(static_cast<Eigen::Index>(inliers.kept_indices.size()), 3);
        for (std::size_t k = 0; k < inliers.kept_indices.size(); ++k) {
            kept_viewpoints.row(static_cast<Eigen::Index>(k)) = voxel_viewpoints.row(inliers.kept_indices[k]);
        }
    }
    auto normals = perception::estimate_normals(inliers.kept, kept_viewpoints, params.normals_k,
                                                params.threads);
    out.normals_dropped = normals.dropped;
    out.cloud = std::move(normals.cloud);
    return out;
}

PointCloud merge_into_model(const PointCloud& model, const PointCloud& registered_scan, double leaf_m) {
    model.validate("merge_into_model model", false, /*allow_empty=*/true);
    registered_scan.validate("merge_into_model scan");
    if (!model.empty() && model.has_normals() != registered_scan.has_normals()) {
        throw InvalidInput(std::string("merge_into_model: the ") +
                           (model.has_normals() ? "model has normals but the scan has none"
                                                : "scan has normals but the model has none") +
                           "; both or neither must have normals");
    }
    PointCloud merged;
    merged.points.resize(model.points.rows() + registered_scan.points.rows(), 3);
    merged.points << model.points, registered_scan.points;
    if (registered_scan.has_normals()) {
        merged.normals.resize(merged.points.rows(), 3);
        merged.normals << model.normals, registered_scan.normals;
    }
    return perception::voxel_downsample(merged, leaf_m);
}

}  // namespace taskgrasp::registration
