// engine/parallel.hpp — deterministic OpenMP loops.
//
// Promise: work is cut into fixed chunks of kChunk items whatever the thread count, and
// every reduction combines per-chunk partial results in chunk order, so a sum computed
// with 1 thread and with N threads has the same bits. Which thread runs a chunk never
// changes a result: parallel_chunks_balanced hands each thread a contiguous run of chunks
// of about equal work instead of equal count.
#pragma once

#include <omp.h>

#include <algorithm>
#include <cmath>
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

/// Work per chunk of a balanced pass: the measured time of each chunk at the previous call
/// (smoothed), or the caller's estimate before the first.
struct ChunkCosts {
  std::vector<double> seconds;  ///< per chunk
  std::vector<double> cumulative;
  bool measured = false;
};

/// Calls f(chunk, begin, end) for every chunk of `chunk` items, in parallel; thread t of T
/// runs the contiguous chunks whose cumulative cost lies in [t/T, (t + 1)/T) of the total,
/// so a pass whose cost per item varies along the index (the owner of a pair is its
/// lower-index grain; live contacts cost more than pairs apart) keeps every thread busy
/// while each keeps its own memory. The cost of a chunk is its time at the previous call
/// (`estimate(c)`, any unit, before the first); timing never changes a result.
template <class Estimate, class F>
void parallel_chunks_balanced(std::size_t n, std::size_t chunk, Estimate&& estimate,
                              ChunkCosts& costs, F&& f) {
  const std::size_t chunks = chunk_count(n, chunk);
  if (costs.seconds.size() != chunks || !costs.measured) {
    costs.seconds.resize(chunks);
    for (std::size_t c = 0; c < chunks; ++c) costs.seconds[c] = estimate(c);
    costs.measured = false;
  }
  costs.cumulative.assign(chunks + 1, 0.0);
  for (std::size_t c = 0; c < chunks; ++c)
    costs.cumulative[c + 1] = costs.cumulative[c] + std::max(costs.seconds[c], 0.0);
  const double total = costs.cumulative[chunks];
  const bool first = !costs.measured;
#pragma omp parallel
  {
    const auto threads = static_cast<double>(omp_get_num_threads());
    const auto t = static_cast<double>(omp_get_thread_num());
    for (std::size_t c = 0; c < chunks; ++c) {
      // chunk c goes to the thread whose share holds the middle of its cost
      const double mid = 0.5 * (costs.cumulative[c] + costs.cumulative[c + 1]);
      const double share =
          total > 0.0 ? mid / total * threads
                      : (static_cast<double>(c) + 0.5) / static_cast<double>(chunks) * threads;
      if (std::min(std::floor(share), threads - 1.0) != t) continue;
      const std::size_t begin = c * chunk;
      const double t0 = omp_get_wtime();
      f(c, begin, std::min(n, begin + chunk));
      const double dt = omp_get_wtime() - t0;
      costs.seconds[c] = first ? dt : 0.5 * (costs.seconds[c] + dt);
    }
  }
  costs.measured = true;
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
