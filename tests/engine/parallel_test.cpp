// tests/engine/parallel_test.cpp — engine/parallel.hpp: the balanced chunk loop calls
// every chunk exactly once whatever the thread count and the costs (measured, zero,
// lopsided), gives each thread a contiguous run of chunks, and after the first call
// balances by the measured time.
#include "arenite/engine/parallel.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <chrono>
#include <thread>
#include <vector>

namespace arenite::engine {
namespace {

struct Calls {
  std::vector<int> count, thread;
};

Calls run_once(std::size_t n, std::size_t chunk, int threads, ChunkCosts& costs,
               double (*estimate)(std::size_t)) {
  const std::size_t chunks = chunk_count(n, chunk);
  Calls c{std::vector<int>(chunks, 0), std::vector<int>(chunks, -1)};
  omp_set_num_threads(threads);
  parallel_chunks_balanced(n, chunk, estimate, costs,
                           [&](std::size_t k, std::size_t begin, std::size_t end) {
                             EXPECT_EQ(begin, k * chunk);
                             EXPECT_EQ(end, std::min(n, begin + chunk));
#pragma omp atomic
                             ++c.count[k];
                             c.thread[k] = omp_get_thread_num();
                           });
  return c;
}

TEST(ParallelChunksBalanced, EveryChunkOnceInContiguousRunsPerThread) {
  for (int threads : {1, 2, 3}) {
    for (auto estimate : {+[](std::size_t) { return 1.0; }, +[](std::size_t) { return 0.0; },
                          +[](std::size_t c) { return c < 3 ? 100.0 : 1.0; }}) {
      ChunkCosts costs;
      for (int call = 0; call < 3; ++call) {
        const Calls c = run_once(1000, 64, threads, costs, estimate);
        ASSERT_EQ(c.count.size(), 16u);
        for (std::size_t k = 0; k < c.count.size(); ++k) EXPECT_EQ(c.count[k], 1) << k;
        for (std::size_t k = 1; k < c.thread.size(); ++k)
          EXPECT_LE(c.thread[k - 1], c.thread[k]) << "chunk " << k << ", " << threads << " threads";
      }
    }
  }
  omp_set_num_threads(1);
}

TEST(ParallelChunksBalanced, SplitsByMeasuredCostAfterTheFirstCall) {
  // chunk 0 takes far longer than the others: after one call it gets a thread of its own
  ChunkCosts costs;
  omp_set_num_threads(2);
  for (int call = 0; call < 2; ++call) {
    std::vector<int> thread(8, -1);
    parallel_chunks_balanced(
        8, 1, [](std::size_t) { return 1.0; }, costs,
        [&](std::size_t k, std::size_t, std::size_t) {
          if (k == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
          thread[k] = omp_get_thread_num();
        });
    if (call == 0) {
      EXPECT_EQ(thread[0], thread[3]);  // equal estimates: four chunks each
    } else if (omp_get_max_threads() == 2) {
      EXPECT_NE(thread[0], thread[1]) << "the slow chunk should run alone";
    }
  }
  EXPECT_TRUE(costs.measured);
  EXPECT_GT(costs.seconds[0], 10 * costs.seconds[1]);
  omp_set_num_threads(1);
}

}  // namespace
}  // namespace arenite::engine
