#include "taskgrasp/grasp/grasp_planner.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <unordered_set>

#include "taskgrasp/core/error.hpp"
#include "grasp_quality.hpp"
#include "taskgrasp/core/threads.hpp"
#include "taskgrasp/grasp/correlation.hpp"
#include "taskgrasp/grasp/normal_histogram.hpp"
#include "taskgrasp/grasp/voxel_grid.hpp"
#include "taskgrasp/perception/filters.hpp"
#include "taskgrasp/perception/nearest_neighbors.hpp"

namespace taskgrasp::grasp {

namespace {

constexpr double kPi = 3.14159265358979323846;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

void validate_params(const PlannerParams& p) {
    if (!(p.resolution > 0.0 && p.resolution <= 1.0)) {
        throw InvalidInput("voxel resolution must be in (0, 1] m (thesis: 0.005 - 0.03)");
    }
    if (!(p.normal_threshold >= -1.0 && p.normal_threshold <= 1.0)) {
        throw InvalidInput("normal threshold n_th is a cosine and must be in [-1, 1]");
    }
    if (!(p.box_margin >= 0.0) || !std::isfinite(p.box_margin)) {
        throw InvalidInput("box margin must be a non-negative distance in m");
    }
    if (!p.box_center.allFinite() || !p.box_size.allFinite() || (p.box_size.array() < 0).any()) {
        throw InvalidInput("object box centre and size must be finite, size >= 0 (m)");
    }
    if (!p.box_size.isZero() && (p.box_size.array() <= 0).any()) {
        throw InvalidInput("object box size must be positive on every axis, or all zero for auto");
    }
    if (p.penalty >= 0) throw InvalidInput("constraint penalty must be negative (thesis: -255)");
    if (p.max_memory_bytes <= 0) throw InvalidInput("memory bound must be > 0 bytes");
    if (p.has_table) {
        if (!p.table_plane.allFinite() || std::abs(p.table_plane.head<3>().norm() - 1.0) > 1e-6) {
            throw InvalidInput("table plane must be finite with a unit normal (n_x, n_y, n_z, d)");
        }
        if (!(p.table_tolerance >= 0.0)) throw InvalidInput("table tolerance must be >= 0 m");
    }
}

std::string mib(double bytes) { return std::to_string(static_cast<long long>(bytes / 1048576.0)) + " MiB"; }

struct TypeWork {
    const GraspType* type;
    std::vector<OrientationMatch> matches;
    GripperBoxes boxes;
};

enum class Verdict { Ok, MissingContact, Normals, Table };

// Stage 2b: each contact touches the first surface voxel along its closing path; the nearest
// cloud point there must have a normal facing the pad within n_th.
// `nearest[v]` is the cloud point nearest the centre of surface voxel v (-1 elsewhere).
Verdict verify(const Eigen::Vector3i& x, const GripperKernel& kernel, const std::vector<ContactVector>& contacts,
               const Eigen::Matrix3d& R, const VoxelGrid& grid, const std::vector<int>& nearest,
               const PointCloud& ds, double n_th, Points& pts, Points& nrm, std::vector<int>& ids) {
    const int k = static_cast<int>(contacts.size());
    pts.resize(k, 3);
    nrm.resize(k, 3);
    ids.assign(k, -1);
    for (int c = 0; c < k; ++c) {
        bool touched = false;
        for (const auto& o : kernel.contact_paths[c]) {
            const Eigen::Vector3i y = x + o;
            if (!grid.contains(y) || grid.at(y) == 0) continue;
            const int i = nearest[static_cast<std::size_t>(grid.linear(y))];
            const Eigen::Vector3d n = ds.normals.row(i).transpose();
            if (n.dot(-(R * contacts[c].normal)) < n_th) return Verdict::Normals;
            pts.row(c) = ds.points.row(i);
            nrm.row(c) = n.transpose();
            ids[c] = i;
            touched = true;
            break;
        }
        if (!touched) return Verdict::MissingContact;
    }
    return Verdict::Ok;
}

// Greedy non-maximum suppression over one orientation's grasps (in voxel order): the best
// correlation first, each kept grasp removing the others in its 3 x 3 x 3 neighbourhood.
// Returns how many were removed; the survivors keep their voxel order.
std::size_t suppress_neighbours(const VoxelGrid& grid, const std::vector<std::int64_t>& voxels,
                                std::vector<Grasp>& grasps, std::vector<std::vector<int>>& ids) {
    const std::size_t n = grasps.size();
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return grasps[a].correlation > grasps[b].correlation; });
    std::unordered_set<std::int64_t> kept_voxels;
    std::vector<char> keep(n, 0);
    for (std::size_t i : order) {
        const Eigen::Vector3i x = grid.voxel_of_linear(voxels[i]);
        bool near = false;
        for (int dz = -1; dz <= 1 && !near; ++dz)
            for (int dy = -1; dy <= 1 && !near; ++dy)
                for (int dx = -1; dx <= 1 && !near; ++dx) {
                    const Eigen::Vector3i y = x + Eigen::Vector3i(dx, dy, dz);
                    near = grid.contains(y) && kept_voxels.count(grid.linear(y)) > 0;
                }
        if (near) continue;
        keep[i] = 1;
        kept_voxels.insert(voxels[i]);
    }
    std::vector<Grasp> g2;
    std::vector<std::vector<int>> i2;
    for (std::size_t i = 0; i < n; ++i) {
        if (!keep[i]) continue;
        g2.push_back(std::move(grasps[i]));
        i2.push_back(std::move(ids[i]));
    }
    const std::size_t removed = n - g2.size();
    grasps = std::move(g2);
    ids = std::move(i2);
    return removed;
}

}  // namespace

OrientationSearch default_search(double step) {
    return {angle_range(0.0, 2 * kPi, step), angle_range(-kPi / 2, kPi / 6, step),
            angle_range(0.0, 2 * kPi, step)};
}

namespace {

// For every box, how many other boxes overlap it: a sweep along x over the boxes sorted by
// min.x, so only pairs that overlap in x are tested (each once).
std::vector<int> overlap_counts(const std::vector<AlignedBox>& boxes) {
    const std::size_t n = boxes.size();
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return boxes[a].min.x() < boxes[b].min.x(); });
    std::vector<int> counts(n, 0);
    for (std::size_t a = 0; a < n; ++a) {
        const AlignedBox& bi = boxes[order[a]];
        for (std::size_t b = a + 1; b < n; ++b) {
            const AlignedBox& bj = boxes[order[b]];
            if (bj.min.x() > bi.max.x()) break;
            if (bi.overlaps(bj)) {
                ++counts[order[a]];
                ++counts[order[b]];
            }
        }
    }
    return counts;
}

}  // namespace

void count_overlaps(std::vector<Grasp>& grasps, int threads) {
    std::vector<AlignedBox> tips, wrists;
    for (const auto& g : grasps) {
        tips.push_back(g.tips_W);
        wrists.push_back(g.wrist_W);
    }
    std::vector<int> t, w;
#pragma omp parallel sections num_threads(std::min(2, resolve_threads(threads)))
    {
#pragma omp section
        t = overlap_counts(tips);
#pragma omp section
        w = overlap_counts(wrists);
    }
    for (std::size_t i = 0; i < grasps.size(); ++i) grasps[i].overlaps = t[i] + w[i];
}

PlanResult plan_grasps(const PointCloud& cloud_W, const GripperModel& gripper,
                       const std::vector<std::string>& type_names, const PlannerParams& params) {
    const auto t_start = Clock::now();
    cloud_W.validate("grasp planner cloud", /*require_normals=*/true);
    gripper.validate();
    validate_params(params);
    const int threads = resolve_threads(params.threads);
    const double res = params.resolution;

    std::vector<const GraspType*> types;
    if (type_names.empty()) {
        for (const auto& t : gripper.types) types.push_back(&t);
    } else {
        for (const auto& name : type_names) types.push_back(&gripper.type(name));
    }

    PlanResult result;
    PlanStats& st = result.stats;
    st.threads = threads;
    st.points = cloud_W.size();

    // Object box V_o.
    Eigen::Vector3d box_min, box_size;
    if (params.box_size.isZero()) {
        const Eigen::Vector3d lo = cloud_W.points.colwise().minCoeff().transpose();
        const Eigen::Vector3d hi = cloud_W.points.colwise().maxCoeff().transpose();
        box_min = lo.array() - params.box_margin;
        box_size = (hi - lo).array() + 2 * params.box_margin + 1e-9;
    } else {
        box_min = params.box_center - params.box_size / 2;
        box_size = params.box_size;
    }
    const std::int64_t max_voxels = std::max<std::int64_t>(1, params.max_memory_bytes / 4);
    const Eigen::Vector3i dims = grid_dims(box_size, res, max_voxels);
    double radius = 0.0;
    for (const auto* t : types) radius = std::max(radius, model_radius(*t));
    const int e = static_cast<int>(std::ceil(radius / res)) + 1;
    const Eigen::Vector3i extent(e, e, e);

    // Points inside V_o, downsampled at V_res for the histogram and the contact look-ups.
    std::vector<int> inside;
    for (Eigen::Index i = 0; i < cloud_W.points.rows(); ++i) {
        const Eigen::Vector3d rel = cloud_W.points.row(i).transpose() - box_min;
        if ((rel.array() >= 0).all() && (rel.array() < (dims.cast<double>() * res).array()).all()) {
            inside.push_back(static_cast<int>(i));
        }
    }
    st.points_outside_box = cloud_W.size() - inside.size();
    if (inside.empty()) throw InvalidInput("no point of the cloud lies inside the object box");
    const PointCloud in_box = cloud_W.select(inside);

    // Backend and memory.
    const auto t_hist = Clock::now();
    VoxelGrid grid(box_min, dims, res);
    grid.mark_points(in_box.points);
    for (int v : grid.values()) st.surface_voxels += v != 0 ? 1 : 0;
    st.grid_dims = dims;
    st.grid_min = box_min;
    const PointCloud ds = perception::voxel_downsample(in_box, res);
    st.histogram_normals = ds.size();
    NormalHistogram histogram(params.bin_rad, params.bin_tolerance);
    histogram.add_all(ds.normals);
    const OrientationSearch search =
        params.search.roll.empty() || params.search.pitch.empty() || params.search.yaw.empty()
            ? default_search(params.bin_rad)
            : params.search;
    const auto orientations = distinct_orientations(search, &st.duplicate_orientations);
    st.orientations_searched = orientations.size();
    std::vector<TypeWork> work;
    double positive_voxels = 0;
    for (const auto* t : types) {
        work.push_back({t, match_orientations(histogram, *t, orientations), gripper_boxes(*t, res)});
        const auto k0 = make_kernel(*t, Eigen::Matrix3d::Identity(), res, params.penalty);
        positive_voxels = std::max(positive_voxels, double(k0.positive_count));
    }
    st.histogram_s = seconds_since(t_hist);

    const Eigen::Vector3i padded = FftCorrelator::padded_dims_for(dims, extent);
    const double n_fft = double(padded.x()) * padded.y() * padded.z();
    Backend backend = params.backend == BackendChoice::Fft ? Backend::Fft : Backend::Sparse;
    if (params.backend == BackendChoice::Auto) {
        // Estimated time per correlation: the FFT backend's two transforms of the padded grid,
        // ~0.74 ns x N log2 N; the sparse backend's scatter of every contact voxel over every
        // surface voxel plus its penalty checks, ~12 ns x S x P (both measured on the tin can +
        // drill model, docs/grasp_benchmarks.md). Surface grids make the sparse one faster at
        // every resolution measured; the FFT wins on dense (volume-filled) object grids.
        const double fft_ops = 0.74 * n_fft * std::log2(n_fft);
        const double sparse_ops = 12.0 * double(st.surface_voxels) * positive_voxels;
        backend = sparse_ops < fft_ops ? Backend::Sparse : Backend::Fft;
    }
    st.backend = backend_name(backend);
    // V_o and stage 2b's voxel -> nearest point table (4 bytes a voxel each), plus the backend's
    // buffers: the object spectrum and per-thread FFT buffers, or the padded copy and per-thread
    // accumulators.
    const double grid_bytes = 8.0 * double(grid.voxel_count());
    const double needed = backend == Backend::Fft
                              ? grid_bytes + 8.0 * n_fft + threads * double(FftCorrelator::bytes_per_call(padded))
                              : grid_bytes + double(SparseCorrelator::bytes_for(dims, extent)) +
                                    threads * 4.0 * double(grid.voxel_count());
    if (needed > double(params.max_memory_bytes)) {
        throw ResourceLimit("grasp planning at " + std::to_string(res) + " m voxels needs about " + mib(needed) +
                            " for its grids, more than the bound of " + mib(double(params.max_memory_bytes)) +
                            " (raise grasp.max_memory_mib or use a coarser voxel size)");
    }
    std::unique_ptr<Correlator> correlator;
    if (backend == Backend::Fft) {
        auto fft = std::make_unique<FftCorrelator>(grid, extent);
        st.fft_dims = fft->padded_dims();
        correlator = std::move(fft);
    } else {
        correlator = std::make_unique<SparseCorrelator>(grid, extent);
    }
    const perception::NearestNeighbors nn(ds.points);
    // Stage 2b looks up the cloud point at a surface voxel many times: once per voxel here.
    std::vector<int> nearest(static_cast<std::size_t>(grid.voxel_count()), -1);
    for (std::size_t i = 0; i < nearest.size(); ++i) {
        if (grid.values()[i] != 0) nearest[i] = nn.nearest(grid.center_of(grid.voxel_of_linear(std::int64_t(i))));
    }

    // Stages 2a and 2b, orientations in parallel; results kept in orientation order.
    const auto t_corr = Clock::now();
    double corr_thread_s = 0, verify_thread_s = 0;
    std::vector<std::vector<int>> finger_ids;  // per grasp: its finger contacts in `ds`
    for (auto& w : work) {
        const GraspType& type = *w.type;
        TypeStats ts;
        ts.type = type.name;
        ts.orientations_kept = w.matches.size();
        const auto contacts = type.contacts();
        const int needed_value = type.contact_count();
        std::vector<std::vector<Grasp>> per_match(w.matches.size());
        std::vector<std::vector<std::vector<int>>> per_match_ids(w.matches.size());
        std::vector<std::array<std::size_t, 5>> counts(w.matches.size(), {0, 0, 0, 0, 0});
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) reduction(+ : corr_thread_s, verify_thread_s)
        for (std::size_t m = 0; m < w.matches.size(); ++m) {
            const auto t0 = Clock::now();
            const Eigen::Matrix3d R = w.matches[m].orientation.R_W_g;
            const GripperKernel kernel = make_kernel(type, R, res, params.penalty);
            const auto cands = correlator->candidates(kernel, needed_value, /*require_contacts=*/true);
            const auto t1 = Clock::now();
            counts[m][0] = cands.size();
            Points pts, nrm;
            std::vector<int> ids;
            std::vector<std::int64_t> voxels;  // of the grasps kept, for the suppression
            for (const auto& c : cands) {
                const Eigen::Vector3i x = grid.voxel_of_linear(c.voxel);
                const Verdict v = verify(x, kernel, contacts, R, grid, nearest, ds, params.normal_threshold, pts, nrm, ids);
                if (v == Verdict::MissingContact) {
                    ++counts[m][1];
                    continue;
                }
                if (v == Verdict::Normals) {
                    ++counts[m][2];
                    continue;
                }
                Grasp g;
                g.T_W_g.linear() = R;
                g.T_W_g.translation() = grid.center_of(x);
                if (params.has_table && passes_below_plane(w.boxes, g.T_W_g, params.table_plane, params.table_tolerance)) {
                    ++counts[m][3];
                    continue;
                }
                g.type = type.name;
                g.T_W_Gf = g.T_W_g * type.frame_offset;
                g.T_W_Gp = g.T_W_Gf;
                g.T_W_Gp.translation() -= type.approach_distance * (R * Eigen::Vector3d::UnitZ());
                g.correlation = c.value;
                g.rank = w.matches[m].rank;
                g.orientation = w.matches[m].orientation;
                g.contacts = pts;
                g.contact_normals = nrm;
                g.tips_W = world_box(w.boxes.tips, g.T_W_g);
                g.wrist_W = world_box(w.boxes.wrist, g.T_W_g);
                per_match[m].push_back(std::move(g));
                ids.resize(type.fingers.size());  // force closure uses the fingers only
                per_match_ids[m].push_back(ids);
                voxels.push_back(c.voxel);
            }
            if (params.suppress_neighbours) {
                counts[m][4] = suppress_neighbours(grid, voxels, per_match[m], per_match_ids[m]);
            }
            corr_thread_s += std::chrono::duration<double>(t1 - t0).count();
            verify_thread_s += seconds_since(t1);
        }
        for (std::size_t m = 0; m < per_match.size(); ++m) {
            ts.candidates += counts[m][0];
            ts.rejected_missing_contact += counts[m][1];
            ts.rejected_normals += counts[m][2];
            ts.rejected_table += counts[m][3];
            ts.suppressed += counts[m][4];
            ts.grasps += per_match[m].size();
            for (auto& g : per_match[m]) result.grasps.push_back(std::move(g));
            for (auto& ids : per_match_ids[m]) finger_ids.push_back(std::move(ids));
        }
        st.orientations_kept += ts.orientations_kept;
        st.correlations += ts.orientations_kept;
        st.types.push_back(ts);
    }
    // The loop's wall time split by the two stages' shares of thread time.
    const double loop_s = seconds_since(t_corr);
    const double thread_s = corr_thread_s + verify_thread_s;
    st.correlation_s = thread_s > 0 ? loop_s * corr_thread_s / thread_s : 0.0;
    st.verification_s = loop_s - st.correlation_s;

    // Force closure of the finger contacts (appendix A).
    const auto t_quality = Clock::now();
    if (params.evaluate_quality && !result.grasps.empty()) {
        const QualitySummary q = evaluate_grasp_quality(result.grasps, finger_ids, ds, nn, types, params, threads);
        st.quality_evaluations = q.evaluated;
        st.contact_sets = q.contact_sets;
    }
    st.quality_s = seconds_since(t_quality);

    const auto t_rank = Clock::now();
    count_overlaps(result.grasps, threads);
    st.ranking_s = seconds_since(t_rank);
    st.total_s = seconds_since(t_start);
    return result;
}

}  // namespace taskgrasp::grasp
