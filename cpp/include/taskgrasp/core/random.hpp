// Seeded randomness. Hot loops draw from a counter-based generator so that results do not
// depend on how work is split between threads: value k of stream s of seed S is always the same.
#pragma once

#include <cmath>
#include <cstdint>

namespace taskgrasp {

/// SplitMix64 finaliser: a well-mixed 64-bit hash, used to derive independent streams.
inline std::uint64_t mix64(std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ULL;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
    return x ^ (x >> 31);
}

/// Seed of stream `stream` derived from `seed`.
inline std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) {
    return mix64(seed ^ mix64(stream + 0x632BE59BD9B4E019ULL));
}

/// Uniform double in (0, 1) from draw `counter` of `stream_seed`.
inline double uniform01(std::uint64_t stream_seed, std::uint64_t counter) {
    const std::uint64_t bits = mix64(stream_seed + 0x9E3779B97F4A7C15ULL * (counter + 1));
    return (static_cast<double>(bits >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

/// Standard normal from draws 2*counter and 2*counter+1 of `stream_seed` (Box-Muller).
inline double standard_normal(std::uint64_t stream_seed, std::uint64_t counter) {
    const double u1 = uniform01(stream_seed, 2 * counter);
    const double u2 = uniform01(stream_seed, 2 * counter + 1);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

}  // namespace taskgrasp
