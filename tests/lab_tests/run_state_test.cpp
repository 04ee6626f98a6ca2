// tests/lab_tests/run_state_test.cpp — the run driver's checkpointed state round-trips exactly,
// and every truncation or corruption is refused with InputError (never a crash, never an
// allocation larger than the input: this also runs under ASan+UBSan).
#include "arenite/lab_tests/run_state.hpp"

#include <gtest/gtest.h>

#include <random>

#include "arenite/io/errors.hpp"

namespace arenite::lab_tests {
namespace {

RunState sample_state() {
  RunState r;
  r.test_type = "ucs";
  r.test_state = {1, 2, 3, 250, 0, 7};
  r.specimen_porosity = 0.22;
  r.specimen_notes = {"lattice stand-in", "seed 42"};
  r.specimen_source = "built";
  r.next_vtk_loading_measure = 0.002;
  r.vtk.grains = {{0.0, 0, "grains_0000.vtu"}, {1e-3, 0, "grains_0001.vtu"}};
  r.vtk.frame = 2;
  r.checkpoint_interval_steps = 1000;
  r.next_checkpoint_step = 2000;
  return r;
}

TEST(RunState, RoundTripsBitwise) {
  const auto bytes = encode_run_state(sample_state());
  const RunState back = decode_run_state(bytes, "test");
  EXPECT_EQ(encode_run_state(back), bytes);
  EXPECT_EQ(back.test_type, "ucs");
  EXPECT_EQ(back.test_state, sample_state().test_state);
  EXPECT_EQ(back.vtk.grains.at(1).file, "grains_0001.vtu");
}

TEST(RunState, ACheckpointFromBeforeTheProtocolIsRefusedSayingSo) {
  auto bytes = encode_run_state(sample_state());
  bytes[7] = '3';  // the tag of the compression-only state (ARNRUN03)
  try {
    decode_run_state(bytes, "old.arck");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("before the lab-test protocol"), std::string::npos)
        << e.what();
  }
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
