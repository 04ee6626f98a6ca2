// tests/lab_tests/resource_guard_test.cpp — the resource guard refuses what the machine
// cannot hold, says by how much, and lets --force through with a warning.
#include "arenite/lab_tests/resource_guard.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "arenite/io/errors.hpp"

namespace arenite::lab_tests {
namespace {

TEST(ResourceGuard, EstimatesGrowLinearlyInMemoryAndDisk) {
  RunResourceInputs a, b;
  a.grains = 10000;
  b.grains = 20000;
  const auto ea = estimate_run_resources(a), eb = estimate_run_resources(b);
  EXPECT_NEAR(static_cast<double>(eb.memory_bytes - 64000000) /
                  static_cast<double>(ea.memory_bytes - 64000000),
              2.0, 1e-6);
  RunResourceInputs none = a;
  none.grains = 0;
  const double fixed = static_cast<double>(estimate_run_resources(none).disk_bytes);
  EXPECT_NEAR(
      (static_cast<double>(eb.disk_bytes) - fixed) / (static_cast<double>(ea.disk_bytes) - fixed),
      2.0, 1e-6);
  // steps grow as N^(1/3): time as N^(4/3)
  EXPECT_NEAR(eb.wall_s / ea.wall_s, std::pow(2.0, 4.0 / 3.0), 1e-6);
  RunResourceInputs two = a;
  two.threads = 2;
  EXPECT_LT(estimate_run_resources(two).wall_s, ea.wall_s);
}

// Issue 22: the disk estimate was 3-9x below what runs write (200 grains: 2.1 MB estimated).
// What finished UCS runs wrote (`du -sb DIR`, defaults: 3 checkpoints kept, VTK and plots
// on), against the estimate for their grain count: it must cover them, by less than 3x.
TEST(ResourceGuard, DiskEstimateCoversMeasuredRuns) {
  struct Measured {
    std::size_t grains;
    double bytes;
  };
  // clumped random packing of 200 grains; lattice cylinders of 135 and 539 grains
  for (const Measured m :
       {Measured{200, 4.954e6}, Measured{135, 2.646e6}, Measured{539, 7.359e6}}) {
    RunResourceInputs in;
    in.grains = m.grains;
    const double estimate = static_cast<double>(estimate_run_resources(in).disk_bytes);
    EXPECT_GE(estimate, m.bytes) << m.grains << " grains";
    EXPECT_LE(estimate, 3.0 * m.bytes) << m.grains << " grains";
  }
}

TEST(ResourceGuard, RefusesMoreMemoryThanAvailableUnlessForced) {
  ResourceEstimate e;
  e.memory_bytes = 30ull << 30;
  MachineResources m;
  m.available_memory_bytes = 20ull << 30;
  m.free_disk_bytes = 100ull << 30;
  try {
    guard_resources(e, m, false, "arenite run: test");
    FAIL() << "not refused";
  } catch (const InputError& err) {
    const std::string msg = err.what();
    EXPECT_NE(msg.find("30.0 GiB"), std::string::npos) << msg;
    EXPECT_NE(msg.find("20.0 GiB available"), std::string::npos) << msg;
    EXPECT_NE(msg.find("--force"), std::string::npos) << msg;
  }
  EXPECT_NO_THROW(guard_resources(e, m, true, "arenite run: test"));
  e.memory_bytes = 17ull << 30;  // below 90 % of 20 GiB
  EXPECT_NO_THROW(guard_resources(e, m, false, "arenite run: test"));
}

TEST(ResourceGuard, RefusesMoreDiskThanFree) {
  ResourceEstimate e;
  e.disk_bytes = 5ull << 30;
  MachineResources m;
  m.available_memory_bytes = 20ull << 30;
  m.free_disk_bytes = 1ull << 30;
  EXPECT_THROW(guard_resources(e, m, false, "x"), InputError);
  m.free_disk_bytes = 0;  // unknown: not a reason to refuse
  EXPECT_NO_THROW(guard_resources(e, m, false, "x"));
}

TEST(ResourceGuard, ProbesThisMachine) {
  const auto m = probe_machine("/tmp/does/not/exist/yet");
  EXPECT_GT(m.available_memory_bytes, 0u);
  EXPECT_GT(m.free_disk_bytes, 0u);
  EXPECT_GE(m.cores, 1u);
}

}  // namespace
}  // namespace arenite::lab_tests
