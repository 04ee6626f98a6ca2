// lab_tests/compression.hpp — the virtual UCS and triaxial compression tests on a
// cylinder between two rigid platens (DESIGN §2.4–2.6; ISRM suggested methods).
//
// Promise:
//   UCS: the platens close at a constant axial strain rate (each moves at ε̇·L0/2) until
//     the axial stress has fallen to `stop_stress_fraction` of the peak (default 0.7).
//   Triaxial: isotropic consolidation to σ3 (membrane pressure on the outer grains, and
//     both platens servo-controlled to σ3·A0) until both platen stresses are within
//     `consolidation_tolerance` of σ3 and the platens have stopped; then axial loading at
//     a constant rate with σ3 held by the flexible membrane (or a rigid servo-controlled
//     cylinder, `confinement = servo_cylinder`), until the deviator stress has fallen to
//     the stop fraction of its peak.
//   Both: also stop at `max_axial_strain`, `post_peak_axial_strain` past the peak, or
//     `max_steps`; the stress-drop rule arms once the peak exceeds `peak_guard_fraction`
//     of the mean bond tensile strength (so noise during platen seating cannot stop a run).
//   Loading rate: given, or chosen as the smaller of (a) the rate whose inertial number
//     I = ε̇·d·√(ρ/p_ref) equals `max_inertial_number` at p_ref = σ3 + σ̄c/3 and (b) the
//     rate that takes `wave_transits_to_peak` elastic-wave transits of the specimen height
//     (c = √(E/ρ_bulk)) to reach the strain σ̄c/E. The state records the rate and I.
//   Measurements per record (every `record_every_axial_strain` of axial strain): a
//     measure::CurvePoint (strains from the platen gap and the mid-height lateral gauge,
//     σ1 from the platen forces over the initial area A0, σ3, q, crack counts).
// All run state is the Simulation plus CompressionTestState (plain values, no statics),
// and advancing is deterministic, so a run can be checkpointed and resumed bitwise.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "arenite/engine/simulation.hpp"
#include "arenite/lab_tests/membrane.hpp"
#include "arenite/measure/compression_curve.hpp"
#include "arenite/measure/strain_gauges.hpp"

namespace arenite::lab_tests {

enum class TestKind : std::uint8_t { Ucs = 0, Triaxial = 1 };
enum class Confinement : std::uint8_t { Membrane = 0, ServoCylinder = 1 };
enum class TestPhase : std::uint8_t { Consolidation = 0, Loading = 1, Done = 2 };

struct CompressionTestOptions {
  TestKind kind = TestKind::Ucs;
  double confining_pressure_pa = 0.0;
  Confinement confinement = Confinement::Membrane;
  double axial_strain_rate_per_s = 0.0;  ///< 0 = automatic (see header)
  /// 2e-4 and 50: twice the rate of 1e-4 and 100 moved the 1 000-grain UCS peak by +1.0 %
  /// (K = 2.5) and +1.5 % (K = 1), E by +0.6 % (docs/lab-tests.md, "Loading rate")
  double max_inertial_number = 2e-4;
  double wave_transits_to_peak = 50.0;
  double stop_stress_fraction = 0.7;
  double peak_guard_fraction = 0.05;
  double max_axial_strain = 0.03;
  double post_peak_axial_strain = 0.01;  ///< 0 = off
  double record_every_axial_strain = 2e-5;
  std::uint64_t max_steps = 0;  ///< 0 = no cap
  double consolidation_tolerance = 0.02;
  std::uint64_t max_consolidation_steps = 400000;
  int membrane_update_steps = 10;
  double membrane_cell_diameters = 1.0;  ///< membrane cell size in mean grain diameters
  double platen_friction_coefficient = 0.0;
  double gauge_half_height_fraction = 0.1;  ///< lateral gauge band: ±fraction·L0 about mid-height
  /// Triaxial: the uncemented-skeleton check. Once consolidated to σ3, every bond is
  /// removed, the specimen is consolidated again, then loaded: the grains' own mobilised
  /// friction angle (docs/lab-tests.md, "The uncemented skeleton").
  bool skeleton = false;
};

/// Geometry of the specimen at the start (from the grains themselves).
struct SpecimenFrame {
  double axis_x_m = 0.0, axis_y_m = 0.0;
  double radius_m = 0.0;  ///< outermost radial extent of the grains
  double bottom_z_m = 0.0, top_z_m = 0.0;
  double area_m2 = 0.0;  ///< π R²
  double mean_grain_diameter_m = 0.0;
  double porosity = 0.0;
};
SpecimenFrame measure_frame(const engine::Simulation& sim, double porosity);

struct CompressionTestState {
  TestPhase phase = TestPhase::Consolidation;
  SpecimenFrame frame;
  std::size_t top_platen = 0, bottom_platen = 0;  ///< plane wall indices
  bool has_cylinder = false;
  std::size_t cylinder = 0;
  MembraneState membrane;
  measure::LateralGauge gauge;
  // rate
  double strain_rate_per_s = 0.0;
  double strain_rate_inertial_limit_per_s = 0.0;
  double strain_rate_wave_limit_per_s = 0.0;
  double reference_pressure_pa = 0.0;
  double inertial_number_reference = 0.0;  ///< at p_ref
  double platen_speed_m_s = 0.0;
  std::uint64_t steps_per_record = 1;
  std::uint64_t record_steps_done = 0;  ///< steps of the current record interval already run
  // consolidation
  std::uint64_t consolidation_steps = 0;
  bool consolidation_converged = false;
  bool bonds_removed = false;  ///< skeleton check: the bonds are gone
  // loading
  double gap_at_loading_start_m = 0.0;
  std::uint64_t loading_start_step = 0;
  double loading_start_time_s = 0.0;
  std::vector<measure::CurvePoint> curve;
  std::size_t peak_index = 0;
  double peak_deviator_pa = 0.0;
  bool stop_rule_armed = false;
  std::string stop_reason;
};

struct CompressionTestObserver {
  std::function<void(const engine::Simulation&, const CompressionTestState&)>
      on_consolidation_chunk;
  std::function<void(const engine::Simulation&, const CompressionTestState&)> on_loading_start;
  std::function<void(const engine::Simulation&, const CompressionTestState&,
                     const measure::CurvePoint&)>
      on_record;
};

/// Adds the platens (and cylinder) to `sim`, takes the first step to fix the time step and
/// chooses the loading rate. Throws std::invalid_argument for impossible options.
CompressionTestState start_compression_test(engine::Simulation& sim,
                                            const CompressionTestOptions& options, double porosity);
/// Advances by one record interval (or one consolidation chunk), or by at most
/// `step_budget` loading steps of it (the caller's signal and timed-checkpoint checks run
/// between calls however long a record interval is; the steps and records, hence the bits,
/// do not depend on the budget); false once done. The loading stops exactly at
/// options.max_steps loading steps, with a record there.
bool advance_compression_test(engine::Simulation& sim, CompressionTestState& state,
                              const CompressionTestOptions& options,
                              const CompressionTestObserver& observer,
                              std::uint64_t step_budget = UINT64_MAX);
/// Runs to the end.
void run_compression_test(engine::Simulation& sim, CompressionTestState& state,
                          const CompressionTestOptions& options,
                          const CompressionTestObserver& observer);

/// Whether the recorded curve shows a peak: the deviator stress after it has fallen below
/// `stop_stress_fraction` of it, or the axial strain has gone `post_peak_axial_strain` past
/// it. A run stopped by `max_axial_strain` or `max_steps` while still hardening has no peak:
/// its "peak" values are the last recorded ones, a lower bound of the strength.
bool peak_reached(const CompressionTestState& state, const CompressionTestOptions& options);

/// Mobilised friction angle φ = asin((σ1/σ3 − 1)/(σ1/σ3 + 1)) of a curve point (triaxial,
/// σ3 > 0; degrees; docs/lab-tests.md). NaN when σ3 ≤ 0.
double mobilised_friction_angle_deg(const measure::CurvePoint& p);

/// Inertial number at the peak of a finished test (mean stress at the peak).
double inertial_number_at_peak(const CompressionTestState& state, double density_kg_m3);

const char* to_string(TestKind k);
const char* to_string(Confinement c);

}  // namespace arenite::lab_tests
