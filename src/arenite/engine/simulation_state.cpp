// engine/simulation_state.cpp — the engine's complete state as bytes, for checkpoints.
//
// Promise: serialize() writes every member the next step depends on, field by field (no
// padding bytes, so equal states give equal bytes), and deserialize() reads them back
// with bounds checks, refusing a truncated or inconsistent buffer with InputError. The
// checkpoint file format (magic, version, checksum) is io/checkpoint's job.
#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <type_traits>

#include "arenite/engine/simulation.hpp"
#include "arenite/io/binary_archive.hpp"
#include "arenite/io/errors.hpp"

namespace arenite::engine {
namespace {

using Writer = io::ArchiveWriter;

class Reader : public io::ArchiveReader {
 public:
  Reader(const unsigned char* d, std::size_t n) : io::ArchiveReader(d, n, "engine state") {}
};

// Structs with padding are written field by field.
template <class Ar>
void visit(Ar& ar, physics::BondState& s) {
  ar(s.normal_force);
  ar(s.shear_force);
  ar(s.twist_moment);
  ar(s.bending_moment);
}
template <class Ar>
void visit(Ar& ar, CrackEvent& c) {
  ar(c.time_s);
  ar(c.step);
  ar(c.bond);
  ar(c.grain_a);
  ar(c.grain_b);
  ar(c.position);
  ar(c.normal);
  auto mode = static_cast<std::uint8_t>(c.mode);
  ar(mode);
  c.mode = static_cast<CrackMode>(mode);
  ar(c.tensile_stress_pa);
  ar(c.shear_stress_pa);
  ar(c.radius_m);
}
template <class Ar>
void visit(Ar& ar, model::ServoControl& s) {
  ar(s.enabled);
  ar(s.target);
  ar(s.gain);
  ar(s.max_speed_m_s);
  ar(s.relaxation);
}
template <class Ar>
void visit(Ar& ar, model::PlaneWall& w) {
  ar(w.name);
  ar(w.point);
  ar(w.normal);
  ar(w.velocity);
  ar(w.friction_coefficient);
  visit(ar, w.servo);
  ar(w.force_on_wall);
  ar(w.contacts);
  ar(w.contact_stiffness_sum);
  ar(w.displacement);
}
template <class Ar>
void visit(Ar& ar, model::CylinderWall& w) {
  ar(w.name);
  ar(w.axis_point);
  ar(w.axis);
  ar(w.radius_m);
  ar(w.height_m);
  ar(w.radial_velocity_m_s);
  ar(w.friction_coefficient);
  visit(ar, w.servo);
  ar(w.radial_force_n);
  ar(w.contacts);
  ar(w.contact_stiffness_sum);
}
template <class Ar>
void visit(Ar& ar, EnergyBudget& e) {
  ar(e.boundary_work);
  ar(e.kinetic);
  ar(e.contact_strain);
  ar(e.bond_strain);
  ar(e.friction);
  ar(e.dashpot);
  ar(e.local_damping);
  ar(e.bond_breakage);
  ar(e.initial);
}
template <class Ar>
void visit(Ar& ar, model::Material& m) {
  // The name, then model::material_fields() in order: a new Material field changes this
  // layout (bump the engine state format).
  ar(m.name);
  for (const auto& field : model::material_fields()) ar(m.*field.field);
}
template <class Ar>
void visit(Ar& ar, EngineOptions& o) {
  ar(o.timestep_safety);
  ar(o.fixed_timestep_s);
  ar(o.skin_fraction);
  ar(o.resort_every_rebuilds);
  ar(o.track_energy);
  ar(o.max_overlap_fraction);
  ar(o.check_every_steps);
  ar(o.gravity);
  ar(o.density_scaling);
}
template <class Ar, class T>
void visit_each(Ar& ar, std::vector<T>& v) {
  std::uint64_t n = v.size();
  ar(n);
  if constexpr (Ar::reading) v.resize(n);
  for (auto& x : v) visit(ar, x);
}

}  // namespace

template <class Archive>
void Simulation::visit_state(Archive& ar) {
  // "ARNS" + layout: 1 had per-pair force and two torques; 2 keeps one side's force and
  // the other side's torque (the owner sums its side in the interaction loop); 3 drops
  // the per-bond radius and stiffnesses (functions of the two spheres' radii); 4 keeps the
  // other side's outputs in the order that grain sums them (slots); 5 adds each pair's
  // reference overlap δ⁰ and each bond's radius; 6 adds the material's bond friction
  // angle and moment contribution factor
  constexpr std::uint32_t kMagic = 0x41524e53, kLayout = 6;
  std::uint32_t magic = kMagic, layout = kLayout;
  ar(magic);
  if (Archive::reading && magic != kMagic) {
    throw InputError("engine state: wrong layout marker (not an Arenite engine state)");
  }
  ar(layout);
  if (Archive::reading && layout != kLayout) {
    throw InputError(
        fmt::format("engine state layout {} (this build reads layout {}): the "
                    "checkpoint was written by another version of Arenite",
                    layout, kLayout));
  }
  visit(ar, material_);
  visit(ar, options_);
  ar(dt_);
  ar(time_);
  ar(steps_);
  ar(dt_set_);
  ar(grain_pos_);
  ar(grain_vel_);
  ar(grain_angvel_);
  ar(grain_angmom_);
  ar(grain_force_);
  ar(grain_torque_);
  ar(grain_fext_);
  ar(grain_inertia_);
  ar(grain_pos0_);
  ar(grain_q_);
  ar(grain_mass_);
  ar(grain_first_sphere_);
  ar(grain_nsph_);
  ar(grain_id_);
  ar(grain_fixed_);
  ar(sphere_pos_);
  ar(sphere_offset_);
  ar(sphere_ref_pos_);
  ar(sphere_rad_);
  ar(sphere_grain_);
  ar(min_radius_);
  ar(max_radius_);
  ar(all_single_spheres_);
  ar(pair_a_);
  ar(pair_b_);
  ar(pair_shear_);
  ar(pair_ref_overlap_);
  ar(pair_other_);
  ar(pair_fn_);
  ar(pair_live_);
  ar(skin_);
  ar(rebuilds_);
  ar(domain_lo_);
  ar(domain_hi_);
  ar(bond_id_);
  ar(bond_a_);
  ar(bond_b_);
  ar(bond_intact_);
  ar(bond_sigma_c_);
  ar(bond_tau_c_);
  ar(bond_radius_);
  visit_each(ar, bond_state_);
  ar(bond_other_);
  ar(intact_bonds_);
  ar(pair_owner_start_);
  ar(pair_csr_start_);
  ar(pair_slot_);
  ar(bond_owner_start_);
  ar(bond_csr_start_);
  ar(bond_slot_);
  visit_each(ar, planes_);
  visit_each(ar, cylinders_);
  std::uint64_t nwc = wall_contacts_.size();
  ar(nwc);
  if (Archive::reading) wall_contacts_.resize(nwc);
  for (auto& c : wall_contacts_) {
    ar(c.wall);
    ar(c.sphere);
    ar(c.shear);
    ar(c.force);
    ar(c.point);
    ar(c.kn);
    ar(c.touching);
  }
  ar(wall_motion_since_rebuild_);
  visit_each(ar, cracks_);
  visit(ar, energy_);
  ar(energy_started_);
  ar(max_overlap_ratio_);
  ar(max_overlap_pair_);
  ar(max_sphere_motion_);
}

std::vector<unsigned char> Simulation::serialize() const {
  Writer w;
  const_cast<Simulation*>(this)->visit_state(w);  // the writer only reads the members
  return std::move(w.bytes);
}

void Simulation::deserialize(const unsigned char* data, std::size_t size) {
  const int threads = options_.threads;
  Reader r(data, size);
  visit_state(r);
  options_.threads = threads;
  if (!r.done()) {
    throw InputError(
        fmt::format("engine state has {} unexpected trailing bytes", size - r.offset()));
  }
  const std::size_t ng = grain_pos_.size(), ns = sphere_pos_.size(), nb = bond_a_.size(),
                    np = pair_a_.size();
  auto same = [](std::size_t a, std::size_t b) { return a == b; };
  bool ok = same(grain_vel_.size(), ng) && same(grain_angvel_.size(), ng) &&
            same(grain_angmom_.size(), ng) && same(grain_q_.size(), ng) &&
            same(grain_mass_.size(), ng) && same(grain_first_sphere_.size(), ng) &&
            same(grain_nsph_.size(), ng) && same(grain_id_.size(), ng) &&
            same(grain_fixed_.size(), ng) && same(grain_force_.size(), ng) &&
            same(grain_torque_.size(), ng) && same(grain_fext_.size(), ng) &&
            same(grain_inertia_.size(), ng) && same(grain_pos0_.size(), ng) &&
            same(sphere_offset_.size(), ns) && same(sphere_ref_pos_.size(), ns) &&
            same(sphere_rad_.size(), ns) && same(sphere_grain_.size(), ns) &&
            same(pair_b_.size(), np) && same(pair_shear_.size(), np) &&
            same(pair_ref_overlap_.size(), np) && same(bond_radius_.size(), nb) &&
            same(pair_other_.size(), 2 * np) && same(pair_live_.size(), np) &&
            same(pair_fn_.size(), np) && same(bond_b_.size(), nb) && same(bond_id_.size(), nb) &&
            same(bond_intact_.size(), nb) && same(bond_sigma_c_.size(), nb) &&
            same(bond_tau_c_.size(), nb) && same(bond_state_.size(), nb) &&
            same(bond_other_.size(), 2 * nb) && same(bond_slot_.size(), nb);
  for (std::size_t i = 0; ok && i < ns; ++i) ok = sphere_grain_[i] < ng;
  for (std::size_t k = 0; ok && k < nb; ++k) ok = bond_a_[k] < ns && bond_b_[k] < ns;
  for (std::size_t k = 0; ok && k < np; ++k) ok = pair_a_[k] < ns && pair_b_[k] < ns;
  for (std::size_t g = 0; ok && g < ng; ++g) ok = grain_first_sphere_[g] + grain_nsph_[g] <= ns;
  for (const auto& c : wall_contacts_)
    ok = ok && c.sphere < ns && c.wall < planes_.size() + cylinders_.size();
  ok = ok && wall_motion_since_rebuild_.size() == planes_.size() + cylinders_.size();
  // slots: one per interaction, inside the outputs; the per-grain slot ranges cover them
  auto slots_ok = [&](const std::vector<std::uint32_t>& start,
                      const std::vector<std::uint32_t>& slot, std::size_t n) {
    if (slot.size() != n && !(slot.empty() && start.empty())) return false;
    for (auto e : slot)
      if (e >= n) return false;
    if (start.empty()) return true;
    if (start.size() != ng + 1 || start.front() != 0 || start.back() != n) return false;
    for (std::size_t g = 0; g < ng; ++g)
      if (start[g] > start[g + 1]) return false;
    return true;
  };
  // owned ranges: ascending, covering every interaction, each interaction owned by the
  // grain of its lower sphere
  auto owner_ok = [&](const std::vector<std::uint32_t>& start, const std::vector<std::uint32_t>& a,
                      const std::vector<std::uint32_t>& b) {
    if (start.empty()) return true;
    if (start.size() != ng + 1 || start.front() != 0 || start.back() != a.size()) return false;
    for (std::size_t g = 0; g < ng; ++g) {
      if (start[g] > start[g + 1]) return false;
      for (std::uint32_t k = start[g]; k < start[g + 1]; ++k)
        if (sphere_grain_[std::min(a[k], b[k])] != g) return false;
    }
    return true;
  };
  ok = ok && slots_ok(pair_csr_start_, pair_slot_, np) &&
       slots_ok(bond_csr_start_, bond_slot_, nb) && owner_ok(pair_owner_start_, pair_a_, pair_b_) &&
       owner_ok(bond_owner_start_, bond_a_, bond_b_) &&
       pair_owner_start_.empty() == pair_csr_start_.empty() &&
       bond_owner_start_.empty() == bond_csr_start_.empty();
  bond_broke_.assign(nb, 0);
  kin_stale_ = true;
  huge_pages_ = false;
  if (!ok) throw InputError("engine state is inconsistent (array sizes or indices do not match)");
  // the laws interpret the restored material (a law set by set_contact_law is not state)
  contact_law_ = physics::LinearContactLaw(material_);
  bond_law_ = physics::ParallelBondLaw(material_);
}

}  // namespace arenite::engine
