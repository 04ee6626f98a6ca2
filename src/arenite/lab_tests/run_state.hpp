// lab_tests/run_state.hpp — everything a running `arenite run` holds besides the engine,
// as one plain struct that goes into the checkpoint's controller section.
//
// Promise: RunState holds which lab test runs (test.type), that test's own state as the
// bytes of its archive (lab_test.hpp), the facts about the specimen the summary reports,
// and the driver's output bookkeeping (VTK series, the checkpoint schedule), so that a run
// resumed from encode_run_state()'s bytes writes the same outputs, bit for bit, as the run
// that was never stopped. decode_run_state() refuses a truncated, inconsistent or foreign
// buffer with InputError (it never reads out of bounds), and a checkpoint written before
// the lab-test protocol (tag ARNRUN03) with a message saying so.
// Wall-clock quantities are not part of it: they differ between any two runs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "arenite/report/vtk_writer.hpp"

namespace arenite::lab_tests {

/// The ParaView time series written so far (the .pvd files list these entries).
struct VtkSeriesState {
  std::vector<report::PvdEntry> grains, bonds, cracks, walls;
  int frame = 0;
};

struct RunState {
  std::string test_type;                  ///< test.type of the run (the registry's word)
  std::vector<unsigned char> test_state;  ///< the lab test's archive (LabTest::archive)
  // the specimen as the summary reports it (a resumed run does not rebuild it)
  double specimen_porosity = 0.0;
  double specimen_coordination_number = 0.0;
  double specimen_radius_ratio = 0.0;
  std::vector<std::string> specimen_notes;
  std::string specimen_source;  ///< "built", "provided" or the specimen directory
  // outputs
  double next_vtk_loading_measure = 0.0;  ///< the next VTK frame at this loading measure
  VtkSeriesState vtk;
  // numerics
  std::uint64_t steps_at_test_start = 0;  ///< engine steps when the test loop began
  std::uint64_t checkpoint_interval_steps = 0;
  std::uint64_t next_checkpoint_step = 0;
};

std::vector<unsigned char> encode_run_state(const RunState& state);
/// `source_name` names the checkpoint in messages.
RunState decode_run_state(const std::vector<unsigned char>& bytes, const std::string& source_name);

}  // namespace arenite::lab_tests
