// lab_tests/resource_guard.cpp — see resource_guard.hpp. Cost model (docs/performance.md,
// measured on the 2-core development machine): engine 1 321 B/grain at coordination 9,
// builder peak ≈ 3× that (cell lists, trial positions, the specimen copy). Disk, measured
// on finished runs (issue 22; the former 600 B/grain per checkpoint was 3-9× low): a
// checkpoint is the engine state plus the curve and up to 64 section snapshots, ≈ 330 KB +
// 5.4 KB/grain near the end of a run (lattice 135/539 grains: 373/1125 KB; clumps 300/1000
// grains early in the run: 944/2747 KB), and one more is being written while the kept ones
// exist; a VTK frame ≈ 730 B/grain (lattice 135/539 grains, 11/9 frames: 1.08/3.49 MB); the
// plots, curve.csv and cracks.csv ≈ 1 MB;
// throughput ≈ 2e6 particle-steps/s per thread (0.9 efficiency per added thread); a UCS test
// takes ≈ 85 000 steps at 156 grains, growing as N^(1/3) (steps ∝ height / grain size).
#include "arenite/lab_tests/resource_guard.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <system_error>
#include <thread>

#include "arenite/io/errors.hpp"

namespace arenite::lab_tests {
namespace fs = std::filesystem;

namespace {
constexpr double kEngineBytesPerGrain = 1321.0;
constexpr double kBuilderPeakFactor = 3.0;
constexpr double kCheckpointBytesPerGrain = 5400.0;
constexpr double kCheckpointFixedBytes = 330e3;
constexpr double kVtkFrameBytesPerGrain = 730.0;
constexpr double kOtherOutputBytes = 1e6;  ///< plots, curve.csv, cracks.csv, summary.json
constexpr double kParticleStepsPerSecondPerThread = 2.0e6;
constexpr double kReferenceSteps = 85000.0, kReferenceGrains = 156.0;
}  // namespace

ResourceEstimate estimate_run_resources(const RunResourceInputs& in) {
  ResourceEstimate e;
  const double n = static_cast<double>(in.grains);
  e.memory_bytes = static_cast<std::uint64_t>(kBuilderPeakFactor * kEngineBytesPerGrain * n + 64e6);
  const double checkpoints =
      in.checkpoints_kept > 0 ? static_cast<double>(in.checkpoints_kept + 1) : 0.0;
  e.disk_bytes = static_cast<std::uint64_t>(
      checkpoints * (kCheckpointFixedBytes + kCheckpointBytesPerGrain * n) +
      (in.vtk ? kVtkFrameBytesPerGrain * in.vtk_frames * n : 0.0) + kOtherOutputBytes);
  const double steps = kReferenceSteps * std::cbrt(std::max(n, 1.0) / kReferenceGrains);
  const int t = std::max(1, in.threads);
  const double throughput = kParticleStepsPerSecondPerThread * (1.0 + 0.9 * (t - 1));
  e.wall_s = n * steps / throughput;
  return e;
}

MachineResources probe_machine(const fs::path& out_dir) {
  MachineResources m;
  m.cores = std::max(1u, std::thread::hardware_concurrency());
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  std::uint64_t kib = 0;
  std::string unit;
  while (meminfo >> key >> kib >> unit) {
    if (key == "MemAvailable:") {
      m.available_memory_bytes = kib * 1024;
      break;
    }
  }
  fs::path p = out_dir.empty() ? fs::current_path() : fs::absolute(out_dir);
  std::error_code ec;
  while (!p.empty() && !fs::exists(p, ec) && p != p.root_path()) p = p.parent_path();
  const auto space = fs::space(p, ec);
  if (!ec) m.free_disk_bytes = space.available;
  return m;
}

std::string format_bytes(std::uint64_t bytes) {
  const double b = static_cast<double>(bytes);
  if (b >= 1024.0 * 1024 * 1024) return fmt::format("{:.1f} GiB", b / (1024.0 * 1024 * 1024));
  if (b >= 1024.0 * 1024) return fmt::format("{:.0f} MiB", b / (1024.0 * 1024));
  return fmt::format("{:.0f} KiB", b / 1024.0);
}

void guard_resources(const ResourceEstimate& e, const MachineResources& m, bool force,
                     const std::string& what, double warn_wall_s) {
  std::string problems;
  if (m.available_memory_bytes > 0 &&
      static_cast<double>(e.memory_bytes) > 0.9 * static_cast<double>(m.available_memory_bytes)) {
    problems += fmt::format(
        "\n  memory: needs about {} (engine {} B/grain, builder peak ×{}), the machine has {} "
        "available",
        format_bytes(e.memory_bytes), kEngineBytesPerGrain, kBuilderPeakFactor,
        format_bytes(m.available_memory_bytes));
  }
  if (m.free_disk_bytes > 0 && e.disk_bytes > m.free_disk_bytes) {
    problems +=
        fmt::format("\n  disk: the outputs (checkpoints, VTK frames) need about {}, {} is free",
                    format_bytes(e.disk_bytes), format_bytes(m.free_disk_bytes));
  }
  if (!problems.empty()) {
    if (!force) {
      throw InputError(
          fmt::format("{} exceeds this machine:{}\n  reduce sample.grains (or output.vtk = false, "
                      "output.checkpoints_kept), or pass --force to run anyway",
                      what, problems));
    }
    std::fprintf(stderr, "arenite: warning (--force): %s exceeds this machine:%s\n", what.c_str(),
                 problems.c_str());
  }
  if (e.wall_s > warn_wall_s) {
    std::fprintf(stderr,
                 "arenite: note: %s will take roughly %.1f h of wall time (estimate; checkpoints "
                 "let you stop and resume)\n",
                 what.c_str(), e.wall_s / 3600.0);
  }
}

}  // namespace arenite::lab_tests
