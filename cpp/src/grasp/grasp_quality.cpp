// Force closure and epsilon of planned grasps (appendix A), on their finger contacts.
#include "grasp_quality.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "taskgrasp/perception/clusters.hpp"

namespace taskgrasp::grasp {

QualitySummary evaluate_grasp_quality(std::vector<Grasp>& grasps, const std::vector<std::vector<int>>& finger_ids,
                                      const PointCloud& ds, const perception::NearestNeighbors& nn,
                                      const std::vector<const GraspType*>& types, const PlannerParams& params,
                                      int threads) {
    const double res = params.resolution;
    // Torques about the centroid of the object that is touched: the Euclidean cluster of the
    // downsampled cloud (voxel neighbours joined) that most of the contacts lie on.
    const auto labels = perception::euclidean_cluster_labels(ds, 1.5 * res * std::sqrt(3.0));
    const int n_clusters = 1 + *std::max_element(labels.begin(), labels.end());
    std::vector<Eigen::Vector3d> com(n_clusters, Eigen::Vector3d::Zero());
    std::vector<int> members(n_clusters, 0);
    for (std::size_t i = 0; i < labels.size(); ++i) {
        com[labels[i]] += ds.points.row(i).transpose();
        ++members[labels[i]];
    }
    for (int c = 0; c < n_clusters; ++c) com[c] /= members[c];
    std::vector<double> reach(n_clusters, 0.0);
    for (std::size_t i = 0; i < labels.size(); ++i) {
        reach[labels[i]] = std::max(reach[labels[i]], (ds.points.row(i).transpose() - com[labels[i]]).norm());
    }
    // Neighbouring candidates often touch the same cloud points; the test depends on those
    // points only, so each distinct set is evaluated once.
    std::map<std::vector<int>, int> unique_index;
    std::vector<const std::vector<int>*> unique_sets;
    std::vector<double> set_score;  // best correlation per contact among the set's grasps
    std::vector<int> set_of(grasps.size());
    std::map<std::string, double> contacts_of;
    for (const auto* t : types) contacts_of[t->name] = t->contact_count();
    for (std::size_t gi = 0; gi < grasps.size(); ++gi) {
        const auto [it, fresh] = unique_index.emplace(finger_ids[gi], static_cast<int>(unique_sets.size()));
        const Grasp& g = grasps[gi];
        const double score = double(g.correlation) / contacts_of.at(g.type);
        if (fresh) {
            unique_sets.push_back(&it->first);
            set_score.push_back(score);
        }
        set_of[gi] = it->second;
        set_score[it->second] = std::max(set_score[it->second], score);
    }
    std::vector<int> order(unique_sets.size());
    for (std::size_t u = 0; u < order.size(); ++u) order[u] = static_cast<int>(u);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return set_score[a] > set_score[b]; });
    const std::size_t evaluated = params.quality_limit == 0 ? order.size() : std::min(order.size(), params.quality_limit);
    std::vector<char> done(unique_sets.size(), 0);
    std::vector<GraspQuality> quality(unique_sets.size());
    const double patch = params.force_closure.patch_radius;
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads)
    for (std::size_t oi = 0; oi < evaluated; ++oi) {
        const int u = order[oi];
        done[u] = 1;
        const auto& ids = *unique_sets[u];
        const int k = static_cast<int>(ids.size());
        Points pts(k, 3), nrm(k, 3);
        std::map<int, int> votes;
        for (int c = 0; c < k; ++c) {
            const Eigen::Vector3d p = ds.points.row(ids[c]).transpose();
            pts.row(c) = p.transpose();
            Eigen::Vector3d n = Eigen::Vector3d::Zero();
            if (patch > 0) {
                for (int i : nn.within(p, patch)) n += ds.normals.row(i).transpose();
            }
            if (n.norm() < 1e-9) n = ds.normals.row(ids[c]).transpose();
            nrm.row(c) = n.normalized().transpose();
            ++votes[labels[ids[c]]];
        }
        int cluster = votes.begin()->first;
        for (const auto& [label, count] : votes) {
            if (count > votes.at(cluster)) cluster = label;
        }
        quality[u] = evaluate_force_closure(pts, nrm, com[cluster], std::max(reach[cluster], res),
                                            params.force_closure);
    }
    for (std::size_t gi = 0; gi < grasps.size(); ++gi) {
        const int u = set_of[gi];
        grasps[gi].quality_evaluated = done[u] != 0;
        grasps[gi].force_closure = quality[u].force_closure;
        grasps[gi].epsilon = quality[u].epsilon;
    }
    return {evaluated, unique_sets.size()};
}

}  // namespace taskgrasp::grasp
