// tests/lab_tests/run_state_test.cpp — the lab-test controller state round-trips exactly,
// and every truncation or corruption is refused with InputError (never a crash, never an
// allocation larger than the input: this also runs under ASan+UBSan).
#include "arenite/lab_tests/run_state.hpp"

#include <gtest/gtest.h>

#include <random>

#include "arenite/io/errors.hpp"

namespace arenite::lab_tests {
namespace {

RunLoopState sample_state() {
  RunLoopState r;
  r.test.phase = TestPhase::Loading;
  r.test.frame.radius_m = 0.019;
  r.test.frame.area_m2 = 1.134e-3;
  r.test.top_platen = 1;
  r.test.membrane.pressure_pa = 1e7;
  r.test.strain_rate_per_s = 1.9;
  for (int i = 0; i < 5; ++i) {
    measure::CurvePoint p;
    p.step = static_cast<std::uint64_t>(100 * i);
    p.axial_strain = 1e-4 * i;
    p.axial_stress_pa = 2e6 * i;
    p.cracks_tensile = static_cast<std::uint64_t>(i);
    r.test.curve.push_back(p);
  }
  r.test.peak_index = 4;
  r.test.stop_reason = "axial stress fell to 70 % of its peak";
  r.specimen_porosity = 0.22;
  r.specimen_notes = {"lattice stand-in", "seed 42"};
  r.specimen_source = "built";
  r.reference_positions_by_id = {Vec3(0, 0, 0.01), Vec3(0.001, 0.002, 0.03)};
  r.next_vtk_axial_strain = 0.002;
  r.vtk.grains = {{0.0, 0, "grains_0000.vtu"}, {1e-3, 0, "grains_0001.vtu"}};
  r.vtk.frame = 2;
  measure::SectionSnapshot s;
  s.label = "peak";
  s.x_m = {0.001, 0.002};
  s.z_m = {0.01, 0.02};
  s.vx_m_s = {1, 2};
  s.vz_m_s = {3, 4};
  s.speed_m_s = {5, 6};
  s.ux_m = {7, 8};
  s.uz_m = {9, 10};
  s.displacement_m = {11, 12};
  r.snapshots = {s};
  r.snapshot_curve_index = {4};
  r.checkpoint_interval_steps = 1000;
  r.next_checkpoint_step = 2000;
  return r;
}

TEST(RunState, RoundTripsBitwise) {
  const auto bytes = encode_run_state(sample_state());
  const RunLoopState back = decode_run_state(bytes, "test");
  EXPECT_EQ(encode_run_state(back), bytes);
  EXPECT_EQ(back.test.curve.size(), 5u);
  EXPECT_EQ(back.test.stop_reason, "axial stress fell to 70 % of its peak");
  EXPECT_EQ(back.snapshots.at(0).displacement_m.at(1), 12.0);
  EXPECT_EQ(back.reference_positions_by_id.at(1), Vec3(0.001, 0.002, 0.03));
  EXPECT_EQ(back.vtk.grains.at(1).file, "grains_0001.vtu");
}

TEST(RunState, EveryTruncationIsRefused) {
  const auto bytes = encode_run_state(sample_state());
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    std::vector<unsigned char> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_THROW(decode_run_state(cut, "cut"), InputError) << "length " << n;
  }
  auto longer = bytes;
  longer.push_back(0);
  EXPECT_THROW(decode_run_state(longer, "long"), InputError);
}

TEST(RunState, CorruptBytesAreRefusedOrDecodedNeverCrash) {
  const auto bytes = encode_run_state(sample_state());
  std::mt19937_64 rng(7);
  int refused = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    auto b = bytes;
    const std::size_t at = rng() % b.size();
    b[at] = static_cast<unsigned char>(rng());
    if (trial % 3 == 0) b[(at + 7) % b.size()] = 0xff;  // huge counts
    try {
      (void)decode_run_state(b, "corrupt");
    } catch (const InputError&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 0);
  std::vector<unsigned char> foreign(bytes.size(), 0x41);
  try {
    decode_run_state(foreign, "foreign.arck");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("foreign.arck"), std::string::npos);
  }
}

}  // namespace
}  // namespace arenite::lab_tests
