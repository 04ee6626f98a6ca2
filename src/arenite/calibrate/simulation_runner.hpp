// calibrate/simulation_runner.hpp — independent `arenite run` processes, several at a time:
// the one process pool of `arenite calibrate` and `arenite reproduce`.
//
// Promise: run_simulations starts each job as its own process (posix_spawn of `exe` with
// `run CONFIG --out DIR --threads 1 --set ...`, OMP_NUM_THREADS=1 in its environment,
// stdout and stderr to the job's log file), keeps at most `parallel` of them running,
// waits for all, and returns per job its exit code, wall time and DIR/summary.json (null
// when the run wrote none). The calibration therefore depends only on the `arenite run`
// command-line interface and its summary.json, never on the specimen or engine code.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace arenite::calibrate {

struct SimulationJob {
  std::string label;  ///< for progress lines
  std::filesystem::path config;
  std::vector<std::string> overrides;  ///< "section.key=value", each passed as --set
  std::filesystem::path out_dir;
  std::filesystem::path log_file;
};

struct SimulationOutcome {
  int exit_code = -1;  ///< the process's exit status; 128+signal when killed by a signal
  double wall_s = 0;
  nlohmann::json summary;  ///< DIR/summary.json, or null
  std::string error;       ///< why the run gave no result ("" when it did)
};

/// The running executable: "/proc/self/exe" (valid even if the file is replaced meanwhile).
std::filesystem::path self_executable();

/// The argument vector of one job (without argv[0]).
std::vector<std::string> simulation_arguments(const SimulationJob& job);

/// Optional hooks for progress lines: `on_start(i)` as job i starts; `on_wait(running)`
/// every `every` while jobs run, with the indices of the running ones (start order).
struct PoolProgress {
  std::function<void(std::size_t)> on_start;
  std::function<void(const std::vector<std::size_t>&)> on_wait;
  std::chrono::milliseconds every{30000};
};

/// Runs the jobs in their order, at most `parallel` at once; `on_done(i, outcome)` is
/// called as each finishes (in completion order). Throws std::runtime_error when a process
/// cannot start (the running ones are then stopped).
std::vector<SimulationOutcome> run_simulations(
    const std::filesystem::path& exe, const std::vector<SimulationJob>& jobs, int parallel,
    const std::function<void(std::size_t, const SimulationOutcome&)>& on_done = {},
    const PoolProgress& progress = {});

}  // namespace arenite::calibrate
