// engine/parallel.hpp — deterministic OpenMP loops.
//
// Promise: work is cut into fixed chunks of kChunk items whatever the thread count, and
// every reduction combines per-chunk partial results in chunk order, so a sum computed
// with 1 thread and with N threads has the same bits.
#pragma once

#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

namespace arenite::engine {

inline constexpr std::size_t kChunk = 1024;

inline std::size_t chunk_count(std::size_t n) {
  return (n + kChunk - 1) / kChunk;
}

/// Grain loops carry all of a grain's interactions (tens to hundreds of items for a
/// clump): smaller chunks keep the threads balanced on a few thousand grains.
inline constexpr std::size_t kGrainChunk = 256;

inline std::size_t chunk_count(std::size_t n, std::size_t chunk) {
  return (n + chunk - 1) / chunk;
}

/// Calls f(chunk, begin, end) for every chunk of `chunk` items, in parallel.
template <class F>
void parallel_chunks(std::size_t n, std::size_t chunk, F&& f) {
  const long long chunks = static_cast<long long>(chunk_count(n, chunk));
#pragma omp parallel for schedule(static)
  for (long long c = 0; c < chunks; ++c) {
    const std::size_t begin = static_cast<std::size_t>(c) * chunk;
    f(static_cast<std::size_t>(c), begin, std::min(n, begin + chunk));
  }
}

/// Calls f(chunk, begin, end) for every chunk of kChunk items, in parallel.
template <class F>
void parallel_chunks(std::size_t n, F&& f) {
  parallel_chunks(n, kChunk, std::forward<F>(f));
}

/// Sums `width` partial values per chunk (row-major, chunk after chunk) in chunk order.
inline void sum_chunk_partials(const std::vector<double>& partials, std::size_t width,
                               double* out) {
  for (std::size_t k = 0; k < width; ++k) out[k] = 0.0;
  const std::size_t chunks = width ? partials.size() / width : 0;
  for (std::size_t c = 0; c < chunks; ++c)
    for (std::size_t k = 0; k < width; ++k) out[k] += partials[c * width + k];
}

}  // namespace arenite::engine
