// lab_tests/run_state.cpp — see run_state.hpp. Layout: a 8-byte tag "ARNRUN02" then the
// fields in declaration order through io/binary_archive.hpp; the static_asserts stop the
// build when a struct gains a field that is not written here.
#include "arenite/lab_tests/run_state.hpp"

#include <fmt/format.h>

#include <cstring>

#include "arenite/io/binary_archive.hpp"
#include "arenite/io/errors.hpp"

namespace arenite::lab_tests {
namespace {

// 02: the compression test records whether its bonds were removed (skeleton check)
// 03: and how far into the current record interval it is (checkpoints between records)
constexpr char kTag[8] = {'A', 'R', 'N', 'R', 'U', 'N', '0', '3'};

static_assert(sizeof(SpecimenFrame) == 8 * sizeof(double),
              "SpecimenFrame changed: update run_state.cpp");
static_assert(sizeof(MembraneState) == 9 * 8, "MembraneState changed: update run_state.cpp");
static_assert(sizeof(measure::CurvePoint) == 11 * 8, "CurvePoint changed: update run_state.cpp");

template <class Ar>
void visit(Ar& ar, SpecimenFrame& f) {
  ar(f.axis_x_m);
  ar(f.axis_y_m);
  ar(f.radius_m);
  ar(f.bottom_z_m);
  ar(f.top_z_m);
  ar(f.area_m2);
  ar(f.mean_grain_diameter_m);
  ar(f.porosity);
}
template <class Ar>
void visit(Ar& ar, MembraneState& m) {
  ar(m.pressure_pa);
  ar(m.cell_size_m);
  ar(m.axis_x);
  ar(m.axis_y);
  ar(m.updates);
  ar(m.loaded_grains);
  ar(m.total_radial_force_n);
  ar(m.lateral_area_m2);
  ar(m.outer_radius_m);
}
template <class Ar>
void visit(Ar& ar, measure::CurvePoint& p) {
  ar(p.time_s);
  ar(p.step);
  ar(p.axial_strain);
  ar(p.lateral_strain);
  ar(p.volumetric_strain);
  ar(p.axial_stress_pa);
  ar(p.confining_stress_pa);
  ar(p.deviator_stress_pa);
  ar(p.cracks_tensile);
  ar(p.cracks_shear);
  ar(p.kinetic_energy_j);
}
template <class Ar>
void visit(Ar& ar, CompressionTestState& s) {
  ar(s.phase);
  visit(ar, s.frame);
  ar(s.top_platen);
  ar(s.bottom_platen);
  ar(s.has_cylinder);
  ar(s.cylinder);
  visit(ar, s.membrane);
  s.gauge.archive(ar);
  ar(s.strain_rate_per_s);
  ar(s.strain_rate_inertial_limit_per_s);
  ar(s.strain_rate_wave_limit_per_s);
  ar(s.reference_pressure_pa);
  ar(s.inertial_number_reference);
  ar(s.platen_speed_m_s);
  ar(s.steps_per_record);
  ar(s.record_steps_done);
  ar(s.consolidation_steps);
  ar(s.consolidation_converged);
  ar(s.bonds_removed);
  ar(s.gap_at_loading_start_m);
  ar(s.loading_start_step);
  ar(s.loading_start_time_s);
  std::uint64_t n = s.curve.size();
  ar(n);
  if constexpr (Ar::reading) {
    ar.check_count(n, sizeof(measure::CurvePoint));
    s.curve.resize(n);
  }
  for (auto& p : s.curve) visit(ar, p);
  ar(s.peak_index);
  ar(s.peak_deviator_pa);
  ar(s.stop_rule_armed);
  ar(s.stop_reason);
}
template <class Ar>
void visit(Ar& ar, report::PvdEntry& e) {
  ar(e.time);
  ar(e.part);
  ar(e.file);
}
template <class Ar>
void visit_entries(Ar& ar, std::vector<report::PvdEntry>& v) {
  std::uint64_t n = v.size();
  ar(n);
  if constexpr (Ar::reading) {
    ar.check_count(n, 20);
    v.resize(n);
  }
  for (auto& e : v) visit(ar, e);
}
template <class Ar>
void visit(Ar& ar, measure::SectionSnapshot& s) {
  ar(s.label);
  ar(s.time_s);
  ar(s.axial_strain);
  ar(s.axial_stress_pa);
  ar(s.x_m);
  ar(s.z_m);
  ar(s.vx_m_s);
  ar(s.vz_m_s);
  ar(s.speed_m_s);
  ar(s.ux_m);
  ar(s.uz_m);
  ar(s.displacement_m);
}
template <class Ar>
void visit(Ar& ar, RunLoopState& r) {
  visit(ar, r.test);
  ar(r.specimen_porosity);
  ar(r.specimen_coordination_number);
  ar(r.specimen_radius_ratio);
  ar(r.specimen_notes);
  ar(r.specimen_source);
  ar(r.reference_positions_by_id);
  ar(r.next_vtk_axial_strain);
  visit_entries(ar, r.vtk.grains);
  visit_entries(ar, r.vtk.bonds);
  visit_entries(ar, r.vtk.cracks);
  visit_entries(ar, r.vtk.walls);
  ar(r.vtk.frame);
  std::uint64_t n = r.snapshots.size();
  ar(n);
  if constexpr (Ar::reading) {
    ar.check_count(n, 12 * 8);
    r.snapshots.resize(n);
  }
  for (auto& s : r.snapshots) visit(ar, s);
  ar(r.snapshot_curve_index);
  ar(r.snapshot_stride);
  ar(r.snapshot_counter);
  ar(r.steps_at_test_start);
  ar(r.checkpoint_interval_steps);
  ar(r.next_checkpoint_step);
}

}  // namespace

std::vector<unsigned char> encode_run_state(const RunLoopState& state) {
  io::ArchiveWriter w;
  w.raw(kTag, sizeof kTag);
  RunLoopState copy =
      state;  // the visitor takes non-const references (one code path for both ways)
  visit(w, copy);
  return std::move(w.bytes);
}

RunLoopState decode_run_state(const std::vector<unsigned char>& bytes,
                              const std::string& source_name) {
  const std::string what = source_name + ": lab-test state";
  if (bytes.size() < sizeof kTag || std::memcmp(bytes.data(), kTag, sizeof kTag) != 0) {
    throw InputError(
        fmt::format("{} is not a lab-test controller state of this version (tag ARNRUN03 missing; "
                    "a checkpoint of an older arenite cannot be resumed by this one)",
                    what));
  }
  io::ArchiveReader r(bytes.data() + sizeof kTag, bytes.size() - sizeof kTag, what);
  RunLoopState s;
  visit(r, s);
  if (!r.done())
    throw InputError(fmt::format("{} has {} unexpected trailing bytes", what,
                                 bytes.size() - sizeof kTag - r.offset()));
  if (static_cast<unsigned>(s.test.phase) > static_cast<unsigned>(TestPhase::Done)) {
    throw InputError(fmt::format("{} is inconsistent: test phase {}", what,
                                 static_cast<unsigned>(s.test.phase)));
  }
  if (s.test.curve.empty() && s.test.phase != TestPhase::Consolidation) {
    throw InputError(fmt::format("{} is inconsistent: loading phase without curve points", what));
  }
  if (!s.test.curve.empty() && s.test.peak_index >= s.test.curve.size()) {
    throw InputError(fmt::format("{} is inconsistent: peak index {} beyond {} curve points", what,
                                 s.test.peak_index, s.test.curve.size()));
  }
  if (s.snapshot_curve_index.size() != s.snapshots.size() || s.snapshot_stride == 0) {
    throw InputError(fmt::format("{} is inconsistent: snapshot bookkeeping", what));
  }
  return s;
}

}  // namespace arenite::lab_tests
