// cli/bench_command.cpp — `arenite bench`: engine throughput on a bonded specimen
// compressed between two platens. Three specimens: the one-sphere lattice block of N
// grains (the default; the four-wide bond kernel), `--clumped` (the builder's default
// clumped cylinder of N grains, the specimen `arenite run` makes; the general path) and
// `--specimen DIR` (a saved specimen, loaded between its own platens). Prints the
// configuration, the time split, the memory per grain and, as its last line,
//   particle_steps_per_s=<grain-steps/s> spheres_per_s=<sphere-steps/s> grains=<N>
//   spheres=<n> steps=<S> threads=<T>
#include <fmt/format.h>
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>

#include "arenite/cli/commands.hpp"
#include "arenite/engine/simulation.hpp"
#include "arenite/io/atomic_file.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/sample/builder.hpp"
#include "arenite/sample/geometry.hpp"
#include "arenite/sample/lattice_pack.hpp"
#include "arenite/sample/specimen.hpp"

namespace arenite::cli {
namespace {

struct BenchOptions {
  std::size_t grains = 0;  ///< 0: 20 000 for the lattice, 4 000 for --clumped
  std::size_t steps = 2000;
  int threads = 1;
  std::uint64_t seed = 42;
  std::string json_out;
  bool clumped = false;
  std::string specimen_dir;
};

/// The specimen under test and the two platens that load it, like the UCS test: the
/// geometry's first two platens for a built or saved specimen, the block's faces for the
/// lattice.
struct BenchSpecimen {
  engine::Simulation sim;
  std::string description;
  std::size_t bonds = 0;
  double coordination_number = 0.0;
  model::PlaneWall bottom, top;
};

model::PlaneWall platen_wall(const sample::PlaneBoundary& b) {
  model::PlaneWall w;
  w.name = b.name;
  w.point = b.centre;
  w.normal = b.inward_normal;
  return w;
}

BenchSpecimen lattice_bench_specimen(const BenchOptions& o, const engine::EngineOptions& eo) {
  model::Material mat = model::Material::niger_delta_sandstone();
  sample::LatticePackOptions po;
  po.grains = o.grains;
  po.radius_min_m = 0.5e-3;
  po.radius_ratio = mat.radius_ratio;
  po.coordination_number = mat.coordination_number;
  po.seed = o.seed;
  sample::LatticePackInfo info;
  BenchSpecimen b{sample::lattice_pack_specimen(mat, po, &info).make_simulation(mat, eo),
                  "one-sphere lattice block",
                  info.bonds,
                  info.coordination_number,
                  {},
                  {}};
  b.bottom.name = "bottom";
  b.bottom.point = Vec3(0, 0, info.lo.z());
  b.bottom.normal = Vec3::UnitZ();
  b.top.name = "top";
  b.top.point = Vec3(0, 0, info.hi.z());
  b.top.normal = -Vec3::UnitZ();
  return b;
}

BenchSpecimen clumped_bench_specimen(const BenchOptions& o, const engine::EngineOptions& eo) {
  sample::Specimen spec;
  std::string description;
  if (!o.specimen_dir.empty()) {
    spec = sample::load_specimen(o.specimen_dir);
    description = fmt::format("saved specimen {} ({})", o.specimen_dir, spec.geometry->describe());
  } else {
    // the specimen `arenite run examples/ucs.toml` builds, at --grains and --seed
    sample::SampleOptions so;
    so.grains = o.grains;
    so.seed = o.seed;
    so.threads = o.threads;
    const model::Material mat = model::Material::niger_delta_sandstone();
    fmt::print("arenite bench: building the default clumped specimen ({} grains, seed {})\n",
               o.grains, o.seed);
    std::fflush(stdout);
    spec = sample::build_specimen(so, mat);
    description = fmt::format("default clumped specimen ({})", spec.geometry->describe());
  }
  const auto platens = spec.geometry->loading().platens;
  if (platens.size() < 2)
    throw InputError(fmt::format("bench: the specimen ({}) has no pair of loading platens",
                                 spec.geometry->describe()));
  BenchSpecimen b{spec.make_simulation(spec.material, eo),
                  description,
                  spec.bonds.size(),
                  spec.stats.coordination_number,
                  platen_wall(platens[0]),
                  platen_wall(platens[1])};
  // each platen touches the outermost sphere along its normal, as the lab tests place them
  for (model::PlaneWall* w : {&b.bottom, &b.top}) {
    double gap = std::numeric_limits<double>::infinity();
    const auto& x = b.sim.sphere_positions();
    const auto& r = b.sim.sphere_radii();
    for (std::size_t s = 0; s < x.size(); ++s)
      gap = std::min(gap, (x[s] - w->point).dot(w->normal) - r[s]);
    w->point += gap * w->normal;
  }
  return b;
}

int run_bench(BenchOptions o) {
  const bool clumped = o.clumped || !o.specimen_dir.empty();
  if (o.grains == 0) o.grains = clumped ? 4000 : 20000;
  if (o.grains < 100) throw InputError("bench: --grains must be at least 100");
  if (o.steps < 1) throw InputError("bench: --steps must be at least 1");
  if (o.threads < 1) throw InputError("bench: --threads must be at least 1");
  omp_set_num_threads(o.threads);
  engine::EngineOptions eo;
  eo.threads = o.threads;
  auto t0 = std::chrono::steady_clock::now();
  BenchSpecimen b = clumped ? clumped_bench_specimen(o, eo) : lattice_bench_specimen(o, eo);
  engine::Simulation& sim = b.sim;
  const std::size_t grains = sim.grain_count(), spheres = sim.sphere_count();
  sim.add_plane_wall(b.bottom);
  sim.add_plane_wall(b.top);
  sim.step();  // first neighbour build and time step
  const double gap = (b.top.point - b.bottom.point).dot(b.bottom.normal);
  // a quasi-static numerical loading rate (as in the lab tests): axial strain rate 1/s
  const double speed = 1.0 * gap;
  sim.plane_walls()[1].velocity = speed * b.top.normal;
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
  const double steps = static_cast<double>(o.steps);
  const double rate = static_cast<double>(grains) * steps / wall_s;
  const double sphere_rate = static_cast<double>(spheres) * steps / wall_s;
  const double mem_per_grain =
      static_cast<double>(sim.memory_bytes()) / static_cast<double>(grains);
  fmt::print(
      "arenite bench: {}, {} grains, {} spheres, {} bonds (coordination {:.2f}), {} steps, {} "
      "thread(s)\n",
      b.description, grains, spheres, b.bonds, b.coordination_number, o.steps, o.threads);
  fmt::print("  time step {:.3e} s, platen speed {:.3e} m/s, neighbour pairs {}, rebuilds {}\n",
             sim.timestep(), speed, sim.neighbour_pairs(), sim.neighbour_rebuilds() - rebuilds0);
  fmt::print("  top platen force {:.4g} N, contacts {}, cracks {}\n",
             sim.plane_walls()[1].normal_force(), sim.contact_count(), sim.cracks().size());
  fmt::print(
      "  build {:.2f} s, stepping {:.3f} s wall ({:.3f} s CPU), {:.1f} ns per grain-step, "
      "{:.1f} ns per sphere-step, {:.1f} CPU-ns per grain-step, memory {:.0f} bytes/grain\n",
      build_s, wall_s, cpu_s, 1e9 / rate, 1e9 / sphere_rate,
      1e9 * cpu_s / (static_cast<double>(grains) * steps), mem_per_grain);
  if (!o.json_out.empty()) {
    nlohmann::json j = {{"specimen", b.description},
                        {"grains", grains},
                        {"spheres", spheres},
                        {"steps", o.steps},
                        {"threads", o.threads},
                        {"bonds", b.bonds},
                        {"coordination_number", b.coordination_number},
                        {"particle_steps_per_s", rate},
                        {"spheres_per_s", sphere_rate},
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
  fmt::print(
      "particle_steps_per_s={:.6g} spheres_per_s={:.6g} grains={} spheres={} steps={} "
      "threads={}\n",
      rate, sphere_rate, grains, spheres, o.steps, o.threads);
  std::fflush(stdout);
  return 0;
}

}  // namespace

void register_bench_command(CLI::App& app, CommandRunner& runner) {
  auto opts = std::make_shared<BenchOptions>();
  auto* sub =
      app.add_subcommand("bench", "Engine throughput: a bonded block compressed between platens");
  auto* grains = sub->add_option("--grains", opts->grains,
                                 "number of grains (default 20000; 4000 with --clumped)")
                     ->check(CLI::Range(100, 50000000));
  sub->add_option("--steps", opts->steps, "timed steps")->check(CLI::Range(1, 100000000));
  sub->add_option("--threads", opts->threads, "OpenMP threads")->check(CLI::Range(1, 1024));
  sub->add_option("--seed", opts->seed, "random seed");
  sub->add_option("--json", opts->json_out, "also write the figures to this JSON file");
  auto* clumped = sub->add_flag(
      "--clumped", opts->clumped,
      "the builder's default clumped cylinder (the specimen arenite run makes) instead of the "
      "one-sphere lattice");
  sub->add_option("--specimen", opts->specimen_dir,
                  "a saved specimen directory (arenite sample --out DIR), between its own platens")
      ->check(CLI::ExistingDirectory)
      ->excludes(clumped)
      ->excludes(grains);
  sub->callback([opts, &runner] { runner = [opts] { return run_bench(*opts); }; });
}

ARENITE_COMMAND(register_bench_command);

}  // namespace arenite::cli
