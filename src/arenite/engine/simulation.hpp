// engine/simulation.hpp — the bonded-particle DEM engine.
//
// Promise: a Simulation holds rigid grains (clumps of one or more spheres), their
// contacts, parallel bonds and walls, and advances them with a central-difference scheme
// (translation; rotation in each clump's principal frame) with local non-viscous damping.
// It knows nothing of lab tests: controllers move walls and set external forces between
// steps, observers read the state. Results are bitwise identical for any thread count:
// interaction forces are computed per interaction and summed per grain in a fixed order,
// and every reduction uses fixed chunks. Numerical trouble (NaN, runaway kinetic energy,
// excessive overlap, a grain leaving the domain) throws InstabilityError naming the grain
// or interaction, the likely cause and the remedy. Bad arguments throw
// std::invalid_argument.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "arenite/engine/grain_kin.hpp"
#include "arenite/engine/parallel.hpp"
#include "arenite/math/vec.hpp"
#include "arenite/model/material.hpp"
#include "arenite/model/walls.hpp"
#include "arenite/physics/contact_law.hpp"
#include "arenite/physics/parallel_bond_law.hpp"

namespace arenite::engine {

/// One member sphere of a grain, in the grain's principal frame (COM at origin).
struct SphereSpec {
  Vec3 offset = Vec3::Zero();
  double radius = 0.0;
};

struct GrainSpec {
  Vec3 position = Vec3::Zero();  ///< centre of mass
  Quat orientation = Quat::Identity();
  Vec3 velocity = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();  ///< world frame
  double mass = 0.0;
  Vec3 principal_inertia = Vec3::Zero();  ///< about the principal axes (body frame)
  std::vector<SphereSpec> spheres;        ///< at least one
  bool fixed = false;                     ///< neither translates nor rotates (held by the test)
};

/// A single sphere grain of density ρ.
GrainSpec sphere_grain(const Vec3& position, double radius, double density_kg_m3);

enum class CrackMode : std::uint8_t { Tensile = 0, Shear = 1 };

/// A broken bond: one micro-crack.
struct CrackEvent {
  double time_s = 0.0;
  std::uint64_t step = 0;
  std::uint32_t bond = 0;                  ///< stable bond id (its creation index)
  std::uint32_t grain_a = 0, grain_b = 0;  ///< stable grain ids
  Vec3 position = Vec3::Zero();            ///< bond centre
  Vec3 normal = Vec3::Zero();              ///< bond axis (crack plane normal)
  CrackMode mode = CrackMode::Tensile;
  double tensile_stress_pa = 0.0;  ///< σ̄ at break
  double shear_stress_pa = 0.0;    ///< τ̄ at break
  double radius_m = 0.0;           ///< bond radius (crack size)
};

/// Cumulative energy terms, J. boundary_work = kinetic + strain (contacts + bonds) +
/// friction + dashpot + local damping + bond_breakage (released) − initial energy.
struct EnergyBudget {
  double boundary_work = 0.0;   ///< done on the grains by walls and external forces
  double kinetic = 0.0;         ///< current (translational + rotational)
  double contact_strain = 0.0;  ///< current
  double bond_strain = 0.0;     ///< current (computed when the budget is read)
  double friction = 0.0;        ///< dissipated by slip
  double dashpot = 0.0;         ///< dissipated by contact dashpots
  double local_damping = 0.0;   ///< dissipated by local damping
  double bond_breakage = 0.0;   ///< strain energy of bonds when they broke
  double initial = 0.0;         ///< kinetic + strain when tracking started
  double stored() const { return kinetic + contact_strain + bond_strain; }
  double dissipated() const { return friction + dashpot + local_damping + bond_breakage; }
  /// (stored + dissipated − initial − boundary work) / max(|boundary work|, stored, tiny)
  double closure_error() const;
};

struct EngineOptions {
  double timestep_safety = 0.3;    ///< dt = safety × min sqrt(m/k) over grains
  double fixed_timestep_s = 0.0;   ///< > 0: use this dt instead of the estimate
  double skin_fraction = 0.3;      ///< Verlet skin = fraction × smallest sphere radius
  int resort_every_rebuilds = 25;  ///< spatial (Morton) re-sort period, 0 = never
  int threads = 0;                 ///< OpenMP threads, 0 = keep the runtime's default
  bool track_energy = true;
  double max_overlap_fraction = 0.5;  ///< overlap / smaller radius that means instability
  int check_every_steps = 100;        ///< instability checks
  Vec3 gravity = Vec3::Zero();
  double density_scaling = 1.0;  ///< inertial mass scale (reported; 1 = none)
};

class Simulation {
 public:
  explicit Simulation(model::Material material, EngineOptions options = {});

  // ---- building ------------------------------------------------------------------------
  /// Adds a grain; returns its index (also its stable id). Throws std::invalid_argument
  /// for a non-positive mass, radius or inertia, or non-finite values.
  std::uint32_t add_grain(const GrainSpec& spec);
  /// Bonds sphere `sa` to sphere `sb` (global sphere indices, different grains) with the
  /// given strengths (Pa). The bond radius is `radius_m` when > 0, else λ̄·min(Ra,Rb)
  /// (docs/physics.md §3). Returns the bond index.
  std::uint32_t add_bond(std::uint32_t sphere_a, std::uint32_t sphere_b, double normal_strength_pa,
                         double shear_strength_pa, double radius_m = 0.0);
  /// Reference overlaps (docs/physics.md §2.1; PFC's reference gap, YADE JCFpm's initD):
  /// every sphere pair of two different grains that overlaps now keeps that overlap δ⁰,
  /// and its contact law acts on δ − δ⁰, so the assembly is force-free as it stands. A
  /// pair forgets δ⁰ when its spheres separate (δ < 0); contacts made later start from
  /// δ⁰ = 0. Call after the grains are added; returns the number of pairs given a δ⁰.
  std::size_t adopt_overlaps_as_reference();
  /// Removes every intact bond without a crack event (the uncemented-skeleton check): the
  /// bonds carry nothing from the next step on; their strain energy is booked as released
  /// (EnergyBudget::bond_breakage) so the budget still closes. Returns how many were intact.
  std::size_t remove_all_bonds();
  std::size_t add_plane_wall(const model::PlaneWall& wall);
  std::size_t add_cylinder_wall(const model::CylinderWall& wall);
  /// Domain outside which a grain counts as escaped (default: none).
  void set_domain(const Vec3& lo, const Vec3& hi);

  // ---- stepping ------------------------------------------------------------------------
  void step();
  void run(std::uint64_t steps);
  /// Re-estimates the critical time step from the current contacts and bonds.
  double update_timestep();
  double timestep() const { return dt_; }
  double time() const { return time_; }
  std::uint64_t steps() const { return steps_; }
  /// Starts the budget afresh: cumulative terms zero, `initial` = stored energy now.
  /// Called automatically before the first step.
  void reset_energy_tracking();

  // ---- state ---------------------------------------------------------------------------
  std::size_t grain_count() const { return grain_pos_.size(); }
  std::size_t sphere_count() const { return sphere_pos_.size(); }
  std::size_t bond_count() const { return bond_a_.size(); }
  std::size_t intact_bond_count() const { return intact_bonds_; }
  std::size_t contact_count() const;  ///< sphere pairs touching now (walls excluded)
  /// The Material the laws were built from (fixed for the simulation's life).
  const model::Material& material() const { return material_; }
  const EngineOptions& options() const { return options_; }

  // ---- laws (physics/) ------------------------------------------------------------------
  /// Replaces the contact law of sphere pairs and walls by one defined outside the engine
  /// (docs/extending.md, "Adding a contact law"); nullptr restores the Material's linear
  /// law. Not part of the serialized state: a restored simulation has the linear law.
  void set_contact_law(std::shared_ptr<const physics::ContactLawInterface> law);
  const physics::ParallelBondLaw& bond_law() const { return bond_law_; }

  // grains (index order changes on spatial re-sorts; `grain_id` is stable)
  const std::vector<Vec3>& grain_positions() const { return grain_pos_; }
  const std::vector<Vec3>& grain_velocities() const { return grain_vel_; }
  const std::vector<Vec3>& grain_angular_velocities() const { return grain_angvel_; }
  const std::vector<Quat>& grain_orientations() const { return grain_q_; }
  const std::vector<double>& grain_masses() const { return grain_mass_; }
  const std::vector<Vec3>& grain_forces() const { return grain_force_; }
  const std::vector<Vec3>& grain_torques() const { return grain_torque_; }
  const std::vector<std::uint32_t>& grain_ids() const { return grain_id_; }
  const std::vector<Vec3>& grain_initial_positions() const { return grain_pos0_; }
  /// Grain index → first sphere and count (spheres of a grain are contiguous).
  std::uint32_t grain_first_sphere(std::size_t g) const { return grain_first_sphere_[g]; }
  std::uint32_t grain_sphere_count(std::size_t g) const { return grain_nsph_[g]; }
  Vec3 grain_angular_momentum(std::size_t g) const;
  Vec3 grain_principal_inertia(std::size_t g) const { return grain_inertia_[g]; }
  /// External force on a grain (membranes, applied loads), kept until changed.
  std::vector<Vec3>& external_forces() { return grain_fext_; }
  void set_grain_velocity(std::size_t g, const Vec3& v) {
    grain_vel_[g] = v;
    kin_stale_ = true;
  }
  void set_grain_angular_velocity(std::size_t g, const Vec3& w);
  void set_grain_fixed(std::size_t g, bool fixed) {
    grain_fixed_[g] = fixed ? 1 : 0;
    kin_stale_ = true;
  }
  const std::vector<std::uint8_t>& grain_fixed_flags() const { return grain_fixed_; }

  // spheres
  const std::vector<Vec3>& sphere_positions() const { return sphere_pos_; }
  const std::vector<double>& sphere_radii() const { return sphere_rad_; }
  const std::vector<std::uint32_t>& sphere_grains() const { return sphere_grain_; }

  // bonds
  struct BondView {
    std::uint32_t sphere_a, sphere_b;
    bool intact;
    double radius_m, normal_strength_pa, shear_strength_pa;
    physics::BondState state;
    double tensile_stress_pa, shear_stress_pa;  ///< σ̄, τ̄ from the current state
  };
  BondView bond(std::size_t i) const;  ///< by current index (order changes on re-sorts)
  std::uint32_t bond_id(std::size_t i) const { return bond_id_[i]; }
  /// Per bond, by current index: stable id, spheres, intact flag (array views, Python).
  const std::vector<std::uint32_t>& bond_ids() const { return bond_id_; }
  const std::vector<std::uint32_t>& bond_spheres_a() const { return bond_a_; }
  const std::vector<std::uint32_t>& bond_spheres_b() const { return bond_b_; }
  const std::vector<std::uint8_t>& bond_intact_flags() const { return bond_intact_; }
  /// Bond centre and axis (a → b) at the current positions.
  void bond_geometry(std::size_t i, Vec3& centre, Vec3& normal) const;

  // contacts
  struct ContactView {
    std::uint32_t sphere_a, sphere_b;
    Vec3 point, normal, force_on_a;  ///< normal from a to b
    double overlap_m;                ///< the overlap the law acts on, δ − δ⁰
    double normal_force_n;
    double reference_overlap_m;  ///< δ⁰ (0 unless the pair overlapped when adopted)
  };
  /// Every touching sphere pair with its current force (ordered by sphere pair).
  std::vector<ContactView> contacts() const;

  /// Sum over interactions of a grain's forces (contacts, bonds, walls), for Love–Weber
  /// stress: calls f(grain_a, grain_b, contact point, force on a) for every sphere–sphere
  /// contact and intact bond, and f(grain, SIZE_MAX, point, force on grain) for walls.
  void for_each_interaction_force(
      const std::function<void(std::uint32_t, std::uint32_t, const Vec3&, const Vec3&)>& f) const;

  // walls
  std::vector<model::PlaneWall>& plane_walls() { return planes_; }
  const std::vector<model::PlaneWall>& plane_walls() const { return planes_; }
  std::vector<model::CylinderWall>& cylinder_walls() { return cylinders_; }
  const std::vector<model::CylinderWall>& cylinder_walls() const { return cylinders_; }
  /// The total force the grains exert on cylinder wall `w` at the last step (the vector sum
  /// over its touching contacts; CylinderWall::radial_force_n is its radial part), N.
  Vec3 cylinder_wall_force(std::size_t w) const;

  // cracks and energy
  const std::vector<CrackEvent>& cracks() const { return cracks_; }
  std::size_t cracks_of_mode(CrackMode m) const;
  /// The budget at the time of the last step's force evaluation (kinetic energy from the
  /// velocities synchronised to that time, strains at those positions).
  EnergyBudget energy() const;
  /// Strain energy of the intact bonds now (a function of their forces and moments).
  double bond_strain_energy() const;
  /// Recomputes the state terms from the current arrays (kinetic from the half-step
  /// velocities); used before the first step.
  const EnergyBudget& refresh_energy();

  // diagnostics
  std::uint64_t neighbour_rebuilds() const { return rebuilds_; }
  std::size_t neighbour_pairs() const { return pair_a_.size(); }
  double verlet_skin() const { return skin_; }
  std::size_t memory_bytes() const;
  double kinetic_energy() const;
  /// Inertial mass used in the equations of motion (density scaling).
  double inertial_mass(std::size_t g) const { return grain_mass_[g] * options_.density_scaling; }

  // ---- checkpointing (engine/simulation_state.cpp) -------------------------------------
  /// Every array and counter the next step depends on, in a fixed order (material,
  /// options except the thread count, grains, spheres, neighbour pairs with their shear
  /// history, bonds, walls, cracks, energy budget). A simulation restored from it steps
  /// on bitwise identically.
  std::vector<unsigned char> serialize() const;
  /// Restores a state written by serialize(); throws InputError if it is truncated or
  /// inconsistent. The thread count of this simulation is kept.
  void deserialize(const unsigned char* data, std::size_t size);

 private:
  friend struct SimulationAccess;  // tests and benchmarks
  template <class Archive>
  void visit_state(Archive& ar);
  void rebuild_neighbours();
  void resort_spatially();
  void sort_bonds();
  void build_grain_interaction_index();
  void compute_forces();
  template <class Law>
  void compute_forces_with(const Law& law);
  template <class Law>
  double update_timestep_with(const Law& law);
  template <class Law>
  double contact_strain_energy_with(const Law& law) const;
  void integrate();
  void move_walls();
  void check_stability();
  bool needs_rebuild() const;
  Vec3 sphere_velocity_at(std::uint32_t s, const Vec3& point, Vec3* grain_w = nullptr) const;

  model::Material material_;
  EngineOptions options_;
  /// The contact law, chosen once per pass (compute_forces, update_timestep,
  /// refresh_energy), never per contact; the parallel-bond law. Both built from material_.
  using ContactLawModel = std::variant<physics::LinearContactLaw, physics::UserContactLaw>;
  ContactLawModel contact_law_;
  physics::ParallelBondLaw bond_law_;
  double dt_ = 0.0;
  double time_ = 0.0;
  std::uint64_t steps_ = 0;
  bool dt_set_ = false;

  // grains (SoA)
  std::vector<Vec3> grain_pos_, grain_vel_, grain_angvel_, grain_angmom_, grain_force_,
      grain_torque_, grain_fext_, grain_inertia_, grain_pos0_;
  std::vector<Quat> grain_q_;
  std::vector<double> grain_mass_;
  std::vector<std::uint32_t> grain_first_sphere_, grain_nsph_, grain_id_;
  std::vector<std::uint8_t> grain_fixed_;
  // spheres (SoA)
  std::vector<Vec3> sphere_pos_, sphere_offset_, sphere_ref_pos_;
  std::vector<double> sphere_rad_;
  std::vector<std::uint32_t> sphere_grain_;
  double min_radius_ = 0.0, max_radius_ = 0.0;
  bool all_single_spheres_ = true;  ///< fast paths: sphere index = grain index
  /// One-sphere grains: what a partner's interaction reads, packed (a copy of
  /// grain_pos_, sphere_rad_, grain_vel_, grain_angvel_; written by integrate(), rebuilt
  /// before a step when anything else changed those arrays). Not part of the state.
  std::vector<GrainKin> kin_;
  /// Clumps: the same per sphere (SphereKin), for the general path.
  std::vector<SphereKin> sphere_kin_;
  /// per-chunk costs of the balanced passes (parallel.hpp); not part of the state
  ChunkCosts force_costs_, integrate_costs_;
  bool kin_stale_ = true;
  bool huge_pages_ = false;  ///< the large interaction arrays were moved to huge pages
  void refresh_kin();

  // neighbour pairs (Verlet list, sorted by (a,b), a < b) with contact history
  std::vector<std::uint32_t> pair_a_, pair_b_;
  std::vector<Vec3> pair_shear_;
  /// δ⁰ of each pair (adopt_overlaps_as_reference); 0 for pairs that met later or separated
  std::vector<double> pair_ref_overlap_;
  /// per slot (see pair_slot_): [2e] force on b's grain, [2e+1] torque on it
  std::vector<Vec3> pair_other_;
  std::vector<double> pair_fn_;
  /// outputs, shear history or δ⁰ may be non-zero
  std::vector<std::uint8_t> pair_live_;
  double skin_ = 0.0;
  std::uint64_t rebuilds_ = 0;
  Vec3 domain_lo_ = Vec3::Constant(-1e300), domain_hi_ = Vec3::Constant(1e300);

  // bonds (SoA)
  std::vector<std::uint32_t> bond_id_, bond_a_, bond_b_;
  std::vector<std::uint8_t> bond_intact_;
  std::vector<double> bond_sigma_c_, bond_tau_c_;
  /// R̄ of each bond: λ̄·min(Ra, Rb) or the radius the builder gave (add_bond)
  std::vector<double> bond_radius_;
  // A bond's stiffnesses follow from its spheres' radii and the law (docs/physics.md §3);
  // not stored, which saves 16 B per bond in the step.
  double bond_radius(std::size_t k) const { return bond_radius_[k]; }
  double bond_strain_energy(std::size_t k) const {
    return bond_law_.strain_energy(physics::BondSection::of_radius(bond_radius(k)),
                                   sphere_rad_[bond_a_[k]], sphere_rad_[bond_b_[k]],
                                   bond_state_[k]);
  }
  std::vector<physics::BondState> bond_state_;
  /// per slot (see bond_slot_): [2e] force on the grain of the bond's higher sphere
  /// (the owner, the grain of the lower sphere, sums its own side in the bond loop),
  /// [2e+1] torque on it
  std::vector<Vec3> bond_other_;
  std::vector<std::uint8_t> bond_broke_;  ///< scratch: 1 tensile, 2 shear, this step (0 after)
  std::size_t intact_bonds_ = 0;

  // Per-grain interaction index. An interaction is owned by the grain of its lower sphere
  // (pairs: a; bonds sorted by min(a, b)), so each grain's owned pairs and bonds are one
  // contiguous range ([g], [g+1]) of *_owner_start_. The other side's force and torque
  // go to slot *_slot_[k] of *_other_; the slots of grain g are [*_csr_start_[g],
  // *_csr_start_[g+1]) and are summed in that order.
  std::vector<std::uint32_t> pair_owner_start_, pair_csr_start_, pair_slot_;
  std::vector<std::uint32_t> bond_owner_start_, bond_csr_start_, bond_slot_;
  Vec3 pair_force_on_a(std::size_t k) const { return -pair_other_[2 * pair_slot_[k]]; }
  Vec3 bond_force_on_a(std::size_t k) const {
    const Vec3& o = bond_other_[2 * bond_slot_[k]];
    return bond_a_[k] < bond_b_[k] ? Vec3(-o) : o;
  }

  // walls and their contact candidates (sphere, shear history)
  std::vector<model::PlaneWall> planes_;
  std::vector<model::CylinderWall> cylinders_;
  struct WallContact {
    std::uint32_t wall;  ///< plane index, or planes_.size() + cylinder index
    std::uint32_t sphere;
    Vec3 shear = Vec3::Zero();
    Vec3 force = Vec3::Zero();  ///< on the sphere's grain, last step
    Vec3 point = Vec3::Zero();
    double kn = 0.0;
    bool touching = false;
  };
  std::vector<WallContact> wall_contacts_;
  std::vector<double> wall_motion_since_rebuild_;

  std::vector<CrackEvent> cracks_;
  EnergyBudget energy_;
  bool energy_started_ = false;
  double max_overlap_ratio_ = 0.0;
  std::uint32_t max_overlap_pair_ = 0;
  double max_sphere_motion_ = 0.0;  ///< since the last rebuild
  std::vector<double> chunk_scratch_;
};

}  // namespace arenite::engine
