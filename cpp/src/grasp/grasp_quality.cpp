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
    std::vector<char> closure(unique_sets.size(), 0);
    const double patch = params.force_closure.patch_radius;
    // The contacts of set u as the force-closure functions take them: points, patch normals
    // (the mean cloud normal within the patch radius), the touched object's centroid and reach.
    struct Contacts {
        Points pts, nrm;
        int cluster;
    };
    const auto contacts_of_set = [&](int u) {
        const auto& ids = *unique_sets[u];
        const int k = static_cast<int>(ids.size());
        Contacts c{Points(k, 3), Points(k, 3), 0};
        std::map<int, int> votes;
        for (int i = 0; i < k; ++i) {
            const Eigen::Vector3d p = ds.points.row(ids[i]).transpose();
            c.pts.row(i) = p.transpose();
            Eigen::Vector3d n = Eigen::Vector3d::Zero();
            if (patch > 0) {
                for (int j : nn.within(p, patch)) n += ds.normals.row(j).transpose();
            }
            if (n.norm() < 1e-9) n = ds.normals.row(ids[i]).transpose();
            c.nrm.row(i) = n.normalized().transpose();
            ++votes[labels[ids[i]]];
        }
        c.cluster = votes.begin()->first;
        for (const auto& [label, count] : votes) {
            if (count > votes.at(c.cluster)) c.cluster = label;
        }
        return c;
    };
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
    for (std::size_t oi = 0; oi < evaluated; ++oi) {
        const int u = order[oi];
        const Contacts c = contacts_of_set(u);
        done[u] = 1;
        closure[u] = in_force_closure(c.pts, c.nrm, com[c.cluster], std::max(reach[c.cluster], res),
                                      params.force_closure);
    }
    // Epsilon, the hull's, only for the best sets in closure: it orders nothing in the planner
    // and costs a hundred times the test.
    std::vector<int> ranked;
    for (std::size_t oi = 0; oi < evaluated && ranked.size() < params.epsilon_limit; ++oi) {
        if (closure[order[oi]]) ranked.push_back(order[oi]);
    }
    std::vector<double> epsilon(unique_sets.size(), 0.0);
    std::vector<char> has_epsilon(unique_sets.size(), 0);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (std::size_t r = 0; r < ranked.size(); ++r) {
        const int u = ranked[r];
        const Contacts c = contacts_of_set(u);
        // Within rounding of the boundary the hull may find the origin on it: epsilon 0.
        epsilon[u] = evaluate_force_closure(c.pts, c.nrm, com[c.cluster], std::max(reach[c.cluster], res),
                                            params.force_closure).epsilon;
        has_epsilon[u] = 1;
    }
    for (std::size_t gi = 0; gi < grasps.size(); ++gi) {
        const int u = set_of[gi];
        grasps[gi].quality_evaluated = done[u] != 0;
        grasps[gi].force_closure = closure[u] != 0;
        // Out of closure, epsilon is 0 by definition: known without the hull.
        grasps[gi].epsilon_evaluated = has_epsilon[u] != 0 || (done[u] != 0 && closure[u] == 0);
        grasps[gi].epsilon = epsilon[u];
    }
    return {evaluated, unique_sets.size()};
}

}  // namespace taskgrasp::grasp
