// bench/kernels_bench.cpp — micro-benchmarks of the contact and bond kernels, the
// neighbour search and a whole step. Run: build/release/bench/arenite_microbench
#include <benchmark/benchmark.h>

#include <vector>

#include "arenite/engine/simulation.hpp"
#include "arenite/physics/contact_law.hpp"
#include "arenite/physics/parallel_bond_law.hpp"
#include "arenite/sample/lattice_pack.hpp"

namespace arenite::engine {
// Friend of Simulation: exposes the neighbour rebuild to the benchmark.
struct SimulationAccess {
  static void rebuild(Simulation& s) { s.rebuild_neighbours(); }
};
}  // namespace arenite::engine

namespace {
using arenite::Vec3;

void BM_ContactKernel(benchmark::State& state) {
  arenite::physics::LinearContact law{3e7, 1.2e7, 0.6, 0.0};
  std::vector<Vec3> shear(1024, Vec3(1e-3, 2e-3, 0.0));
  const Vec3 n = Vec3(1, 1, 1).normalized();
  double sink = 0.0;
  for (auto _ : state) {
    for (auto& s : shear) {
      const auto r = arenite::physics::linear_contact_step(law, n, 1e-6, Vec3(1e-3, -2e-3, 5e-4),
                                                           0.3, 1e-8, s);
      sink += r.normal_force;
    }
  }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations() * static_cast<long>(shear.size()));
}
BENCHMARK(BM_ContactKernel);

void BM_BondKernel(benchmark::State& state) {
  const auto sec = arenite::physics::BondSection::of_radius(5e-4);
  std::vector<arenite::physics::BondState> bonds(1024);
  const Vec3 n = Vec3(1, 2, 3).normalized();
  int broken = 0;
  for (auto _ : state) {
    for (auto& b : bonds) {
      arenite::physics::parallel_bond_advance(sec, 9.3e12, 3.7e12, n, Vec3(1e-4, 2e-4, -1e-4),
                                              Vec3(0.1, -0.2, 0.05), 0.01, 1e-8, b);
      broken += arenite::physics::bond_failure(sec, b, 120e6, 120e6);
    }
  }
  benchmark::DoNotOptimize(broken);
  state.SetItemsProcessed(state.iterations() * static_cast<long>(bonds.size()));
}
BENCHMARK(BM_BondKernel);

std::unique_ptr<arenite::engine::Simulation> make_block(std::size_t grains) {
  const arenite::model::Material material;
  arenite::sample::LatticePackOptions o;
  o.grains = grains;
  auto sim = std::make_unique<arenite::engine::Simulation>(
      arenite::sample::lattice_pack_specimen(material, o).make_simulation(material, {}));
  sim->step();
  return sim;
}

void BM_NeighbourRebuild(benchmark::State& state) {
  auto sim = make_block(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) arenite::engine::SimulationAccess::rebuild(*sim);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_NeighbourRebuild)->Arg(5000)->Arg(20000)->Unit(benchmark::kMillisecond);

void BM_Step(benchmark::State& state) {
  auto sim = make_block(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) sim->step();
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Step)->Arg(5000)->Arg(20000)->Arg(100000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
