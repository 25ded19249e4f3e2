// Exact nearest-neighbour indices of the registration (internal header): nanoflann k-d trees
// over a flat row-major array of D-dimensional features (stored as float) (D = 3: xyz, D = 6: xyz plus
// scale * normal, the GICP_6P feature). nanoflann (Debian libnanoflann-dev, header-only) was
// chosen over PCL's KdTreeFLANN because the latter converts every query through a
// PointRepresentation into a float array and goes through FLANN's generic interface: on the
// ~10k-point bench pairs nanoflann's queries were about 3x faster (docs/registration.md).
// Queries are const and allocation-free, so OpenMP threads share one index.
#pragma once

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <vector>

namespace taskgrasp::registration::detail {

inline constexpr std::size_t kLeafSize = 16;  // points per k-d tree leaf (measured: 10 - 32)

template <int D>
class NnIndex {
   public:
    /// `features`: n rows of D values, row-major; copied.
    explicit NnIndex(const std::vector<double>& features)
        : data_{std::vector<float>(features.begin(), features.end())},
          tree_(std::make_unique<Tree>(D, data_, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize))) {
        tree_->buildIndex();
    }
    NnIndex(const NnIndex&) = delete;
    NnIndex& operator=(const NnIndex&) = delete;

    std::size_t size() const { return data_.n(); }
    /// Feature i (as stored: float, which halves the memory the searches stream through).
    const float* feature(std::size_t i) const { return data_.values.data() + D * i; }

    /// The two nearest features to `query` within squared distance `max_d2` (exact; the bound
    /// prunes the search): the nearest's index (-1 if none) and squared distance, and the
    /// second's squared distance (`max_d2` when there is at most one). Used for the exact
    /// re-use test of the correspondence search (gicp.cpp).
    int nearest_two(const double* query, double max_d2, double& d2_first, double& d2_second) const {
        NearestTwo r;
        r.d[0] = r.d[1] = static_cast<float>(std::min(max_d2, 1e30));
        float qf[D];
        for (int k = 0; k < D; ++k) qf[k] = static_cast<float>(query[k]);
        tree_->findNeighbors(r, qf, nanoflann::SearchParams(0, 0.0f, false));
        d2_first = r.d[0];
        d2_second = r.d[1];
        return r.index;
    }

    template <class A, class B>
    static double squared_distance(const A* a, const B* b) {
        double d2 = 0.0;
        for (int k = 0; k < D; ++k) {
            const double d = static_cast<double>(a[k]) - static_cast<double>(b[k]);
            d2 += d * d;
        }
        return d2;
    }

    /// The k nearest features (k <= size()), ascending; fills `idx` and `d2` (size k).
    void knn(const float* query, std::size_t k, std::vector<std::size_t>& idx,
             std::vector<float>& d2) const {
        idx.resize(k);
        d2.resize(k);
        nanoflann::KNNResultSet<float, std::size_t> rs(k);
        rs.init(idx.data(), d2.data());
        tree_->findNeighbors(rs, query, nanoflann::SearchParams(0, 0.0f, true));
    }

   private:
    struct Data {
        std::vector<float> values;
        std::size_t n() const { return values.size() / D; }
        std::size_t kdtree_get_point_count() const { return n(); }
        float kdtree_get_pt(std::size_t i, std::size_t dim) const { return values[D * i + dim]; }
        template <class Box>
        bool kdtree_get_bbox(Box&) const {
            return false;
        }
    };
    /// Two-nearest result set whose initial worst distance is the bound: nanoflann prunes
    /// every cell farther than the current second best.
    struct NearestTwo {
        float d[2] = {0.0f, 0.0f};
        int index = -1;
        bool full() const { return true; }
        float worstDist() const { return d[1]; }
        bool addPoint(float dist, std::size_t i) {
            // nanoflann visits the leaves in a fixed order, so ties resolve the same way on
            // every run and thread.
            if (dist < d[0] || index < 0) {
                if (index >= 0) d[1] = d[0];
                d[0] = dist;
                index = static_cast<int>(i);
            } else if (dist < d[1]) {
                d[1] = dist;
            }
            return true;
        }
    };
    using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Data>,
                                                     Data, D, std::size_t>;
    Data data_;
    std::unique_ptr<Tree> tree_;  // refers to data_: the index is neither copied nor moved
};

}  // namespace taskgrasp::registration::detail
