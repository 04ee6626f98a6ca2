// lab_tests/resource_guard.hpp — before a specimen is built: will this run fit the machine?
//
// Promise: estimate_run_resources() gives, from the grain count alone, the memory the
// engine and the builder need, the disk the outputs (checkpoints, VTK frames) take, and a
// rough wall time for a compression test, from the cost model measured in
// docs/performance.md (bytes per grain at coordination 9, particle-steps/s per thread, the
// number of steps growing with the specimen's height in grains ∝ N^(1/3)). guard_resources()
// compares them with the machine (MemAvailable from /proc/meminfo, free space where the
// outputs go): more memory than 90 % of what is available, or more disk than is free,
// throws InputError (exit 2) naming the numbers and `--force`; with force it only warns.
// A wall time over `warn_wall_s` is a warning on stderr, never a refusal.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace arenite::lab_tests {

struct ResourceEstimate {
  std::uint64_t memory_bytes = 0;
  std::uint64_t disk_bytes = 0;
  double wall_s = 0.0;
};

struct MachineResources {
  std::uint64_t available_memory_bytes = 0;  ///< 0 = unknown (no /proc/meminfo)
  std::uint64_t free_disk_bytes = 0;         ///< 0 = unknown
  unsigned cores = 1;
};

struct RunResourceInputs {
  std::size_t grains = 0;
  int threads = 1;
  std::size_t checkpoints_kept = 3;
  bool vtk = true;
  double vtk_frames = 12;  ///< expected number of VTK frames
};

ResourceEstimate estimate_run_resources(const RunResourceInputs& in);
/// `out_dir` may not exist yet: its nearest existing parent is asked for free space.
MachineResources probe_machine(const std::filesystem::path& out_dir);
/// `what` names the run in messages ("arenite run: 20000 grains").
void guard_resources(const ResourceEstimate& estimate, const MachineResources& machine, bool force,
                     const std::string& what, double warn_wall_s = 4 * 3600.0);

std::string format_bytes(std::uint64_t bytes);

}  // namespace arenite::lab_tests
