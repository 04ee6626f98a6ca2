// lab_tests/vnotch.hpp — the virtual V-notch line-loading test with photo-stress
// analysis (issue 7; the paper's Figs. 1, 3, 4, 5, 8; docs/vnotch.md).
//
// Promise:
//   Loading: a V-notch block (sample::VNotchBlock: the lattice stand-in or a saved
//     builder specimen of geometry vnotch) rests with its two top shoulders against a
//     fixed rigid platen; a rigid indenter — the specimen's bottom-layer grains within
//     ±width/2 of x = 0, across the whole thickness, moved kinematically — pushes +z at a
//     constant speed (given, or automatic: the speed that takes `wave_transits_to_peak`
//     elastic-wave transits of the height to reach the displacement σ̄c/E·H; ramped up
//     linearly over ten transits) until the load P has fallen to `stop_load_fraction` of its
//     peak (armed once the peak exceeds peak_guard_fraction·σ̄c·t·d, a bond has broken and
//     the ramp is over), or the displacement / step cap. P is the mean of the indenter load
//     and the platen reaction.
//   State: everything above and below lives in one plain struct visited by the archive
//     (the face stages included), so a V-notch run checkpoints and resumes bitwise like
//     any other lab test; a record interval may be cut by the driver's step budget.
//   Records (curve.csv, appended during the run): indenter displacement, indenter load,
//     platen reaction, cracks. At every new load maximum the front-face layer (grain
//     centres within surface_layer_diameters·d of y = −t/2) is captured: positions,
//     Love–Weber stresses, displacements.
//   PSA (after the run, once the ultimate load Pu is known): at each requested P/Pu the
//     captured stage nearest in load is smoothed onto the x–z grid and turned into the
//     coating fields (measure/photo_stress_field.hpp); CSV grids and PNG maps
//     (report/psa_maps.hpp); the ⊥ and ∥ points of interest found near the notch tip
//     (within poi_search_radius, at least d/2 from the face's edges) on the reference map:
//     the largest and smallest γ0 (or, with poi_component = gamma45, of γxz) and
//     tracked over `psa_steps` load steps up to psa_max_load_fraction (retardation at the point;
//     grain displacement = kernel-weighted mean displacement of the face grains around the point,
//     projected on the point's major principal direction), written as DIR/psa/psa_load_steps.csv
//     (the columns `arenite lab` reads) with DIR/psa/lab.toml; K0 is also reduced in-run by
//     lab::reduce_photo_stress and put in summary.json; the crack path against the maximum-shear
//     ridge of the verge-of- failure map (mean distance in grain diameters).
// Bad configuration values throw InputError (exit 2) in parse_vnotch_inputs, before any
// output exists.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "arenite/io/config.hpp"
#include "arenite/lab_tests/lab_test.hpp"
#include "arenite/lab_tests/run_config.hpp"
#include "arenite/sample/geometry.hpp"

namespace arenite::lab_tests {

struct VNotchTestOptions {
  double indenter_speed_m_s = 0.0;  ///< 0 = automatic
  double wave_transits_to_peak = 100.0;
  double indenter_width_diameters = 2.0;
  double stop_load_fraction = 0.5;
  double peak_guard_fraction = 0.02;
  double max_displacement_m = 0.0;  ///< 0 = 5 % of the block height
  std::uint64_t max_steps = 0;      ///< 0 = no cap
  int records_to_peak = 400;        ///< record interval = (σ̄c/E·H)/records_to_peak
  double platen_friction_coefficient = 0.0;
  // photo-stress analysis
  std::vector<double> map_load_fractions{0.25, 0.5, 0.75, 0.95};
  int psa_steps = 10;
  double psa_max_load_fraction = 0.5;
  double poi_reference_load_fraction = 0.5;
  std::string poi_component =
      "gamma0";  ///< gamma0 (⊥ = max, ∥ = min of εzz − εxx), gamma45 (of γxz) or orthogonal
  std::string psa_displacement = "absolute";
  std::string loading = "shoulder_platen";  ///< or edge_supports (three-point bending)  ///<
                                            ///< absolute or relative (strain × grain size)
  double poi_search_radius_m = 0.006;
  double coating_thickness_m = 300e-6;
  double coating_thickness_sd_m = 20e-6;
  double strain_optic_coefficient = 0.06;
  double grid_spacing_m = 0.0;  ///< 0 = a quarter of the mean grain diameter
  double smoothing_width_diameters = 1.0;
  double surface_layer_diameters = 2.5;
};

struct VNotchInputs {
  VNotchTestOptions test;
  sample::VNotchBlockDimensions block;
};

/// The registration row (lab_test_registry.cpp).
LabTestType vnotch_lab_test();

/// Keys added to [test] by the V-notch test (the block's keys are the [sample] schema's:
/// width_mm, block_height_mm, thickness_mm, notch_angle_deg, notch_depth_mm).
std::vector<io::KeySpec> vnotch_test_keys();
/// Reads and checks the V-notch keys of a validated run config (InputError naming the key).
VNotchInputs parse_vnotch_inputs(const io::Config& cfg, const std::filesystem::path& file);
/// The V-notch options of a vnotch run; InputError when the run is another test.
const VNotchInputs& vnotch_inputs(const RunInputs& in);

/// The specimen: in.specimen_dir (must be a vnotch block) or the lattice stand-in.
sample::Specimen make_vnotch_specimen(const RunInputs& in, const VNotchInputs& v);

}  // namespace arenite::lab_tests
