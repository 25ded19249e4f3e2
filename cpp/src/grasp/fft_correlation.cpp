// FFT backend of the stage-2a correlation (FFTW, double precision, real-to-complex).
#include <fftw3.h>

#include <cmath>
#include <complex>
#include <mutex>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/grasp/correlation.hpp"

namespace taskgrasp::grasp {

namespace {

// FFTW's planner is not thread-safe; only fftw_execute* is.
std::mutex& planner_mutex() {
    static std::mutex m;
    return m;
}

// Smallest n' >= n whose only prime factors are 2, 3, 5, 7: FFTW is fastest on such sizes.
int smooth_size(int n) {
    for (int m = std::max(n, 1);; ++m) {
        int r = m;
        for (int p : {2, 3, 5, 7}) {
            while (r % p == 0) r /= p;
        }
        if (r == 1) return m;
    }
}

struct FftwBuffer {
    double* real = nullptr;
    fftw_complex* spectrum = nullptr;
    FftwBuffer(std::size_t n_real, std::size_t n_complex) {
        real = static_cast<double*>(fftw_malloc(sizeof(double) * n_real));
        spectrum = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * n_complex));
        if (!real || !spectrum) {
            fftw_free(real);
            fftw_free(spectrum);
            throw ResourceLimit("could not allocate the FFT correlation buffers");
        }
    }
    ~FftwBuffer() {
        fftw_free(real);
        fftw_free(spectrum);
    }
    FftwBuffer(const FftwBuffer&) = delete;
    FftwBuffer& operator=(const FftwBuffer&) = delete;
};

}  // namespace

struct FftCorrelator::Impl {
    const VoxelGrid& grid;
    Eigen::Vector3i padded, extent;
    std::size_t n_real = 0, n_complex = 0;
    fftw_plan forward = nullptr, backward = nullptr;
    std::vector<std::complex<double>> object_spectrum;
    std::int64_t object_max = 0;

    Impl(const VoxelGrid& g, const Eigen::Vector3i& p, const Eigen::Vector3i& e)
        : grid(g), padded(p), extent(e) {
        n_real = static_cast<std::size_t>(p.x()) * p.y() * p.z();
        n_complex = static_cast<std::size_t>(p.x() / 2 + 1) * p.y() * p.z();
    }
    ~Impl() {
        std::lock_guard<std::mutex> lock(planner_mutex());
        if (forward) fftw_destroy_plan(forward);
        if (backward) fftw_destroy_plan(backward);
    }
    std::size_t padded_index(int x, int y, int z) const {
        return static_cast<std::size_t>(x) +
               static_cast<std::size_t>(padded.x()) * (y + static_cast<std::size_t>(padded.y()) * z);
    }
};

Eigen::Vector3i FftCorrelator::padded_dims_for(const Eigen::Vector3i& dims, const Eigen::Vector3i& e) {
    return {smooth_size(dims.x() + e.x()), smooth_size(dims.y() + e.y()), smooth_size(dims.z() + e.z())};
}

std::size_t FftCorrelator::bytes_per_call(const Eigen::Vector3i& p) {
    const std::size_t n = static_cast<std::size_t>(p.x()) * p.y() * p.z();
    return sizeof(double) * n + sizeof(fftw_complex) * (n / p.x()) * (p.x() / 2 + 1);
}

FftCorrelator::FftCorrelator(const VoxelGrid& object, const Eigen::Vector3i& max_extent) {
    if ((max_extent.array() < 0).any()) throw InvalidInput("kernel extent must be >= 0 voxels");
    padded_ = padded_dims_for(object.dims(), max_extent);
    impl_ = std::make_unique<Impl>(object, padded_, max_extent);
    FftwBuffer buf(impl_->n_real, impl_->n_complex);
    {
        std::lock_guard<std::mutex> lock(planner_mutex());
        // Dimensions slowest first for FFTW, so x is contiguous as in VoxelGrid.
        impl_->forward = fftw_plan_dft_r2c_3d(padded_.z(), padded_.y(), padded_.x(), buf.real,
                                              buf.spectrum, FFTW_ESTIMATE);
        impl_->backward = fftw_plan_dft_c2r_3d(padded_.z(), padded_.y(), padded_.x(), buf.spectrum,
                                               buf.real, FFTW_ESTIMATE);
    }
    if (!impl_->forward || !impl_->backward) throw Error("FFTW could not create its plans");
    // The object's transform is computed once and reused by every kernel.
    std::fill(buf.real, buf.real + impl_->n_real, 0.0);
    const auto& d = object.dims();
    for (int z = 0; z < d.z(); ++z)
        for (int y = 0; y < d.y(); ++y)
            for (int x = 0; x < d.x(); ++x) {
                const int v = object.at({x, y, z});
                impl_->object_max = std::max<std::int64_t>(impl_->object_max, std::abs(v));
                buf.real[impl_->padded_index(x, y, z)] = v;
            }
    fftw_execute_dft_r2c(impl_->forward, buf.real, buf.spectrum);
    impl_->object_spectrum.resize(impl_->n_complex);
    for (std::size_t i = 0; i < impl_->n_complex; ++i) {
        impl_->object_spectrum[i] = {buf.spectrum[i][0], buf.spectrum[i][1]};
    }
}

FftCorrelator::~FftCorrelator() = default;

std::vector<std::int64_t> FftCorrelator::correlate(const GripperKernel& kernel) const {
    const Impl& m = *impl_;
    if ((kernel.extent.array() > m.extent.array()).any()) {
        throw InvalidInput("gripper kernel reaches further than the FFT grid was padded for");
    }
    std::int64_t kernel_abs = 0;
    for (const auto& kv : kernel.voxels) kernel_abs += std::abs(kv.value);
    // Each |C(x)| <= sum|K| * max|V|; below 2^36 the double FFT's error stays far below 0.5.
    if (static_cast<double>(kernel_abs) * static_cast<double>(m.object_max) > 68719476736.0) {
        throw InvalidInput("correlation values too large for exact FFT rounding");
    }
    FftwBuffer buf(m.n_real, m.n_complex);
    std::fill(buf.real, buf.real + m.n_real, 0.0);
    for (const auto& kv : kernel.voxels) {
        const int x = (kv.offset.x() + m.padded.x()) % m.padded.x();
        const int y = (kv.offset.y() + m.padded.y()) % m.padded.y();
        const int z = (kv.offset.z() + m.padded.z()) % m.padded.z();
        buf.real[m.padded_index(x, y, z)] += kv.value;
    }
    fftw_execute_dft_r2c(m.forward, buf.real, buf.spectrum);
    // C = V (*) K  <=>  C^ = V^ conj(K^) (cross-correlation theorem).
    for (std::size_t i = 0; i < m.n_complex; ++i) {
        const std::complex<double> k(buf.spectrum[i][0], -buf.spectrum[i][1]);
        const std::complex<double> c = m.object_spectrum[i] * k;
        buf.spectrum[i][0] = c.real();
        buf.spectrum[i][1] = c.imag();
    }
    fftw_execute_dft_c2r(m.backward, buf.spectrum, buf.real);
    const double scale = 1.0 / static_cast<double>(m.n_real);  // FFTW does not normalise
    const auto& d = m.grid.dims();
    std::vector<std::int64_t> out(static_cast<std::size_t>(m.grid.voxel_count()));
    std::size_t i = 0;
    for (int z = 0; z < d.z(); ++z)
        for (int y = 0; y < d.y(); ++y)
            for (int x = 0; x < d.x(); ++x) out[i++] = std::llround(buf.real[m.padded_index(x, y, z)] * scale);
    return out;
}

std::vector<Candidate> FftCorrelator::candidates(const GripperKernel& kernel, std::int64_t threshold,
                                                 bool require_contacts) const {
    if (threshold < 1) throw InvalidInput("candidate threshold must be >= 1 (the number of contacts)");
    const auto values = correlate(kernel);
    std::vector<Candidate> out;
    for (std::size_t i = 0; i < values.size(); ++i) {
        if (values[i] < threshold) continue;
        const auto li = static_cast<std::int64_t>(i);
        if (require_contacts && !every_contact_touches(impl_->grid, kernel, impl_->grid.voxel_of_linear(li))) continue;
        out.push_back({li, values[i]});
    }
    return out;
}

}  // namespace taskgrasp::grasp
