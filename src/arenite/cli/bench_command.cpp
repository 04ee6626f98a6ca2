// cli/bench_command.cpp — `arenite bench`: engine throughput on a bonded block of N
// grains compressed between two platens. Prints the configuration, the time split, the
// memory per grain and, as its last line,
//   particle_steps_per_s=<value> grains=<N> steps=<S> threads=<T>
#include <fmt/format.h>
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "arenite/cli/commands.hpp"
#include "arenite/engine/simulation.hpp"
#include "arenite/io/atomic_file.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/sample/lattice_pack.hpp"

namespace arenite::cli {
namespace {

struct BenchOptions {
  std::size_t grains = 20000;
  std::size_t steps = 2000;
  int threads = 1;
  std::uint64_t seed = 42;
  std::string json_out;
};

int run_bench(const BenchOptions& o) {
  if (o.grains < 100) throw InputError("bench: --grains must be at least 100");
  if (o.steps < 1) throw InputError("bench: --steps must be at least 1");
  if (o.threads < 1) throw InputError("bench: --threads must be at least 1");
  omp_set_num_threads(o.threads);
  model::Material mat = model::Material::niger_delta_sandstone();
  engine::EngineOptions eo;
  eo.threads = o.threads;
  auto t0 = std::chrono::steady_clock::now();
  sample::LatticePackOptions po;
  po.grains = o.grains;
  po.radius_min_m = 0.5e-3;
  po.radius_ratio = mat.radius_ratio;
  po.coordination_number = mat.coordination_number;
  po.seed = o.seed;
  sample::LatticePackInfo info;
  engine::Simulation sim = sample::lattice_pack_specimen(mat, po, &info).make_simulation(mat, eo);
  model::PlaneWall bottom, top;
  bottom.name = "bottom";
  bottom.point = Vec3(0, 0, info.lo.z());
  bottom.normal = Vec3::UnitZ();
  top.name = "top";
  top.point = Vec3(0, 0, info.hi.z());
  top.normal = -Vec3::UnitZ();
  sim.add_plane_wall(bottom);
  sim.add_plane_wall(top);
  sim.step();  // first neighbour build and time step
  const double height = info.hi.z() - info.lo.z();
  // a quasi-static numerical loading rate (as in the lab tests): axial strain rate 1/s
  const double speed = 1.0 * height;
  sim.plane_walls()[1].velocity = Vec3(0, 0, -speed);
  for (int i = 0; i < 50; ++i) sim.step();
  const double build_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto rebuilds0 = sim.neighbour_rebuilds();
  const auto t1 = std::chrono::steady_clock::now();
  const std::clock_t c1 = std::clock();
  sim.run(o.steps);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  // process CPU time (all threads): on a shared machine it separates our work from waiting
  const double cpu_s = static_cast<double>(std::clock() - c1) / CLOCKS_PER_SEC;
  const double rate = static_cast<double>(o.grains) * static_cast<double>(o.steps) / wall_s;
  const double mem_per_grain =
      static_cast<double>(sim.memory_bytes()) / static_cast<double>(o.grains);
  fmt::print("arenite bench: {} grains, {} bonds (coordination {:.2f}), {} steps, {} thread(s)\n",
             o.grains, info.bonds, info.coordination_number, o.steps, o.threads);
  fmt::print("  time step {:.3e} s, platen speed {:.3e} m/s, neighbour pairs {}, rebuilds {}\n",
             sim.timestep(), speed, sim.neighbour_pairs(), sim.neighbour_rebuilds() - rebuilds0);
  fmt::print("  top platen force {:.4g} N, contacts {}, cracks {}\n",
             sim.plane_walls()[1].normal_force(), sim.contact_count(), sim.cracks().size());
  fmt::print(
      "  build {:.2f} s, stepping {:.3f} s wall ({:.3f} s CPU), {:.1f} ns per particle-step, "
      "{:.1f} CPU-ns per particle-step, memory {:.0f} bytes/grain\n",
      build_s, wall_s, cpu_s, 1e9 / rate,
      1e9 * cpu_s / (static_cast<double>(o.grains) * static_cast<double>(o.steps)), mem_per_grain);
  if (!o.json_out.empty()) {
    nlohmann::json j = {{"grains", o.grains},
                        {"steps", o.steps},
                        {"threads", o.threads},
                        {"bonds", info.bonds},
                        {"coordination_number", info.coordination_number},
                        {"particle_steps_per_s", rate},
                        {"wall_s", wall_s},
                        {"ns_per_particle_step", 1e9 / rate},
                        {"memory_bytes_per_grain", mem_per_grain},
                        {"cpu_s", cpu_s},
                        {"timestep_s", sim.timestep()},
                        {"cracks", sim.cracks().size()}};
    const std::filesystem::path out(o.json_out);
    if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
    io::write_file_atomic(out, j.dump(2) + "\n");
    fmt::print("  results written to {}\n", out.string());
  }
  fmt::print("particle_steps_per_s={:.6g} grains={} steps={} threads={}\n", rate, o.grains, o.steps,
             o.threads);
  std::fflush(stdout);
  return 0;
}

}  // namespace

void register_bench_command(CLI::App& app, CommandRunner& runner) {
  auto opts = std::make_shared<BenchOptions>();
  auto* sub =
      app.add_subcommand("bench", "Engine throughput: a bonded block compressed between platens");
  sub->add_option("--grains", opts->grains, "number of grains")->check(CLI::Range(100, 50000000));
  sub->add_option("--steps", opts->steps, "timed steps")->check(CLI::Range(1, 100000000));
  sub->add_option("--threads", opts->threads, "OpenMP threads")->check(CLI::Range(1, 1024));
  sub->add_option("--seed", opts->seed, "random seed");
  sub->add_option("--json", opts->json_out, "also write the figures to this JSON file");
  sub->callback([opts, &runner] { runner = [opts] { return run_bench(*opts); }; });
}

ARENITE_COMMAND(register_bench_command);

}  // namespace arenite::cli
