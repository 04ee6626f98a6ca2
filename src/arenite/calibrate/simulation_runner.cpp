// calibrate/simulation_runner.cpp — see simulation_runner.hpp.
#include "arenite/calibrate/simulation_runner.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace arenite::calibrate {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// "/proc/self/exe" itself, not the file it points to: execve resolves it in the spawned
// child, which still runs this process's image, so the same binary runs even when the file
// has been rebuilt (replaced) meanwhile
fs::path self_executable() {
  return "/proc/self/exe";
}

std::vector<std::string> simulation_arguments(const SimulationJob& job) {
  // --overwrite: the directory is this calibration's own (a calibration run again into the
  // same --out replaces its simulations)
  std::vector<std::string> a{"run", job.config.string(), "--out", job.out_dir.string(), "--threads",
                             "1",   "--overwrite"};
  for (const auto& o : job.overrides) {
    a.push_back("--set");
    a.push_back(o);
  }
  return a;
}

namespace {

std::vector<std::string> child_environment() {
  std::vector<std::string> env;
  for (char** e = environ; e && *e; ++e) {
    const std::string s(*e);
    if (s.rfind("OMP_NUM_THREADS=", 0) == 0 || s.rfind("OMP_WAIT_POLICY=", 0) == 0) continue;
    env.push_back(s);
  }
  env.push_back("OMP_NUM_THREADS=1");
  env.push_back("OMP_WAIT_POLICY=passive");
  return env;
}

pid_t spawn(const fs::path& exe, const SimulationJob& job, const std::vector<std::string>& env) {
  std::vector<std::string> args = simulation_arguments(job);
  std::error_code ec;
  const fs::path shown = exe == "/proc/self/exe" ? fs::read_symlink(exe, ec) : exe;
  args.insert(args.begin(), shown.empty() ? exe.string() : shown.string());
  const std::string path = exe.string();
  std::vector<char*> argv, envp;
  for (auto& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_copy = env;
  for (auto& s : env_copy) envp.push_back(s.data());
  envp.push_back(nullptr);

  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  const std::string log = job.log_file.string();
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, path.c_str(), &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0)
    throw std::runtime_error(fmt::format("cannot start {}: {}", exe.string(), std::strerror(rc)));
  return pid;
}

SimulationOutcome collect(const SimulationJob& job, int status, double wall_s) {
  SimulationOutcome o;
  o.wall_s = wall_s;
  if (WIFEXITED(status)) {
    o.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    o.exit_code = 128 + WTERMSIG(status);
  }
  const fs::path summary = job.out_dir / "summary.json";
  if (o.exit_code == 0 && fs::is_regular_file(summary)) {
    try {
      std::ifstream in(summary);
      o.summary = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
      o.error = fmt::format("unreadable summary.json: {}", e.what());
    }
  } else {
    o.error = fmt::format("arenite run exited with code {} (log: {})", o.exit_code,
                          job.log_file.string());
  }
  return o;
}

}  // namespace

std::vector<SimulationOutcome> run_simulations(
    const fs::path& exe, const std::vector<SimulationJob>& jobs, int parallel,
    const std::function<void(std::size_t, const SimulationOutcome&)>& on_done,
    const PoolProgress& progress) {
  if (parallel < 1) throw std::invalid_argument("run_simulations: parallel must be >= 1");
  const auto env = child_environment();
  std::vector<SimulationOutcome> out(jobs.size());
  std::map<pid_t, std::pair<std::size_t, Clock::time_point>> running;
  std::size_t next = 0;
  auto last_progress = Clock::now();
  // Polls (WNOHANG, 0.2 s) so that the progress hook runs while every job is still busy.
  auto reap_one = [&] {
    int status = 0;
    pid_t pid = -1;
    for (;;) {
      pid = waitpid(-1, &status, WNOHANG);
      if (pid < 0 && errno == EINTR) continue;
      if (pid != 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      if (progress.on_wait && Clock::now() - last_progress >= progress.every) {
        last_progress = Clock::now();
        std::vector<std::pair<Clock::time_point, std::size_t>> by_start;
        for (const auto& [p, info] : running) by_start.push_back({info.second, info.first});
        std::sort(by_start.begin(), by_start.end());
        std::vector<std::size_t> ids;
        for (const auto& [t, i] : by_start) ids.push_back(i);
        progress.on_wait(ids);
      }
    }
    if (pid < 0) throw std::runtime_error(fmt::format("waitpid: {}", std::strerror(errno)));
    auto it = running.find(pid);
    if (it == running.end()) return;  // not ours
    const auto [i, t0] = it->second;
    running.erase(it);
    out[i] = collect(jobs[i], status, std::chrono::duration<double>(Clock::now() - t0).count());
    if (on_done) on_done(i, out[i]);
  };
  try {
    while (next < jobs.size() || !running.empty()) {
      while (next < jobs.size() && static_cast<int>(running.size()) < parallel) {
        fs::create_directories(jobs[next].log_file.parent_path());
        running[spawn(exe, jobs[next], env)] = {next, Clock::now()};
        if (progress.on_start) progress.on_start(next);
        ++next;
      }
      reap_one();
    }
  } catch (...) {
    for (const auto& [pid, info] : running) {
      (void)info;
      kill(pid, SIGTERM);
      int st = 0;
      waitpid(pid, &st, 0);
    }
    throw;
  }
  return out;
}

}  // namespace arenite::calibrate
