// Surface-normal histograms and the stage-1 shape match (thesis 4.6.1 - 4.6.3).
#pragma once

#include <optional>
#include <vector>

#include "taskgrasp/core/types.hpp"
#include "taskgrasp/grasp/grasp_type.hpp"
#include "taskgrasp/grasp/orientation_search.hpp"

namespace taskgrasp::grasp {

/// Counts of unit normals in (elevation, azimuth) bins of width `bin_rad`, which must divide pi
/// (pi/6, pi/12, pi/7, ...). Bins are centred on multiples of the bin width, so normals along
/// the axes and rotations by multiples of the width land in the middle of a bin rather than on
/// an edge where noise would split them. The polar angle theta = acos(n_z) in [0, pi] gives the
/// row; rows 0 and pi/bin_rad (theta within half a bin of a pole) are single cap bins: the
/// thesis's pole rule increments every azimuth bin of the polar row equally because a polar
/// normal has no azimuth, which makes azimuth irrelevant there; a cap bin says the same for the
/// normals near the pole as well, which floating-point normals always are rather than exactly
/// on it. The other rows have 2 pi / bin_rad azimuth bins, azimuth = atan2(n_y, n_x) in [0, 2pi).
class NormalHistogram {
   public:
    /// Throws InvalidInput unless bin_rad is in [pi/180, pi/2] and pi / bin_rad is an integer
    /// (within 1e-6), and tolerance_rad is in [0, bin_rad / 2).
    ///
    /// `tolerance_rad` > 0 makes `add` soft: a normal also counts in the neighbouring bins whose
    /// edge it lies within that angle of (in polar angle, and in azimuth). Hard bins put a normal
    /// just past an edge on one side only, so a surface whose normals sit 0.4 deg beyond an edge
    /// (the library cone's sides at 30 deg bins) would never match contacts on the other side.
    explicit NormalHistogram(double bin_rad, double tolerance_rad = 0.0);

    double bin_rad() const { return bin_rad_; }
    int rows() const { return rows_; }            ///< elevation rows including the two caps
    int azimuth_bins() const { return azimuth_; }  ///< bins of a non-cap row
    int size() const { return static_cast<int>(counts_.size()); }

    /// Index of the bin of a unit vector (not checked for unit length; it is normalised).
    int bin_of(const Eigen::Vector3d& n) const;
    /// Row (0 = north cap) and azimuth index (0 for caps) of a bin.
    int row_of(int bin) const;
    int azimuth_of(int bin) const;

    /// Counts `n` in its bin (and, with a tolerance, in the neighbours whose edge is near).
    void add(const Eigen::Vector3d& n, double weight = 1.0);
    /// Adds every row of `normals`; throws InvalidInput for non-finite or zero normals.
    void add_all(const Points& normals);
    double count(int bin) const { return counts_.at(bin); }

   private:
    int bin_at(int row, int az) const;
    double bin_rad_, tolerance_;
    int rows_, azimuth_;
    std::vector<double> counts_;
};

/// Stage-1 result of one orientation.
struct OrientationMatch {
    Orientation orientation;
    double rank = 0.0;  ///< sum over contacts of log H_o(bin of the contact's inverted normal)
};

/// The thesis rank H_r of one orientation: the contacts' pad normals are rotated by R_W_g and
/// inverted (the object's normal there faces the pad), each mapped to its bin of `object`;
/// the orientation matches when every bin holds at least as many object normals as contacts
/// map to it (and so at least one). Returns the rank sum of log H_o, or nullopt when it does
/// not match. (A match can rank 0 when each bin has exactly one normal; the match, not the rank
/// value, decides whether the orientation goes on.)
std::optional<double> rank_orientation(const NormalHistogram& object,
                                       const std::vector<ContactVector>& contacts,
                                       const Eigen::Matrix3d& R_W_g);

/// The orientations of `candidates` that match `type` on `object`, in input order.
std::vector<OrientationMatch> match_orientations(const NormalHistogram& object,
                                                 const GraspType& type,
                                                 const std::vector<Orientation>& candidates);

}  // namespace taskgrasp::grasp
