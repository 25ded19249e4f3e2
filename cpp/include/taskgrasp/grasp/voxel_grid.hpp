// Integer voxel grids of the stage-2 correlation (thesis 4.6.4): the object grid V_o and the
// rotated gripper grid V_g (as a sparse kernel of voxel offsets around the grasp centre).
#pragma once

#include <cstdint>
#include <vector>

#include "taskgrasp/core/types.hpp"
#include "taskgrasp/grasp/grasp_type.hpp"

namespace taskgrasp::grasp {

/// An axis-aligned box of W split into cubic voxels of edge `resolution` (m); voxel (i, j, k)
/// covers min + [i, i+1) * resolution on x, and so on. Values are integers, x fastest.
class VoxelGrid {
   public:
    /// Throws InvalidInput for a non-finite min, resolution <= 0 or a dimension < 1.
    VoxelGrid(const Eigen::Vector3d& min_W, const Eigen::Vector3i& dims, double resolution);

    const Eigen::Vector3d& min() const { return min_; }
    const Eigen::Vector3i& dims() const { return dims_; }
    double resolution() const { return res_; }
    std::int64_t voxel_count() const { return static_cast<std::int64_t>(values_.size()); }

    bool contains(const Eigen::Vector3i& v) const {
        return (v.array() >= 0).all() && (v.array() < dims_.array()).all();
    }
    std::int64_t linear(const Eigen::Vector3i& v) const {
        return v.x() + static_cast<std::int64_t>(dims_.x()) * (v.y() + static_cast<std::int64_t>(dims_.y()) * v.z());
    }
    Eigen::Vector3i voxel_of_linear(std::int64_t i) const;
    /// Voxel containing a point of W (may be outside the grid).
    Eigen::Vector3i voxel_of(const Eigen::Vector3d& p_W) const;
    Eigen::Vector3d center_of(const Eigen::Vector3i& v) const;

    int at(const Eigen::Vector3i& v) const { return values_[linear(v)]; }
    int& at(const Eigen::Vector3i& v) { return values_[linear(v)]; }
    const std::vector<int>& values() const { return values_; }
    std::vector<int>& values() { return values_; }

    /// Sets to 1 every voxel that holds a point; returns how many points fell outside.
    std::size_t mark_points(const Points& points_W);

   private:
    Eigen::Vector3d min_;
    Eigen::Vector3i dims_;
    double res_;
    std::vector<int> values_;
};

/// Number of voxels of a box of `size` (m) at `resolution`, rounded up per axis; throws
/// ResourceLimit when the count exceeds `max_voxels`.
Eigen::Vector3i grid_dims(const Eigen::Vector3d& size, double resolution, std::int64_t max_voxels);

/// One non-zero voxel of a gripper kernel: its offset from the grasp-centre voxel and value.
struct KernelVoxel {
    Eigen::Vector3i offset;
    int value;
};

/// `length` negative voxels of one value in a row along x, starting at `offset`.
struct KernelRun {
    Eigen::Vector3i offset;
    int length;
    int value;
};

/// The negative voxels of `voxels` merged into runs along x, the runs nearest the grasp centre
/// first (the sparse backend sums a run with one prefix-sum difference instead of voxel by voxel).
std::vector<KernelRun> negative_runs(const std::vector<KernelVoxel>& voxels);

/// The gripper grid V_g of one grasp type at one orientation: voxel offsets (in voxels of W's
/// axes) from the voxel of the grasp centre. Positive voxels are the contact vectors (value 1),
/// negative ones the spacing segments and constraint boxes (value `penalty`). Where samples share
/// a voxel, constraint boxes win over contacts and contacts over spacing segments.
struct GripperKernel {
    /// Unique offsets: the positives, then the negatives run by run.
    std::vector<KernelVoxel> voxels;
    /// Per contact (fingers, then palm), its positive voxels in the order the contact closes.
    std::vector<std::vector<Eigen::Vector3i>> contact_paths;
    /// The negatives of `voxels` as runs (negative_runs); may be left empty by hand-made kernels.
    std::vector<KernelRun> runs;
    Eigen::Vector3i extent = Eigen::Vector3i::Zero();  ///< max |offset| on each axis
    int positive_count = 0, negative_count = 0;
};

/// Rasterises `type` rotated by R_W_g at `resolution` (m): the contact and spacing segments are
/// sampled at the midpoints of pieces of at most resolution/4 (never at their ends, which may sit
/// on voxel boundaries) and each sample marks the voxel that contains it (thesis: the
/// model is a point cloud put into V_g); a constraint box marks every voxel whose centre lies in
/// the box grown by half a voxel along the box's axes.
/// Throws InvalidInput for resolution <= 0 or penalty >= 0.
GripperKernel make_kernel(const GraspType& type, const Eigen::Matrix3d& R_W_g, double resolution,
                          int penalty = -255);

/// Largest distance (m) of any point of the model from the grasp centre: a bound on the
/// kernel's extent at every orientation.
double model_radius(const GraspType& type);

}  // namespace taskgrasp::grasp
