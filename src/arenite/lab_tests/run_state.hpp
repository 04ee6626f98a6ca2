// lab_tests/run_state.hpp — everything a running `arenite run` holds besides the engine,
// as one plain struct that goes into the checkpoint's controller section.
//
// Promise: RunLoopState holds the lab-test controller state (CompressionTestState), the
// facts about the specimen the summary reports, and the output bookkeeping (reference
// positions for displacements, VTK series, section snapshots, the checkpoint schedule),
// so that a run resumed from encode_run_state()'s bytes writes the same outputs, bit for
// bit, as the run that was never stopped. decode_run_state() refuses a truncated,
// inconsistent or foreign buffer with InputError (it never reads out of bounds).
// Wall-clock quantities are not part of it: they differ between any two runs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "arenite/lab_tests/compression_test.hpp"
#include "arenite/measure/fields.hpp"
#include "arenite/report/vtk_writer.hpp"

namespace arenite::lab_tests {

/// The ParaView time series written so far (the .pvd files list these entries).
struct VtkSeriesState {
  std::vector<report::PvdEntry> grains, bonds, cracks, walls;
  int frame = 0;
};

struct RunLoopState {
  CompressionTestState test;
  // the specimen as the summary reports it (a resumed run does not rebuild it)
  double specimen_porosity = 0.0;
  double specimen_coordination_number = 0.0;
  double specimen_radius_ratio = 0.0;
  std::vector<std::string> specimen_notes;
  std::string specimen_source;  ///< "built", "provided" or the specimen directory
  // outputs
  std::vector<Vec3> reference_positions_by_id;  ///< at the start of axial loading
  double next_vtk_axial_strain = 0.0;
  VtkSeriesState vtk;
  std::vector<measure::SectionSnapshot> snapshots;  ///< at new stress maxima, thinned
  std::vector<std::uint64_t> snapshot_curve_index;
  std::uint64_t snapshot_stride = 1, snapshot_counter = 0;
  // numerics
  std::uint64_t steps_at_test_start = 0;  ///< engine steps when the test loop began
  std::uint64_t checkpoint_interval_steps = 0;
  std::uint64_t next_checkpoint_step = 0;
};

std::vector<unsigned char> encode_run_state(const RunLoopState& state);
/// `source_name` names the checkpoint in messages.
RunLoopState decode_run_state(const std::vector<unsigned char>& bytes,
                              const std::string& source_name);

}  // namespace arenite::lab_tests
