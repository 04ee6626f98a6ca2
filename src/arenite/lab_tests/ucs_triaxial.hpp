// lab_tests/ucs_triaxial.hpp — the UCS and triaxial compression tests as lab tests of the
// protocol (lab_test.hpp): test.type = "ucs" and "triaxial".
//
// Promise: the rows' [test] keys are the compression controller's options
// (compression.hpp: confinement, rate, stop rules, membrane, skeleton); parse refuses a
// UCS with confinement, a triaxial without, a skeleton check outside a triaxial, a rate
// too slow to finish. The test loads a cylinder (built, saved, or the lattice development
// cylinder); its curve is measure::curve_columns(); its state is the controller state
// plus the section snapshots taken at new stress maxima; summarize reduces the curve by
// the ISRM suggested methods (lab/isrm.hpp), fits the failure plane to the post-peak
// cracks, overlays and reduces a user's lab curve, and draws the stress–strain, strain,
// deviator, crack and mid-section plots.
#pragma once

#include "arenite/lab_tests/compression.hpp"
#include "arenite/lab_tests/lab_test.hpp"
#include "arenite/lab_tests/run_config.hpp"

namespace arenite::lab_tests {

LabTestType ucs_lab_test();
LabTestType triaxial_lab_test();

/// The compression options of a ucs or triaxial run (calibrate reads them); InputError
/// naming the config when the run is another test.
const CompressionTestOptions& compression_options(const RunInputs& in);

/// The cylinder a compression test loads: in.specimen_dir (must be a cylinder), the
/// builder's random packing, or the lattice development cylinder.
sample::Specimen make_cylinder_specimen(const RunInputs& in);

}  // namespace arenite::lab_tests
