// tests/engine/checkpoint_file_test.cpp — a real engine state through the checkpoint file
// (io/checkpoint): a bonded, cracking specimen stepped, written to RUNDIR/checkpoints/,
// read back into a fresh, empty Simulation (another thread count) and stepped on, gives
// bitwise the same state as the run that never stopped; a corrupt file never reaches the
// engine. (The container's own tests are in tests/io/checkpoint_test.cpp; they live apart
// because test_io does not link the engine.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>
#include <string>

#include "arenite/io/checkpoint.hpp"
#include "arenite/io/errors.hpp"
#include "engine_test_util.hpp"

namespace arenite {
namespace {

namespace fs = std::filesystem;

std::unique_ptr<engine::Simulation> make_specimen(int threads) {
  model::Material mat;
  mat.bond_normal_strength_mean_pa = 2e6;
  engine::EngineOptions opt;
  opt.resort_every_rebuilds = 2;
  opt.threads = threads;
  auto sim = std::make_unique<engine::Simulation>(mat, opt);
  test::add_bonded_lattice(*sim, 5, 1e-3, 2e6, 1.0);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t g = 0; g < sim->grain_count(); ++g) {
    sim->set_grain_velocity(g, 0.02 * Vec3(u(rng), u(rng), u(rng)));
    sim->set_grain_angular_velocity(g, 20.0 * Vec3(u(rng), u(rng), u(rng)));
  }
  model::PlaneWall top;
  top.point = Vec3(0, 0, 9e-3);
  top.normal = -Vec3::UnitZ();
  top.velocity = Vec3(0, 0, -2.0);
  sim->add_plane_wall(top);
  return sim;
}

TEST(CheckpointFile, EngineRestoredFromTheFileStepsOnBitwiseIdentically) {
  const fs::path run_dir =
      fs::temp_directory_path() / ("arenite_ckpt_engine_" + std::to_string(::getpid()));
  fs::remove_all(run_dir);

  auto straight = make_specimen(2);
  straight->run(900);

  auto first = make_specimen(2);
  first->run(400);
  io::Checkpoint c;
  c.config_toml = "[test]\nkind = \"ucs\"\n";
  c.run_metadata_json = R"({"command":"run","threads":2,"step":400})";
  c.controller_state = {1, 2, 3, 4};
  c.engine_state = first->serialize();
  const fs::path file = io::checkpoint_path(run_dir, 400);
  io::write_checkpoint(file, c);
  first.reset();  // the writer is gone: only the file remains

  ASSERT_EQ(io::latest_valid_checkpoint(run_dir), file);
  const io::Checkpoint back = io::read_checkpoint(file);
  EXPECT_EQ(back, c);
  engine::EngineOptions other;
  other.threads = 1;  // results do not depend on the thread count
  engine::Simulation resumed(model::Material{}, other);  // empty: all comes from the file
  resumed.deserialize(back.engine_state.data(), back.engine_state.size());
  EXPECT_EQ(resumed.serialize(), c.engine_state);
  resumed.run(500);
  EXPECT_GT(straight->cracks().size(), 0u);  // the restored state includes broken bonds
  EXPECT_EQ(straight->serialize(), resumed.serialize());

  // one flipped bit in the engine state is caught by the file, not left to the engine
  std::string bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  bytes[bytes.size() - 100] ^= 0x08;
  { std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes; }
  try {
    (void)io::read_checkpoint(file);
    ADD_FAILURE() << "a corrupt engine state was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("checksum mismatch in section 'engine_state'"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(run_dir);
}

}  // namespace
}  // namespace arenite
