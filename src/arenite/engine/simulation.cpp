// engine/simulation.cpp — time stepping of the bonded-particle model (see simulation.hpp).
//
// One step:  [rebuild neighbours if a sphere or wall moved more than half the skin]
//            forces: contacts, bonds (breakage → crack events), walls — each interaction
//                    writes its own result; grains then sum theirs in a fixed order
//            integrate: local damping, central difference (clumps: angular momentum in
//                    the world frame, orientation by Fincham's leapfrog in the principal
//                    frame), sphere positions
//            walls: servo velocities, motion, boundary work
// Equations and sources: docs/physics.md.
#include "arenite/engine/simulation.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "arenite/engine/bond_kernel4.hpp"
#include "arenite/engine/parallel.hpp"
#include "arenite/io/errors.hpp"

namespace arenite::engine {
namespace {

constexpr double kPi = 3.14159265358979323846;

inline double sgn(double x) {
  return (x > 0.0) - (x < 0.0);
}

/// Local non-viscous damping force, −α·|F_k|·sgn(v_k) per component (docs/physics.md §4).
inline Vec3 local_damping(const Vec3& f, const Vec3& v, double alpha) {
  Vec3 fd;
  for (int k = 0; k < 3; ++k) fd[k] = -alpha * std::fabs(f[k]) * sgn(v[k]);
  return fd;
}

/// One central-difference velocity step of a scalar mass (or moment of inertia) m under
/// the load f and its local damping (docs/physics.md §4): v_new, the mid-step velocity and
/// the damping force, whose work is −damping·v_avg·dt.
struct DampedStep {
  Vec3 v_new, v_avg, damping;
};
inline DampedStep damped_step(const Vec3& v, const Vec3& f, double m, double dt, double alpha) {
  const Vec3 fd = local_damping(f, v, alpha);
  const Vec3 v_new = v + (f + fd) * (dt / m);
  return {v_new, 0.5 * (v + v_new), fd};
}

/// Adds to (f, t) the other sides of grain g's interactions, which their owners left in
/// g's slots `other[2e]` (force), `other[2e + 1]` (torque) for e in [csr[g], csr[g + 1]).
inline void add_other_sides(const std::uint32_t* csr, const Vec3* other, std::size_t g, Vec3& f,
                            Vec3& t) {
  for (std::uint32_t e = csr[g]; e < csr[g + 1]; ++e) {
    f += other[2 * e];
    t += other[2 * e + 1];
  }
}

std::string vec_str(const Vec3& v) {
  return fmt::format("({:.6g}, {:.6g}, {:.6g}) m", v.x(), v.y(), v.z());
}

void require_finite_positive(double v, const char* what) {
  if (!(std::isfinite(v) && v > 0.0)) {
    throw std::invalid_argument(fmt::format("{} must be finite and > 0 (got {})", what, v));
  }
}

// Interleaves the low 21 bits of x, y, z (Morton / Z-order key).
std::uint64_t spread_bits(std::uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

// Moves a large array into memory backed by transparent huge pages where the kernel
// allows it (madvise mode): the random reads of partners and slots then miss the TLB
// far less (at 200 000 grains the packed records are 16 MB, 4 000 small pages). Only the
// place in memory changes, never a value.
template <class T>
void move_to_huge_pages(std::vector<T>& v) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const std::size_t bytes = v.size() * sizeof(T);
  if (bytes < 2 * kHuge) return;
  std::vector<T> fresh;
  fresh.reserve(v.size());  // not touched yet: the first touch takes huge pages
  const auto p = reinterpret_cast<std::uintptr_t>(fresh.data());
  const std::uintptr_t lo = (p + kHuge - 1) & ~(kHuge - 1), hi = (p + bytes) & ~(kHuge - 1);
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
  fresh.assign(v.begin(), v.end());
  v.swap(fresh);
#else
  (void)v;
#endif
}

template <class T>
void permute(std::vector<T>& v, const std::vector<std::uint32_t>& new_to_old) {
  std::vector<T> out(v.size());
  for (std::size_t i = 0; i < new_to_old.size(); ++i) out[i] = v[new_to_old[i]];
  v.swap(out);
}

/// The arrays the force pass touches, as raw __restrict pointers (see compute_forces_with);
/// Kin is the partner record: GrainKin (one-sphere grains) or SphereKin (clumps).
template <class Kin>
struct OwnedArrays {
  const Kin* __restrict kin;
  const Vec3* __restrict fext;
  const double* __restrict mass;
  const std::uint8_t* __restrict fixed;
  const std::uint32_t* __restrict pair_start, * __restrict pa, * __restrict pb, * __restrict pslot;
  Vec3* __restrict pshear;
  double* __restrict pref;
  Vec3* __restrict pother;
  double* __restrict pfn;
  std::uint8_t* __restrict plive;
  const std::uint32_t* __restrict bond_start;
  const std::uint8_t* __restrict intact;
  const std::uint8_t* __restrict broke;
  Vec3* __restrict force;
  Vec3* __restrict torque;
};

}  // namespace

GrainSpec sphere_grain(const Vec3& position, double radius, double density_kg_m3) {
  require_finite_positive(radius, "sphere radius");
  require_finite_positive(density_kg_m3, "grain density");
  GrainSpec g;
  g.position = position;
  g.mass = density_kg_m3 * 4.0 / 3.0 * kPi * radius * radius * radius;
  const double i = 0.4 * g.mass * radius * radius;
  g.principal_inertia = Vec3(i, i, i);
  g.spheres.push_back({Vec3::Zero(), radius});
  return g;
}

double EnergyBudget::closure_error() const {
  const double imbalance = stored() + dissipated() - initial - boundary_work;
  const double scale = std::max({std::fabs(boundary_work), stored(), 1e-300});
  return imbalance / scale;
}

Simulation::Simulation(model::Material material, EngineOptions options)
    : material_(std::move(material)), options_(options) {
  material_.validate();
  contact_law_ = physics::LinearContactLaw(material_);
  bond_law_ = physics::ParallelBondLaw(material_);
  if (!(options_.timestep_safety > 0.0 && options_.timestep_safety <= 1.0)) {
    throw std::invalid_argument("engine: timestep_safety must be in (0, 1]");
  }
  if (!(options_.skin_fraction > 0.0 && options_.skin_fraction <= 2.0)) {
    throw std::invalid_argument("engine: skin_fraction must be in (0, 2]");
  }
  if (!(options_.density_scaling >= 1.0)) {
    throw std::invalid_argument("engine: density_scaling must be >= 1");
  }
  if (options_.fixed_timestep_s < 0.0 || !std::isfinite(options_.fixed_timestep_s)) {
    throw std::invalid_argument("engine: fixed_timestep_s must be >= 0");
  }
  if (options_.threads > 0) omp_set_num_threads(options_.threads);
}

std::uint32_t Simulation::add_grain(const GrainSpec& spec) {
  require_finite_positive(spec.mass, "grain mass");
  for (int k = 0; k < 3; ++k)
    require_finite_positive(spec.principal_inertia[k], "grain principal inertia");
  if (spec.spheres.empty()) throw std::invalid_argument("a grain needs at least one sphere");
  if (!all_finite(spec.position) || !all_finite(spec.velocity) ||
      !all_finite(spec.angular_velocity)) {
    throw std::invalid_argument("grain position and velocities must be finite");
  }
  const std::uint32_t g = static_cast<std::uint32_t>(grain_pos_.size());
  const Quat q = spec.orientation.normalized();
  grain_pos_.push_back(spec.position);
  grain_pos0_.push_back(spec.position);
  grain_vel_.push_back(spec.velocity);
  grain_angvel_.push_back(spec.angular_velocity);
  grain_force_.push_back(Vec3::Zero());
  grain_torque_.push_back(Vec3::Zero());
  grain_fext_.push_back(Vec3::Zero());
  grain_inertia_.push_back(spec.principal_inertia);
  grain_q_.push_back(q);
  grain_mass_.push_back(spec.mass);
  grain_first_sphere_.push_back(static_cast<std::uint32_t>(sphere_pos_.size()));
  grain_nsph_.push_back(static_cast<std::uint32_t>(spec.spheres.size()));
  grain_id_.push_back(g);
  grain_fixed_.push_back(spec.fixed ? 1 : 0);
  if (spec.spheres.size() != 1 || spec.spheres[0].offset.squaredNorm() != 0.0)
    all_single_spheres_ = false;
  // angular momentum in the world frame: L = R I_b Rᵀ ω
  const Mat3 R = q.toRotationMatrix();
  const Vec3 wb = R.transpose() * spec.angular_velocity;
  grain_angmom_.push_back(R * (options_.density_scaling * spec.principal_inertia.cwiseProduct(wb)));
  for (const auto& s : spec.spheres) {
    require_finite_positive(s.radius, "sphere radius");
    if (!all_finite(s.offset)) throw std::invalid_argument("sphere offset must be finite");
    const Vec3 x = spec.position + R * s.offset;
    sphere_pos_.push_back(x);
    sphere_ref_pos_.push_back(x);
    sphere_offset_.push_back(s.offset);
    sphere_rad_.push_back(s.radius);
    sphere_grain_.push_back(g);
    min_radius_ = min_radius_ == 0.0 ? s.radius : std::min(min_radius_, s.radius);
    max_radius_ = std::max(max_radius_, s.radius);
  }
  rebuilds_ = 0;  // force a neighbour rebuild before the next step
  kin_stale_ = true;
  huge_pages_ = false;
  pair_csr_start_.clear();
  bond_csr_start_.clear();
  dt_set_ = false;
  return g;
}

std::uint32_t Simulation::add_bond(std::uint32_t sa, std::uint32_t sb, double sigma_c, double tau_c,
                                   double radius_m) {
  if (sa >= sphere_count() || sb >= sphere_count()) {
    throw std::invalid_argument(fmt::format("bond between spheres {} and {}: only {} spheres exist",
                                            sa, sb, sphere_count()));
  }
  if (sphere_grain_[sa] == sphere_grain_[sb]) {
    throw std::invalid_argument("a bond must join spheres of two different grains");
  }
  if (!(std::isfinite(sigma_c) && sigma_c > 0.0 && std::isfinite(tau_c) && tau_c > 0.0)) {
    throw std::invalid_argument(
        fmt::format("bond strengths must be finite and > 0 (got {} / {} Pa)", sigma_c, tau_c));
  }
  if (!(std::isfinite(radius_m) && radius_m >= 0.0)) {
    throw std::invalid_argument(
        fmt::format("bond radius must be finite and >= 0 (got {} m)", radius_m));
  }
  bond_id_.push_back(static_cast<std::uint32_t>(bond_a_.size()));
  bond_a_.push_back(sa);
  bond_b_.push_back(sb);
  bond_intact_.push_back(1);
  bond_sigma_c_.push_back(sigma_c);
  bond_tau_c_.push_back(tau_c);
  bond_radius_.push_back(radius_m > 0.0 ? radius_m
                                        : bond_law_.radius(sphere_rad_[sa], sphere_rad_[sb]));
  bond_state_.push_back({});
  bond_slot_.push_back(static_cast<std::uint32_t>(bond_other_.size() / 2));
  bond_other_.push_back(Vec3::Zero());
  bond_other_.push_back(Vec3::Zero());
  bond_broke_.push_back(0);
  ++intact_bonds_;
  huge_pages_ = false;
  bond_csr_start_.clear();
  dt_set_ = false;
  return static_cast<std::uint32_t>(bond_a_.size() - 1);
}

std::size_t Simulation::adopt_overlaps_as_reference() {
  rebuild_neighbours();
  std::size_t adopted = 0;
  for (std::size_t k = 0; k < pair_a_.size(); ++k) {
    const std::uint32_t a = pair_a_[k], b = pair_b_[k];
    const double overlap =
        sphere_rad_[a] + sphere_rad_[b] - (sphere_pos_[b] - sphere_pos_[a]).norm();
    pair_ref_overlap_[k] = overlap > 0.0 ? overlap : 0.0;
    if (overlap > 0.0) {
      pair_live_[k] = 1;
      ++adopted;
    }
  }
  return adopted;
}

std::size_t Simulation::remove_all_bonds() {
  const std::size_t removed = intact_bonds_;
  if (options_.track_energy && energy_started_) energy_.bond_breakage += bond_strain_energy();
  for (std::size_t k = 0; k < bond_a_.size(); ++k) {
    bond_intact_[k] = 0;
    bond_state_[k] = {};
  }
  for (auto& o : bond_other_) o.setZero();
  intact_bonds_ = 0;
  return removed;
}

std::size_t Simulation::add_plane_wall(const model::PlaneWall& wall) {
  if (!all_finite(wall.point) || !all_finite(wall.normal) || wall.normal.norm() < 1e-12) {
    throw std::invalid_argument("plane wall needs a finite point and a non-zero normal");
  }
  if (wall.friction_coefficient < 0.0) throw std::invalid_argument("wall friction must be >= 0");
  planes_.push_back(wall);
  planes_.back().normal.normalize();
  rebuilds_ = 0;
  return planes_.size() - 1;
}

std::size_t Simulation::add_cylinder_wall(const model::CylinderWall& wall) {
  require_finite_positive(wall.radius_m, "cylinder wall radius");
  if (wall.axis.norm() < 1e-12) throw std::invalid_argument("cylinder wall needs a non-zero axis");
  if (wall.friction_coefficient < 0.0) throw std::invalid_argument("wall friction must be >= 0");
  cylinders_.push_back(wall);
  cylinders_.back().axis.normalize();
  rebuilds_ = 0;
  return cylinders_.size() - 1;
}

void Simulation::set_contact_law(std::shared_ptr<const physics::ContactLawInterface> law) {
  if (law) {
    contact_law_ = physics::UserContactLaw(std::move(law));
  } else {
    contact_law_ = physics::LinearContactLaw(material_);
  }
  dt_set_ = false;  // the time step follows the law's stiffnesses
}

void Simulation::set_domain(const Vec3& lo, const Vec3& hi) {
  domain_lo_ = lo;
  domain_hi_ = hi;
}

void Simulation::set_grain_angular_velocity(std::size_t g, const Vec3& w) {
  grain_angvel_[g] = w;
  kin_stale_ = true;
  const Mat3 R = grain_q_[g].toRotationMatrix();
  grain_angmom_[g] =
      R * (options_.density_scaling * grain_inertia_[g].cwiseProduct(R.transpose() * w));
}

Vec3 Simulation::grain_angular_momentum(std::size_t g) const {
  if (grain_nsph_[g] > 1) return grain_angmom_[g];
  return options_.density_scaling * grain_inertia_[g].x() * grain_angvel_[g];
}

// ---------------------------------------------------------------------------------------
// neighbour search

bool Simulation::needs_rebuild() const {
  if (rebuilds_ == 0 || pair_csr_start_.empty() || bond_csr_start_.empty()) return true;
  double wall_motion = 0.0;
  for (double m : wall_motion_since_rebuild_) wall_motion = std::max(wall_motion, m);
  return max_sphere_motion_ + wall_motion > 0.5 * skin_;
}

void Simulation::rebuild_neighbours() {
  if (sphere_count() == 0) {
    throw std::invalid_argument("simulation has no grains");
  }
  if (options_.resort_every_rebuilds > 0 && rebuilds_ % options_.resort_every_rebuilds == 0) {
    resort_spatially();
  }
  skin_ = options_.skin_fraction * min_radius_;
  const std::size_t n = sphere_count();
  Vec3 lo = sphere_pos_[0], hi = sphere_pos_[0];
  for (const auto& x : sphere_pos_) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  double h = 2.0 * max_radius_ + skin_;
  // keep the grid at most ~2 cells per sphere
  auto dims_for = [&](double cell) {
    std::array<std::int64_t, 3> d{};
    for (int k = 0; k < 3; ++k)
      d[k] = std::max<std::int64_t>(1, static_cast<std::int64_t>((hi[k] - lo[k]) / cell) + 1);
    return d;
  };
  auto dims = dims_for(h);
  while (static_cast<double>(dims[0]) * dims[1] * dims[2] > 2.0 * n + 64) {
    h *= 1.25;
    dims = dims_for(h);
  }
  const std::int64_t nx = dims[0], ny = dims[1], nz = dims[2];
  const std::size_t ncells = static_cast<std::size_t>(nx * ny * nz);
  std::vector<std::uint32_t> cell_of(n), cell_start(ncells + 1, 0), cell_items(n);
  auto cell_coord = [&](const Vec3& x, int k) {
    return std::clamp<std::int64_t>(static_cast<std::int64_t>((x[k] - lo[k]) / h), 0, dims[k] - 1);
  };
  for (std::size_t i = 0; i < n; ++i) {
    const auto& x = sphere_pos_[i];
    const std::int64_t c = (cell_coord(x, 2) * ny + cell_coord(x, 1)) * nx + cell_coord(x, 0);
    cell_of[i] = static_cast<std::uint32_t>(c);
    ++cell_start[c + 1];
  }
  for (std::size_t c = 0; c < ncells; ++c) cell_start[c + 1] += cell_start[c];
  {
    std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      cell_items[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }
  // pass 1: count partners j > i per sphere; pass 2: fill; both deterministic per sphere
  std::vector<std::uint32_t> count(n + 1, 0);
  auto visit = [&](std::size_t i, auto&& emit) {
    const Vec3& xi = sphere_pos_[i];
    const double ri = sphere_rad_[i];
    const std::uint32_t gi = sphere_grain_[i];
    const std::int64_t cx = cell_coord(xi, 0), cy = cell_coord(xi, 1), cz = cell_coord(xi, 2);
    for (std::int64_t z = std::max<std::int64_t>(0, cz - 1); z <= std::min(nz - 1, cz + 1); ++z)
      for (std::int64_t y = std::max<std::int64_t>(0, cy - 1); y <= std::min(ny - 1, cy + 1); ++y)
        for (std::int64_t x = std::max<std::int64_t>(0, cx - 1); x <= std::min(nx - 1, cx + 1);
             ++x) {
          const std::size_t c = static_cast<std::size_t>((z * ny + y) * nx + x);
          for (std::uint32_t k = cell_start[c]; k < cell_start[c + 1]; ++k) {
            const std::uint32_t j = cell_items[k];
            if (j <= i || sphere_grain_[j] == gi) continue;
            const double reach = ri + sphere_rad_[j] + skin_;
            if ((sphere_pos_[j] - xi).squaredNorm() < reach * reach) emit(j);
          }
        }
  };
  parallel_chunks(n, [&](std::size_t, std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      std::uint32_t c = 0;
      visit(i, [&](std::uint32_t) { ++c; });
      count[i + 1] = c;
    }
  });
  for (std::size_t i = 0; i < n; ++i) count[i + 1] += count[i];
  const std::size_t npairs = count[n];
  std::vector<std::uint32_t> new_a(npairs), new_b(npairs);
  parallel_chunks(n, [&](std::size_t, std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      std::uint32_t at = count[i];
      visit(i, [&](std::uint32_t j) {
        new_a[at] = static_cast<std::uint32_t>(i);
        new_b[at++] = j;
      });
      std::sort(new_b.begin() + count[i], new_b.begin() + count[i + 1]);
    }
  });
  // carry the shear history and δ⁰ of pairs that survive (both lists sorted by (a, b))
  std::vector<Vec3> new_shear(npairs, Vec3::Zero());
  std::vector<double> new_ref(npairs, 0.0);
  {
    std::size_t o = 0;
    for (std::size_t k = 0; k < npairs && o < pair_a_.size(); ++k) {
      while (o < pair_a_.size() &&
             (pair_a_[o] < new_a[k] || (pair_a_[o] == new_a[k] && pair_b_[o] < new_b[k]))) {
        ++o;
      }
      if (o < pair_a_.size() && pair_a_[o] == new_a[k] && pair_b_[o] == new_b[k]) {
        new_shear[k] = pair_shear_[o];
        new_ref[k] = pair_ref_overlap_[o];
      }
    }
  }
  pair_a_.swap(new_a);
  pair_b_.swap(new_b);
  pair_shear_.swap(new_shear);
  pair_ref_overlap_.swap(new_ref);
  pair_other_.assign(2 * npairs, Vec3::Zero());
  pair_slot_.clear();
  pair_fn_.assign(npairs, 0.0);
  // a carried shear history or δ⁰ must be cleared if the pair is apart at the next step
  pair_live_.resize(npairs);
  for (std::size_t k = 0; k < npairs; ++k)
    pair_live_[k] = pair_shear_[k].squaredNorm() > 0.0 || pair_ref_overlap_[k] > 0.0;

  // wall candidates, sorted by (wall, sphere), history carried over
  std::vector<WallContact> walls;
  for (std::size_t w = 0; w < planes_.size(); ++w) {
    const auto& p = planes_[w];
    for (std::size_t i = 0; i < n; ++i) {
      if ((sphere_pos_[i] - p.point).dot(p.normal) < sphere_rad_[i] + skin_) {
        WallContact c;
        c.wall = static_cast<std::uint32_t>(w);
        c.sphere = static_cast<std::uint32_t>(i);
        walls.push_back(c);
      }
    }
  }
  for (std::size_t w = 0; w < cylinders_.size(); ++w) {
    const auto& cyl = cylinders_[w];
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 d = sphere_pos_[i] - cyl.axis_point;
      d -= d.dot(cyl.axis) * cyl.axis;
      if (cyl.radius_m - d.norm() < sphere_rad_[i] + skin_) {
        WallContact c;
        c.wall = static_cast<std::uint32_t>(planes_.size() + w);
        c.sphere = static_cast<std::uint32_t>(i);
        walls.push_back(c);
      }
    }
  }
  {
    std::size_t o = 0;
    for (auto& c : walls) {
      while (o < wall_contacts_.size() &&
             (wall_contacts_[o].wall < c.wall ||
              (wall_contacts_[o].wall == c.wall && wall_contacts_[o].sphere < c.sphere))) {
        ++o;
      }
      if (o < wall_contacts_.size() && wall_contacts_[o].wall == c.wall &&
          wall_contacts_[o].sphere == c.sphere) {
        c.shear = wall_contacts_[o].shear;
      }
    }
  }
  wall_contacts_.swap(walls);
  wall_motion_since_rebuild_.assign(planes_.size() + cylinders_.size(), 0.0);
  sphere_ref_pos_ = sphere_pos_;
  max_sphere_motion_ = 0.0;
  ++rebuilds_;
  build_grain_interaction_index();
  if (options_.fixed_timestep_s <= 0.0 || !dt_set_) update_timestep();
}

void Simulation::build_grain_interaction_index() {
  // owned ranges need the bonds in order of their lower sphere (pairs are, by (a, b))
  {
    bool sorted = true;
    for (std::size_t k = 1; k < bond_a_.size() && sorted; ++k) {
      const std::uint32_t lo0 = std::min(bond_a_[k - 1], bond_b_[k - 1]),
                          lo1 = std::min(bond_a_[k], bond_b_[k]);
      const std::uint32_t hi0 = std::max(bond_a_[k - 1], bond_b_[k - 1]),
                          hi1 = std::max(bond_a_[k], bond_b_[k]);
      sorted = lo0 < lo1 || (lo0 == lo1 && hi0 <= hi1);
    }
    if (!sorted) sort_bonds();
  }
  const std::size_t ng = grain_count();
  // owner(k): grain owning interaction k (ascending in k); other(k): the other side's
  // grain. slot[k]: k's place in the other grain's list, where the owner leaves the other
  // side's force and torque (the gather then reads them in sequence); outputs already
  // there move with their interaction.
  auto build = [&](std::size_t n, auto&& owner, auto&& other, std::vector<std::uint32_t>& own_start,
                   std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& slot,
                   std::vector<Vec3>& out) {
    std::vector<Vec3> kept(2 * n, Vec3::Zero());
    if (slot.size() == n && out.size() == 2 * n) {
      for (std::size_t k = 0; k < n; ++k) {
        kept[2 * k] = out[2 * slot[k]];
        kept[2 * k + 1] = out[2 * slot[k] + 1];
      }
    }
    own_start.assign(ng + 1, 0);
    start.assign(ng + 1, 0);
    for (std::size_t k = 0; k < n; ++k) {
      ++own_start[owner(k) + 1];
      ++start[other(k) + 1];
    }
    for (std::size_t g = 0; g < ng; ++g) {
      own_start[g + 1] += own_start[g];
      start[g + 1] += start[g];
    }
    slot.assign(n, 0);
    out.assign(2 * n, Vec3::Zero());
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t e = fill[other(k)]++;
      slot[k] = e;
      out[2 * e] = kept[2 * k];
      out[2 * e + 1] = kept[2 * k + 1];
    }
  };
  build(
      pair_a_.size(), [&](std::size_t k) { return sphere_grain_[pair_a_[k]]; },
      [&](std::size_t k) { return sphere_grain_[pair_b_[k]]; }, pair_owner_start_, pair_csr_start_,
      pair_slot_, pair_other_);
  build(
      bond_a_.size(),
      [&](std::size_t k) { return sphere_grain_[std::min(bond_a_[k], bond_b_[k])]; },
      [&](std::size_t k) { return sphere_grain_[std::max(bond_a_[k], bond_b_[k])]; },
      bond_owner_start_, bond_csr_start_, bond_slot_, bond_other_);
  bond_broke_.assign(bond_a_.size(), 0);
  if (!huge_pages_) {
    huge_pages_ = true;
    move_to_huge_pages(bond_other_);
    move_to_huge_pages(bond_state_);
    move_to_huge_pages(pair_other_);
  }
}

void Simulation::sort_bonds() {
  // bonds in order of their first sphere: the bond loop then walks memory in step with
  // the (spatially sorted) sphere arrays
  const std::size_t nb = bond_a_.size();
  std::vector<std::uint32_t> idx(nb);
  std::iota(idx.begin(), idx.end(), 0u);
  auto lo = [&](std::uint32_t k) { return std::min(bond_a_[k], bond_b_[k]); };
  auto hi = [&](std::uint32_t k) { return std::max(bond_a_[k], bond_b_[k]); };
  std::stable_sort(idx.begin(), idx.end(), [&](std::uint32_t x, std::uint32_t y) {
    return lo(x) < lo(y) || (lo(x) == lo(y) && hi(x) < hi(y));
  });
  bool identity = true;
  for (std::size_t k = 0; k < nb && identity; ++k) identity = idx[k] == k;
  if (identity) return;
  permute(bond_id_, idx);
  permute(bond_a_, idx);
  permute(bond_b_, idx);
  permute(bond_intact_, idx);
  permute(bond_sigma_c_, idx);
  permute(bond_tau_c_, idx);
  permute(bond_radius_, idx);
  permute(bond_state_, idx);
  std::vector<std::uint32_t> idx2(2 * nb);
  for (std::size_t k = 0; k < nb; ++k) {
    idx2[2 * k] = 2 * idx[k];
    idx2[2 * k + 1] = 2 * idx[k] + 1;
  }
  permute(bond_slot_, idx);  // the outputs stay in their slots
  bond_csr_start_.clear();
}

void Simulation::resort_spatially() {
  const std::size_t ng = grain_count();
  if (ng < 2) return;
  if (rebuilds_ == 0) sort_bonds();  // bonds were added in any order
  Vec3 lo = grain_pos_[0], hi = grain_pos_[0];
  for (const auto& x : grain_pos_) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  const double h = std::max(2.0 * max_radius_, 1e-300);
  std::vector<std::uint64_t> key(ng);
  for (std::size_t g = 0; g < ng; ++g) {
    const Vec3 c = (grain_pos_[g] - lo) / h;
    key[g] = spread_bits(static_cast<std::uint64_t>(c.x())) |
             spread_bits(static_cast<std::uint64_t>(c.y())) << 1 |
             spread_bits(static_cast<std::uint64_t>(c.z())) << 2;
  }
  std::vector<std::uint32_t> order(ng);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
  bool identity = true;
  for (std::size_t g = 0; g < ng && identity; ++g) identity = order[g] == g;
  if (identity) return;
  // sphere order follows grain order
  std::vector<std::uint32_t> sphere_order;
  sphere_order.reserve(sphere_count());
  std::vector<std::uint32_t> new_first(ng);
  for (std::size_t g = 0; g < ng; ++g) {
    new_first[g] = static_cast<std::uint32_t>(sphere_order.size());
    const std::uint32_t og = order[g];
    for (std::uint32_t s = 0; s < grain_nsph_[og]; ++s)
      sphere_order.push_back(grain_first_sphere_[og] + s);
  }
  std::vector<std::uint32_t> old_to_new_sphere(sphere_count()), old_to_new_grain(ng);
  for (std::size_t i = 0; i < sphere_order.size(); ++i)
    old_to_new_sphere[sphere_order[i]] = static_cast<std::uint32_t>(i);
  for (std::size_t g = 0; g < ng; ++g) old_to_new_grain[order[g]] = static_cast<std::uint32_t>(g);

  permute(grain_pos_, order);
  permute(grain_vel_, order);
  permute(grain_angvel_, order);
  permute(grain_angmom_, order);
  permute(grain_force_, order);
  permute(grain_torque_, order);
  permute(grain_fext_, order);
  permute(grain_inertia_, order);
  permute(grain_pos0_, order);
  permute(grain_q_, order);
  permute(grain_mass_, order);
  permute(grain_nsph_, order);
  permute(grain_id_, order);
  permute(grain_fixed_, order);
  grain_first_sphere_ = new_first;
  kin_stale_ = true;
  permute(sphere_pos_, sphere_order);
  permute(sphere_offset_, sphere_order);
  permute(sphere_ref_pos_, sphere_order);
  permute(sphere_rad_, sphere_order);
  permute(sphere_grain_, sphere_order);
  for (auto& g : sphere_grain_) g = old_to_new_grain[g];
  for (auto& s : bond_a_) s = old_to_new_sphere[s];
  for (auto& s : bond_b_) s = old_to_new_sphere[s];
  sort_bonds();
  // pairs: remap, keep a < b (the stored shear force is the force on a: flip it on swap)
  std::vector<std::uint32_t> idx(pair_a_.size());
  for (std::size_t k = 0; k < pair_a_.size(); ++k) {
    std::uint32_t a = old_to_new_sphere[pair_a_[k]], b = old_to_new_sphere[pair_b_[k]];
    if (a > b) {
      std::swap(a, b);
      pair_shear_[k] = -pair_shear_[k];
    }
    pair_a_[k] = a;
    pair_b_[k] = b;
  }
  std::iota(idx.begin(), idx.end(), 0u);
  std::sort(idx.begin(), idx.end(), [&](std::uint32_t x, std::uint32_t y) {
    return pair_a_[x] < pair_a_[y] || (pair_a_[x] == pair_a_[y] && pair_b_[x] < pair_b_[y]);
  });
  permute(pair_a_, idx);
  permute(pair_b_, idx);
  permute(pair_shear_, idx);
  permute(pair_ref_overlap_, idx);
  for (auto& c : wall_contacts_) c.sphere = old_to_new_sphere[c.sphere];
  std::sort(wall_contacts_.begin(), wall_contacts_.end(),
            [](const WallContact& x, const WallContact& y) {
              return x.wall < y.wall || (x.wall == y.wall && x.sphere < y.sphere);
            });
  bond_csr_start_.clear();
}

// ---------------------------------------------------------------------------------------
// time step

double Simulation::update_timestep() {
  if (options_.fixed_timestep_s > 0.0) {
    dt_ = options_.fixed_timestep_s;
    dt_set_ = true;
    return dt_;
  }
  return std::visit([&](const auto& law) { return update_timestep_with(law); }, contact_law_);
}

template <class Law>
double Simulation::update_timestep_with(const Law& law) {
  const std::size_t ng = grain_count();
  std::vector<double> k_tran(ng, 0.0), k_rot(ng, 0.0);
  auto lever2 = [&](std::uint32_t s) {
    const double r = sphere_rad_[s];
    return (sphere_pos_[s] - grain_pos_[sphere_grain_[s]]).squaredNorm() + r * r;
  };
  for (std::size_t k = 0; k < pair_a_.size(); ++k) {
    const std::uint32_t a = pair_a_[k], b = pair_b_[k];
    const auto k_c = law.pair_stiffness(sphere_rad_[a], sphere_rad_[b]);
    k_tran[sphere_grain_[a]] += k_c.normal;
    k_tran[sphere_grain_[b]] += k_c.normal;
    k_rot[sphere_grain_[a]] += k_c.shear * lever2(a);
    k_rot[sphere_grain_[b]] += k_c.shear * lever2(b);
  }
  for (std::size_t k = 0; k < bond_a_.size(); ++k) {
    if (!bond_intact_[k]) continue;
    const auto k_b =
        bond_law_.time_step_stiffness(physics::BondSection::of_radius(bond_radius(k)),
                                      sphere_rad_[bond_a_[k]], sphere_rad_[bond_b_[k]]);
    for (std::uint32_t s : {bond_a_[k], bond_b_[k]}) {
      k_tran[sphere_grain_[s]] += k_b.normal;
      k_rot[sphere_grain_[s]] += k_b.rotational + k_b.shear * lever2(s);
    }
  }
  for (const auto& c : wall_contacts_) {
    const auto k_w = law.wall_stiffness(sphere_rad_[c.sphere]);
    k_tran[sphere_grain_[c.sphere]] += k_w.normal;
    k_rot[sphere_grain_[c.sphere]] += k_w.shear * lever2(c.sphere);
  }
  double dt = std::numeric_limits<double>::infinity();
  for (std::size_t g = 0; g < ng; ++g) {
    if (grain_fixed_[g]) continue;
    const double m = inertial_mass(g);
    const double imin = options_.density_scaling * grain_inertia_[g].minCoeff();
    if (k_tran[g] > 0.0) dt = std::min(dt, std::sqrt(m / k_tran[g]));
    if (k_rot[g] > 0.0) dt = std::min(dt, std::sqrt(imin / k_rot[g]));
  }
  if (!std::isfinite(dt)) {
    // no interaction yet: the stiffest possible single contact of the smallest grain
    double mmin = std::numeric_limits<double>::infinity();
    for (std::size_t g = 0; g < ng; ++g) mmin = std::min(mmin, inertial_mass(g));
    const double kn = law.wall_stiffness(max_radius_).normal;
    dt = std::sqrt(mmin / (12.0 * kn));
  }
  dt_ = options_.timestep_safety * dt;
  dt_set_ = true;
  return dt_;
}

// ---------------------------------------------------------------------------------------
// forces

Vec3 Simulation::sphere_velocity_at(std::uint32_t s, const Vec3& point, Vec3* grain_w) const {
  const std::uint32_t g = sphere_grain_[s];
  if (grain_w) *grain_w = grain_angvel_[g];
  return grain_vel_[g] + grain_angvel_[g].cross(point - grain_pos_[g]);
}

void Simulation::compute_forces() {
  // the law is chosen here, once per pass: the passes below are compiled for each law
  std::visit([&](const auto& law) { compute_forces_with(law); }, contact_law_);
}

template <class Law>
void Simulation::compute_forces_with(const Law& law) {
  const double dt = dt_;
  const bool energy = options_.track_energy;
  const bool needs_meff = law.needs_effective_mass();
  const physics::ParallelBondLaw& bond_law = bond_law_;
  const std::size_t ng = grain_count();
  const Vec3 gravity = options_.gravity;
  // contact strain, friction, dashpot, max overlap ratio, its pair, a bond broke
  constexpr std::size_t W = 6;
  chunk_scratch_.assign(chunk_count(ng, kGrainChunk) * W, 0.0);
  std::vector<std::uint8_t>& broke = bond_broke_;

  // One pass over the grains: each grain computes the pairs and bonds it owns (those of
  // its spheres with the lower index), sums its own side at once and leaves the other
  // side in pair_other_/bond_other_ for integrate() to gather (that grain has a higher
  // index, so in a serial run its entries are complete when it is reached). One template
  // for both records (OwnedArrays): one-sphere grains read GrainKin per grain (the sphere
  // is the grain: lever arms from the sphere's centre, the inertial mass from the grain's
  // mass), clumps SphereKin per sphere (lever arms from the grain's centre, the inertial
  // mass in the record). Every array as a raw __restrict pointer, and the constants copied
  // into the pass: the byte stores (pair_live_, broke) may alias anything and otherwise
  // force the compiler to reload every data pointer for every interaction.
  const double mass_scale = options_.density_scaling;
  const simd4::BondConstants consts4{dt, bond_law};
  const auto nbonds = static_cast<std::uint32_t>(bond_a_.size());
  auto owned = [&]<class Kin>(const OwnedArrays<Kin>& arrays,
                              const simd4::BondArraysOf<Kin>& bond_arrays, std::size_t chunk,
                              std::size_t begin, std::size_t end) __attribute__((flatten)) {
    constexpr bool clump = std::is_same_v<Kin, SphereKin>;
    const OwnedArrays<Kin> q = arrays;
    const simd4::BondArraysOf<Kin> bonds4 = bond_arrays;
    const simd4::BondConstants c4 = consts4;
    const Law lw = law;
    const double h = dt, ms = mass_scale;
    const bool meff = needs_meff;
    const Vec3 grav = gravity;
    const std::uint32_t nb = nbonds;
    double strain = 0.0, slip = 0.0, dash = 0.0, worst = 0.0, worst_k = 0.0, any_broke = 0.0;
    // the bonds of kBondBlock grains at a time, four by four (bond_kernel4.hpp); each
    // grain then sums its pairs and its bonds' own sides in order
    constexpr std::size_t kBondBlock = 16;
    static thread_local std::vector<Vec3> own_buffer;
    for (std::size_t g0 = begin; g0 < end; g0 += kBondBlock) {
      const std::size_t g1 = std::min(end, g0 + kBondBlock);
      const std::uint32_t K0 = q.bond_start[g0], K1 = q.bond_start[g1];
      if (own_buffer.size() < 2 * static_cast<std::size_t>(K1 - K0) + 8)
        own_buffer.resize(2 * static_cast<std::size_t>(K1 - K0) + 8);
      Vec3* const own = own_buffer.data();
      for (std::uint32_t k = K0; k < K1; k += 4) {
        if constexpr (!clump) {
          // the partners and the slots of the bonds two groups ahead (at 200 000 grains
          // they are cache misses)
          for (std::uint32_t j = k + 8; j < std::min(k + 12, nb); ++j) {
            const char* pa = reinterpret_cast<const char*>(&bonds4.kin[bonds4.a[j]]);
            const char* pb = reinterpret_cast<const char*>(&bonds4.kin[bonds4.b[j]]);
            __builtin_prefetch(pa);
            __builtin_prefetch(pa + 64);
            __builtin_prefetch(pb);
            __builtin_prefetch(pb + 64);
            const char* o = reinterpret_cast<const char*>(&bonds4.other[2 * bonds4.slot[j]]);
            __builtin_prefetch(o, 1);
            __builtin_prefetch(o + 47, 1);
          }
        }
        if (simd4::bond_step4(bonds4, c4, k, static_cast<int>(std::min<std::uint32_t>(4, K1 - k)),
                              own + 2 * (k - K0)))
          any_broke = 1.0;
      }
      for (std::size_t g = g0; g < g1; ++g) {
        Vec3 fg = q.fext[g] + q.mass[g] * grav;
        Vec3 tg = Vec3::Zero();
        // contacts
        for (std::uint32_t k = q.pair_start[g]; k < q.pair_start[g + 1]; ++k) {
          const std::uint32_t a = q.pa[k], b = q.pb[k];
          const Kin& A = q.kin[a];
          const Kin& B = q.kin[b];
          const Vec3 d = B.x - A.x;
          const double ra = A.r, rb = B.r;
          const double rsum = ra + rb;
          const double dist2 = d.squaredNorm();
          if (dist2 >= rsum * rsum) {
            // apart: the pair forgets its history and its δ⁰
            if (q.plive[k]) {
              q.pshear[k].setZero();
              q.pref[k] = 0.0;
              q.pother[2 * q.pslot[k]].setZero();
              q.pother[2 * q.pslot[k] + 1].setZero();
              q.pfn[k] = 0.0;
              q.plive[k] = 0;
            }
            continue;
          }
          const double dist = std::sqrt(dist2);
          const double overlap = rsum - dist;
          // the law acts on δ − δ⁰ (docs/physics.md §2.1): a pair overlapping by no more
          // than its reference overlap carries nothing, but keeps δ⁰
          const double law_overlap = overlap - q.pref[k];
          if (law_overlap <= 0.0) {
            q.pshear[k].setZero();
            q.pother[2 * q.pslot[k]].setZero();
            q.pother[2 * q.pslot[k] + 1].setZero();
            q.pfn[k] = 0.0;
            continue;
          }
          const Vec3 n = d / dist;
          const Vec3 c = A.x + (ra - 0.5 * overlap) * n;
          Vec3 xa, xb;  // lever arms from the grains' centres
          if constexpr (clump) {
            xa = c - A.xg;
            xb = c - B.xg;
          } else {
            xa = c - A.x;
            xb = c - B.x;
          }
          const Vec3 v = (B.v + B.w.cross(xb)) - (A.v + A.w.cross(xa));
          physics::ContactPair cp;
          cp.ra = ra;
          cp.rb = rb;
          if (meff) {
            if constexpr (clump) {
              cp.effective_mass = physics::effective_mass(A.inertial_mass, B.inertial_mass);
            } else {
              cp.effective_mass = physics::effective_mass(q.fixed[a] ? 0.0 : q.mass[a] * ms,
                                                          q.fixed[b] ? 0.0 : q.mass[b] * ms);
            }
          }
          const double spin = 0.5 * (A.w + B.w).dot(n);
          const auto r = lw.pair_step(cp, n, law_overlap, v, spin, h, q.pshear[k]);
          fg += r.force_on_a;
          tg += xa.cross(r.force_on_a);
          const std::uint32_t e = q.pslot[k];
          q.pother[2 * e] = -r.force_on_a;
          q.pother[2 * e + 1] = -xb.cross(r.force_on_a);
          q.pfn[k] = r.normal_force;
          q.plive[k] = 1;
          strain += r.strain_energy;
          slip += r.slip_dissipation;
          dash += r.dashpot_dissipation;
          const double ratio = law_overlap / std::min(ra, rb);
          if (ratio > worst) {
            worst = ratio;
            worst_k = static_cast<double>(k);
          }
        }
        // parallel bonds: their own sides, computed above, in bond order
        for (std::uint32_t k = q.bond_start[g]; k < q.bond_start[g + 1]; ++k) {
          if (!q.intact[k] || q.broke[k]) continue;
          fg += own[2 * (k - K0)];
          tg += own[2 * (k - K0) + 1];
        }
        q.force[g] = fg;
        q.torque[g] = tg;
      }
    }
    double* p = &chunk_scratch_[chunk * W];
    p[0] = strain;
    p[1] = slip;
    p[2] = dash;
    p[3] = worst;
    p[4] = worst_k;
    p[5] = any_broke;
  };
  const auto owned_arrays = [&]<class Kin>(const std::vector<Kin>& kin) {
    return OwnedArrays<Kin>{kin.data(),
                            grain_fext_.data(),
                            grain_mass_.data(),
                            grain_fixed_.data(),
                            pair_owner_start_.data(),
                            pair_a_.data(),
                            pair_b_.data(),
                            pair_slot_.data(),
                            pair_shear_.data(),
                            pair_ref_overlap_.data(),
                            pair_other_.data(),
                            pair_fn_.data(),
                            pair_live_.data(),
                            bond_owner_start_.data(),
                            bond_intact_.data(),
                            bond_broke_.data(),
                            grain_force_.data(),
                            grain_torque_.data()};
  };
  const auto bond_arrays = [&]<class Kin>(const std::vector<Kin>& kin) {
    return simd4::BondArraysOf<Kin>{kin.data(),         bond_a_.data(),      bond_b_.data(),
                                    bond_slot_.data(),  bond_intact_.data(), bond_sigma_c_.data(),
                                    bond_tau_c_.data(), bond_radius_.data(), bond_state_.data(),
                                    bond_other_.data(), bond_broke_.data()};
  };
  const auto single_arrays = owned_arrays(kin_);
  const auto single_bonds = bond_arrays(kin_);
  const auto clump_arrays = owned_arrays(sphere_kin_);
  const auto clump_bonds = bond_arrays(sphere_kin_);
  const bool single = all_single_spheres_;
  // a chunk's work: the pairs and bonds its grains own, and the grains themselves
  const auto owned_work = [&](std::size_t c) {
    const std::size_t g0 = c * kGrainChunk, g1 = std::min(ng, g0 + kGrainChunk);
    return static_cast<double>(pair_owner_start_[g1] - pair_owner_start_[g0]) +
           static_cast<double>(bond_owner_start_[g1] - bond_owner_start_[g0]) +
           static_cast<double>(g1 - g0);
  };
  parallel_chunks_balanced(ng, kGrainChunk, owned_work, force_costs_,
                           [&](std::size_t chunk, std::size_t begin, std::size_t end) {
                             if (single) {
                               owned(single_arrays, single_bonds, chunk, begin, end);
                             } else {
                               owned(clump_arrays, clump_bonds, chunk, begin, end);
                             }
                           });
  double contact_strain = 0.0, friction = 0.0, dashpot = 0.0;
  max_overlap_ratio_ = 0.0;
  for (std::size_t c = 0; c * W < chunk_scratch_.size(); ++c) {
    const double* p = &chunk_scratch_[c * W];
    contact_strain += p[0];
    friction += p[1];
    dashpot += p[2];
    if (p[3] > max_overlap_ratio_) {
      max_overlap_ratio_ = p[3];
      max_overlap_pair_ = static_cast<std::uint32_t>(p[4]);
    }
  }

  // broken bonds, in bond order (only chunks that saw a break are scanned)
  for (std::size_t c = 0; c * W < chunk_scratch_.size(); ++c) {
    if (chunk_scratch_[c * W + 5] == 0.0) continue;
    const std::size_t g0 = c * kGrainChunk, g1 = std::min(ng, g0 + kGrainChunk);
    for (std::size_t k = bond_owner_start_[g0]; k < bond_owner_start_[g1]; ++k) {
      if (!broke[k]) continue;
      const auto sec = physics::BondSection::of_radius(bond_radius(k));
      CrackEvent ev;
      ev.time_s = time_;
      ev.step = steps_;
      ev.bond = bond_id_[k];
      ev.grain_a = grain_id_[sphere_grain_[bond_a_[k]]];
      ev.grain_b = grain_id_[sphere_grain_[bond_b_[k]]];
      bond_geometry(k, ev.position, ev.normal);
      ev.mode = broke[k] == 1 ? CrackMode::Tensile : CrackMode::Shear;
      ev.tensile_stress_pa = bond_law_.tensile_stress(sec, bond_state_[k]);
      ev.shear_stress_pa = bond_law_.shear_stress(sec, bond_state_[k]);
      ev.radius_m = bond_radius(k);
      cracks_.push_back(ev);
      if (energy) {
        energy_.bond_breakage += bond_strain_energy(k);
      }
      bond_state_[k] = {};
      bond_intact_[k] = 0;
      broke[k] = 0;
      --intact_bonds_;
    }
  }

  // walls: few contacts, summed sequentially (deterministic)
  for (auto& p : planes_) {
    p.force_on_wall.setZero();
    p.contacts = 0;
    p.contact_stiffness_sum = 0.0;
  }
  for (auto& c : cylinders_) {
    c.radial_force_n = 0.0;
    c.contacts = 0;
    c.contact_stiffness_sum = 0.0;
  }
  for (auto& wc : wall_contacts_) {
    const std::uint32_t s = wc.sphere, g = sphere_grain_[s];
    const Vec3& x = sphere_pos_[s];
    const double r = sphere_rad_[s];
    Vec3 n;  // from the sphere towards the wall
    double gap;
    Vec3 wall_v;
    double wall_mu;
    const bool is_plane = wc.wall < planes_.size();
    if (is_plane) {
      const auto& p = planes_[wc.wall];
      n = -p.normal;
      gap = (x - p.point).dot(p.normal) - r;
      wall_v = p.velocity;
      wall_mu = p.friction_coefficient;
    } else {
      const auto& cyl = cylinders_[wc.wall - planes_.size()];
      Vec3 rho = x - cyl.axis_point;
      rho -= rho.dot(cyl.axis) * cyl.axis;
      const double rn = rho.norm();
      n = rn > 0 ? Vec3(rho / rn) : Vec3::UnitX();
      gap = cyl.radius_m - rn - r;
      wall_v = cyl.radial_velocity_m_s * n;
      wall_mu = cyl.friction_coefficient;
    }
    if (gap >= 0.0) {
      wc.touching = false;
      wc.shear.setZero();
      wc.force.setZero();
      continue;
    }
    const double overlap = -gap;
    const Vec3 c = x + (r - 0.5 * overlap) * n;
    const Vec3 xg = c - grain_pos_[g];
    const Vec3 v = wall_v - (grain_vel_[g] + grain_angvel_[g].cross(xg));
    physics::ContactPair cp;
    cp.ra = r;
    cp.wall_friction = wall_mu;
    if (needs_meff) cp.effective_mass = grain_fixed_[g] ? 0.0 : inertial_mass(g);
    const auto res = law.wall_step(cp, n, overlap, v, 0.5 * grain_angvel_[g].dot(n), dt, wc.shear);
    const double kn = law.wall_stiffness(r).normal;
    wc.touching = true;
    wc.force = res.force_on_a;
    wc.point = c;
    wc.kn = kn;
    grain_force_[g] += res.force_on_a;
    grain_torque_[g] += xg.cross(res.force_on_a);
    contact_strain += res.strain_energy;
    friction += res.slip_dissipation;
    dashpot += res.dashpot_dissipation;
    if (is_plane) {
      auto& p = planes_[wc.wall];
      p.force_on_wall -= res.force_on_a;
      ++p.contacts;
      p.contact_stiffness_sum += kn;
    } else {
      auto& cyl = cylinders_[wc.wall - planes_.size()];
      cyl.radial_force_n -= res.force_on_a.dot(n);  // outward push of the grain on the wall
      ++cyl.contacts;
      cyl.contact_stiffness_sum += kn;
    }
  }
  if (energy) {
    energy_.contact_strain = contact_strain;
    energy_.friction += friction;
    energy_.dashpot += dashpot;
  }
}

// ---------------------------------------------------------------------------------------
// integration

void Simulation::integrate() {
  const double dt = dt_;
  const double alpha = material_.local_damping;
  const double scale = options_.density_scaling;
  const std::size_t ng = grain_count();
  constexpr std::size_t W = 5;  // kinetic, damping, external work, max motion², nonfinite
  chunk_scratch_.assign(chunk_count(ng, kGrainChunk) * W, 0.0);
  const Vec3 gravity = options_.gravity;
  const bool single = all_single_spheres_;
  // one-sphere grains: the same update on raw pointers (the byte loads and the stores
  // through several vectors otherwise make the compiler reload every data pointer)
  auto integrate_single = [&, dt, alpha, scale, gravity](std::size_t chunk, std::size_t begin,
                                                         std::size_t end) {
    const std::uint32_t* __restrict pcsr = pair_csr_start_.data();
    const std::uint32_t* __restrict bcsr = bond_csr_start_.data();
    const Vec3* __restrict pother = pair_other_.data();
    const Vec3* __restrict bother = bond_other_.data();
    Vec3* __restrict force = grain_force_.data();
    Vec3* __restrict torque = grain_torque_.data();
    const std::uint8_t* __restrict fixed = grain_fixed_.data();
    const Vec3* __restrict fext = grain_fext_.data();
    const double* __restrict mass = grain_mass_.data();
    const Vec3* __restrict inertia = grain_inertia_.data();
    Vec3* __restrict vel = grain_vel_.data();
    Vec3* __restrict angvel = grain_angvel_.data();
    Vec3* __restrict pos = grain_pos_.data();
    Vec3* __restrict spos = sphere_pos_.data();
    const Vec3* __restrict sref = sphere_ref_pos_.data();
    GrainKin* __restrict kinm = kin_.data();
    double kin = 0.0, damp = 0.0, ext = 0.0, motion2 = 0.0, bad = 0.0;
    for (std::size_t g = begin; g < end; ++g) {
      Vec3 f = force[g];
      Vec3 t = torque[g];
      add_other_sides(pcsr, pother, g, f, t);
      add_other_sides(bcsr, bother, g, f, t);
      force[g] = f;
      torque[g] = t;
      Vec3 v = vel[g];
      Vec3 w = angvel[g];
      if (fixed[g]) {
        ext -= (f - fext[g] - mass[g] * gravity).dot(v) * dt + t.dot(w) * dt;
      } else {
        const double m = mass[g] * scale;
        const DampedStep tr = damped_step(v, f, m, dt, alpha);
        damp -= tr.damping.dot(tr.v_avg) * dt;
        ext += (fext[g] + mass[g] * gravity).dot(tr.v_avg) * dt;
        v = tr.v_new;
        kin += 0.5 * m * tr.v_avg.squaredNorm();
        const double I = inertia[g].x() * scale;
        const DampedStep rot = damped_step(w, t, I, dt, alpha);
        damp -= rot.damping.dot(rot.v_avg) * dt;
        w = rot.v_new;
        kin += 0.5 * I * rot.v_avg.squaredNorm();
      }
      const Vec3 x = pos[g] + v * dt;
      vel[g] = v;
      angvel[g] = w;
      pos[g] = x;
      if (!all_finite(x) || !all_finite(v) || !all_finite(w)) bad = 1.0;
      spos[g] = x;
      motion2 = std::max(motion2, (x - sref[g]).squaredNorm());
      GrainKin& kg = kinm[g];
      kg.x = x;
      kg.v = v;
      kg.w = w;
    }
    double* p = &chunk_scratch_[chunk * W];
    p[0] = kin;
    p[1] = damp;
    p[2] = ext;
    p[3] = motion2;
    p[4] = bad;
  };
  // a chunk's work: the other sides its grains gather, their update (a clump's rotation
  // costs about as much as a few gathered sides) and their spheres
  const auto integrate_work = [&](std::size_t c) {
    const std::size_t g0 = c * kGrainChunk, g1 = std::min(ng, g0 + kGrainChunk);
    const std::size_t s0 = grain_first_sphere_[g0];
    const std::size_t s1 = g1 < ng ? grain_first_sphere_[g1] : sphere_count();
    return static_cast<double>(pair_csr_start_[g1] - pair_csr_start_[g0]) +
           static_cast<double>(bond_csr_start_[g1] - bond_csr_start_[g0]) +
           4.0 * static_cast<double>(g1 - g0) + 2.0 * static_cast<double>(s1 - s0);
  };
  if (single) {
    parallel_chunks_balanced(ng, kGrainChunk, integrate_work, integrate_costs_, integrate_single);
  } else
    parallel_chunks_balanced(
        ng, kGrainChunk, integrate_work, integrate_costs_,
        [&, dt, alpha, scale, gravity](std::size_t chunk, std::size_t begin, std::size_t end) {
          // raw pointers, as integrate_single (the byte loads and the stores through several
          // vectors otherwise make the compiler reload every data pointer)
          const std::uint32_t* __restrict pcsr = pair_csr_start_.data();
          const std::uint32_t* __restrict bcsr = bond_csr_start_.data();
          const Vec3* __restrict pother = pair_other_.data();
          const Vec3* __restrict bother = bond_other_.data();
          Vec3* __restrict force = grain_force_.data();
          Vec3* __restrict torque = grain_torque_.data();
          const std::uint8_t* __restrict fixed = grain_fixed_.data();
          const Vec3* __restrict fext = grain_fext_.data();
          const double* __restrict mass = grain_mass_.data();
          const Vec3* __restrict inertia = grain_inertia_.data();
          Vec3* __restrict vel = grain_vel_.data();
          Vec3* __restrict angvel = grain_angvel_.data();
          Vec3* __restrict angmom = grain_angmom_.data();
          Quat* __restrict quat = grain_q_.data();
          Vec3* __restrict pos = grain_pos_.data();
          const std::uint32_t* __restrict first = grain_first_sphere_.data();
          const std::uint32_t* __restrict nsph = grain_nsph_.data();
          Vec3* __restrict spos = sphere_pos_.data();
          const Vec3* __restrict soff = sphere_offset_.data();
          const Vec3* __restrict sref = sphere_ref_pos_.data();
          const double* __restrict srad = sphere_rad_.data();
          SphereKin* __restrict skin = sphere_kin_.data();
          double kin = 0.0, damp = 0.0, ext = 0.0, motion2 = 0.0, bad = 0.0;
          for (std::size_t g = begin; g < end; ++g) {
            // the other sides of the grain's interactions (its own sides and the walls are in
            // grain_force_/grain_torque_ already), in CSR order
            Vec3 f = force[g];
            Vec3 t = torque[g];
            // read in sequence: the owners left them in this grain's slots
            add_other_sides(pcsr, pother, g, f, t);
            add_other_sides(bcsr, bother, g, f, t);
            force[g] = f;
            torque[g] = t;
            const std::uint32_t s0 = first[g], ns = nsph[g];
            if (fixed[g]) {
              // kinematic grain: moves with its prescribed velocities; the work it does on
              // the others enters the boundary work
              ext -= (f - fext[g] - mass[g] * gravity).dot(vel[g]) * dt + t.dot(angvel[g]) * dt;
            } else {
              const double m = mass[g] * scale;
              const DampedStep tr = damped_step(vel[g], f, m, dt, alpha);
              damp -= tr.damping.dot(tr.v_avg) * dt;
              ext += (fext[g] + mass[g] * gravity).dot(tr.v_avg) * dt;
              vel[g] = tr.v_new;
              kin += 0.5 * m * tr.v_avg.squaredNorm();
              if (ns == 1) {
                const double I = inertia[g].x() * scale;
                const DampedStep rot = damped_step(angvel[g], t, I, dt, alpha);
                damp -= rot.damping.dot(rot.v_avg) * dt;
                angvel[g] = rot.v_new;
                kin += 0.5 * I * rot.v_avg.squaredNorm();
              } else {
                const Vec3 w = angvel[g];
                const Vec3 td = local_damping(t, w, alpha);
                const Vec3 tt = t + td;
                const Vec3 L_old = angmom[g];
                const Vec3 L_new = L_old + tt * dt;
                const Vec3 L_mid = L_old + tt * (0.5 * dt);
                const Vec3 Iinv = (inertia[g] * scale).cwiseInverse();
                Quat q = quat[g];
                auto qdot = [](const Quat& qq, const Vec3& wb) {
                  const Quat p = qq * Quat(0.0, wb.x(), wb.y(), wb.z());
                  return Quat(0.5 * p.w(), 0.5 * p.x(), 0.5 * p.y(), 0.5 * p.z());
                };
                const Vec3 wb_t = Iinv.cwiseProduct(q.conjugate() * L_mid);
                Quat qh = qdot(q, wb_t);
                Quat q_half(q.w() + 0.5 * dt * qh.w(), q.x() + 0.5 * dt * qh.x(),
                            q.y() + 0.5 * dt * qh.y(), q.z() + 0.5 * dt * qh.z());
                q_half.normalize();
                const Vec3 wb_half = Iinv.cwiseProduct(q_half.conjugate() * L_new);
                const Quat qd = qdot(q_half, wb_half);
                Quat q_new(q.w() + dt * qd.w(), q.x() + dt * qd.x(), q.y() + dt * qd.y(),
                           q.z() + dt * qd.z());
                q_new.normalize();
                const Vec3 w_new = q_half * wb_half;
                damp -= td.dot(0.5 * (w + w_new)) * dt;
                angmom[g] = L_new;
                angvel[g] = w_new;
                quat[g] = q_new;
                kin += 0.5 * wb_t.dot(q.conjugate() * L_mid);  // at time t, like the strains
              }
            }
            pos[g] += vel[g] * dt;
            if (fixed[g] && ns > 1 && angvel[g].squaredNorm() > 0.0) {
              const Vec3 w = angvel[g] * dt;
              const double angle = w.norm();
              quat[g] = (Quat(Eigen::AngleAxisd(angle, w / angle)) * quat[g]).normalized();
            }
            const Vec3 x = pos[g];
            const Vec3 v = vel[g], w = angvel[g];
            if (!all_finite(x) || !all_finite(v) || !all_finite(w)) bad = 1.0;
            // the packed mirror the next force pass reads (refresh_kin writes the same)
            const double m_inertial = fixed[g] ? 0.0 : mass[g] * scale;
            if (ns == 1) {
              spos[s0] = x;
              motion2 = std::max(motion2, (x - sref[s0]).squaredNorm());
              skin[s0] = {x, srad[s0], x, m_inertial, v, w};
            } else {
              const Mat3 R = quat[g].toRotationMatrix();
              for (std::uint32_t s = s0; s < s0 + ns; ++s) {
                const Vec3 xs = x + R * soff[s];
                spos[s] = xs;
                motion2 = std::max(motion2, (xs - sref[s]).squaredNorm());
                skin[s] = {xs, srad[s], x, m_inertial, v, w};
              }
            }
          }
          double* p = &chunk_scratch_[chunk * W];
          p[0] = kin;
          p[1] = damp;
          p[2] = ext;
          p[3] = motion2;
          p[4] = bad;
        });
  double kin = 0.0, damp = 0.0, ext = 0.0, motion2 = 0.0, bad = 0.0;
  for (std::size_t c = 0; c * W < chunk_scratch_.size(); ++c) {
    const double* p = &chunk_scratch_[c * W];
    kin += p[0];
    damp += p[1];
    ext += p[2];
    motion2 = std::max(motion2, p[3]);
    bad = std::max(bad, p[4]);
  }
  max_sphere_motion_ = std::sqrt(motion2);
  if (options_.track_energy) {
    energy_.kinetic = kin;
    energy_.local_damping += damp;
    energy_.boundary_work += ext;
  }
  if (bad > 0.0) {
    for (std::size_t g = 0; g < ng; ++g) {
      if (!all_finite(grain_pos_[g]) || !all_finite(grain_vel_[g]) ||
          !all_finite(grain_angvel_[g])) {
        throw InstabilityError(fmt::format(
            "grain {} (id {}) has a non-finite position or velocity at step {} (t = {:.6g} s). "
            "Likely cause: the time step {:.3g} s is too large for the stiffnesses (contact "
            "modulus {:.3g} GPa, bond modulus {:.3g} GPa) or a grain with a tiny mass. Remedy: "
            "lower engine timestep_safety (now {}), check the moduli and the grain sizes.",
            g, grain_id_[g], steps_, time_, dt_, material_.contact_modulus_pa * 1e-9,
            material_.bond_modulus_pa * 1e-9, options_.timestep_safety));
      }
    }
  }
}

void Simulation::move_walls() {
  const double dt = dt_;
  double work = 0.0;
  for (std::size_t w = 0; w < planes_.size(); ++w) {
    auto& p = planes_[w];
    if (p.servo.enabled) {
      double gain = p.servo.gain;
      if (gain <= 0.0) {
        gain = p.contact_stiffness_sum > 0.0 ? p.servo.relaxation / (p.contact_stiffness_sum * dt)
                                             : std::numeric_limits<double>::infinity();
      }
      double vn = gain * (p.servo.target - p.normal_force());
      vn = std::clamp(vn, -p.servo.max_speed_m_s, p.servo.max_speed_m_s);
      p.velocity = vn * p.normal;
    }
    // work done on the grains by the wall during this step (force of wall on grains · v dt)
    work += (-p.force_on_wall).dot(p.velocity) * dt;
    const Vec3 step = p.velocity * dt;
    p.point += step;
    p.displacement += step;
    wall_motion_since_rebuild_[w] += step.norm();
  }
  for (std::size_t w = 0; w < cylinders_.size(); ++w) {
    auto& c = cylinders_[w];
    if (c.servo.enabled) {
      const double area = 2.0 * kPi * c.radius_m * c.height_m;
      double gain = c.servo.gain;
      if (gain <= 0.0) {
        gain = c.contact_stiffness_sum > 0.0 ? c.servo.relaxation / (c.contact_stiffness_sum * dt)
                                             : std::numeric_limits<double>::infinity();
      }
      double vr = -gain * (c.servo.target * area - c.radial_force_n);
      c.radial_velocity_m_s = std::clamp(vr, -c.servo.max_speed_m_s, c.servo.max_speed_m_s);
    }
    work += -c.radial_force_n * c.radial_velocity_m_s * dt;
    c.radius_m += c.radial_velocity_m_s * dt;
    if (!(c.radius_m > 0.0)) {
      throw InstabilityError(
          fmt::format("cylinder wall '{}' closed to radius {:.3g} m: the servo "
                      "found no grains. Remedy: start the wall closer to the "
                      "specimen or lower its max speed.",
                      c.name, c.radius_m));
    }
    wall_motion_since_rebuild_[planes_.size() + w] += std::fabs(c.radial_velocity_m_s * dt);
  }
  if (options_.track_energy) energy_.boundary_work += work;
}

void Simulation::check_stability() {
  if (max_overlap_ratio_ > options_.max_overlap_fraction && max_overlap_pair_ < pair_a_.size()) {
    const std::uint32_t a = pair_a_[max_overlap_pair_], b = pair_b_[max_overlap_pair_];
    throw InstabilityError(fmt::format(
        "excessive overlap at step {} (t = {:.6g} s): spheres {} (grain id {}) and {} (grain id "
        "{}) overlap by {:.1f} % of the smaller radius at {}. Likely cause: loading too fast "
        "or contact stiffness too low for the applied stress. Remedy: lower the loading rate, "
        "raise the contact modulus, or lower the time step safety factor (now {}).",
        steps_, time_, a, grain_id_[sphere_grain_[a]], b, grain_id_[sphere_grain_[b]],
        100.0 * max_overlap_ratio_, vec_str(sphere_pos_[a]), options_.timestep_safety));
  }
  for (std::size_t g = 0; g < grain_count(); ++g) {
    const Vec3& x = grain_pos_[g];
    if ((x.array() < domain_lo_.array()).any() || (x.array() > domain_hi_.array()).any()) {
      throw InstabilityError(fmt::format(
          "grain {} (id {}) escaped the domain at step {} (t = {:.6g} s): position {}, velocity "
          "{:.3g} m/s. Likely cause: an unstable time step or a grain pushed through a wall by "
          "an excessive overlap. Remedy: lower the time step safety factor (now {}) or the "
          "loading rate.",
          g, grain_id_[g], steps_, time_, vec_str(x), grain_vel_[g].norm(),
          options_.timestep_safety));
    }
  }
  if (options_.track_energy) {
    const double budget = std::fabs(energy_.boundary_work) + energy_.initial +
                          energy_.contact_strain + bond_strain_energy();
    if (energy_.kinetic > 10.0 * budget && energy_.kinetic > 1e-18) {
      std::size_t worst = 0;
      for (std::size_t g = 1; g < grain_count(); ++g) {
        if (grain_vel_[g].squaredNorm() > grain_vel_[worst].squaredNorm()) worst = g;
      }
      throw InstabilityError(fmt::format(
          "runaway kinetic energy at step {} (t = {:.6g} s): {:.3g} J exceeds ten times all the "
          "energy put in ({:.3g} J); fastest grain {} (id {}) at {:.3g} m/s. Likely cause: the "
          "time step {:.3g} s is above the stability limit. Remedy: lower the time step safety "
          "factor (now {}).",
          steps_, time_, energy_.kinetic, budget, worst, grain_id_[worst], grain_vel_[worst].norm(),
          dt_, options_.timestep_safety));
    }
  }
}

void Simulation::step() {
  if (needs_rebuild()) rebuild_neighbours();
  if (options_.track_energy && !energy_started_) reset_energy_tracking();
  if (bond_csr_start_.empty()) build_grain_interaction_index();
  if (!dt_set_) update_timestep();
  if (kin_stale_) refresh_kin();
  compute_forces();
  integrate();
  move_walls();
  time_ += dt_;
  ++steps_;
  if (options_.check_every_steps > 0 &&
      steps_ % static_cast<std::uint64_t>(options_.check_every_steps) == 0) {
    check_stability();
  }
}

void Simulation::refresh_kin() {
  kin_stale_ = false;
  if (!all_single_spheres_) {
    kin_.clear();
    if (sphere_kin_.size() != sphere_count()) {
      sphere_kin_.resize(sphere_count());
      move_to_huge_pages(sphere_kin_);
    }
    for (std::size_t s = 0; s < sphere_kin_.size(); ++s) {
      const std::uint32_t g = sphere_grain_[s];
      sphere_kin_[s] = {sphere_pos_[s], sphere_rad_[s],
                        grain_pos_[g],  grain_fixed_[g] ? 0.0 : inertial_mass(g),
                        grain_vel_[g],  grain_angvel_[g]};
    }
    return;
  }
  sphere_kin_.clear();
  if (kin_.size() != grain_count()) {
    kin_.resize(grain_count());
    move_to_huge_pages(kin_);
  }
  for (std::size_t g = 0; g < kin_.size(); ++g)
    kin_[g] = {grain_pos_[g], sphere_rad_[g], grain_vel_[g], grain_angvel_[g]};
}

void Simulation::run(std::uint64_t steps) {
  for (std::uint64_t i = 0; i < steps; ++i) step();
}

void Simulation::reset_energy_tracking() {
  // after a step the budget's state terms are those of that step (time t, consistent);
  // before the first step they are computed from the initial state
  if (steps_ == 0) refresh_energy();
  EnergyBudget fresh;
  fresh.kinetic = energy_.kinetic;
  fresh.contact_strain = energy_.contact_strain;
  fresh.bond_strain = bond_strain_energy();
  fresh.initial = fresh.stored();
  energy_ = fresh;
  energy_started_ = true;
}

double Simulation::kinetic_energy() const {
  double kin = 0.0;
  for (std::size_t g = 0; g < grain_count(); ++g) {
    if (grain_fixed_[g]) continue;
    kin += 0.5 * inertial_mass(g) * grain_vel_[g].squaredNorm();
    if (grain_nsph_[g] == 1) {
      kin +=
          0.5 * options_.density_scaling * grain_inertia_[g].x() * grain_angvel_[g].squaredNorm();
    } else {
      kin += 0.5 * grain_angvel_[g].dot(grain_angmom_[g]);
    }
  }
  return kin;
}

const EnergyBudget& Simulation::refresh_energy() {
  energy_.kinetic = kinetic_energy();
  energy_.contact_strain =
      std::visit([&](const auto& law) { return contact_strain_energy_with(law); }, contact_law_);
  energy_.bond_strain = bond_strain_energy();
  return energy_;
}

template <class Law>
double Simulation::contact_strain_energy_with(const Law& law) const {
  double contact = 0.0;
  for (std::size_t k = 0; k < pair_a_.size(); ++k) {
    const std::uint32_t a = pair_a_[k], b = pair_b_[k];
    const double overlap = sphere_rad_[a] + sphere_rad_[b] -
                           (sphere_pos_[b] - sphere_pos_[a]).norm() - pair_ref_overlap_[k];
    if (overlap <= 0.0) continue;
    physics::ContactPair cp;
    cp.ra = sphere_rad_[a];
    cp.rb = sphere_rad_[b];
    contact += law.pair_strain_energy(cp, overlap, pair_shear_[k]);
  }
  for (const auto& wc : wall_contacts_) {
    if (!wc.touching || wc.kn <= 0.0) continue;
    const double r = sphere_rad_[wc.sphere];
    double gap;
    const Vec3& x = sphere_pos_[wc.sphere];
    if (wc.wall < planes_.size()) {
      gap = (x - planes_[wc.wall].point).dot(planes_[wc.wall].normal) - r;
    } else {
      const auto& cyl = cylinders_[wc.wall - planes_.size()];
      Vec3 rho = x - cyl.axis_point;
      rho -= rho.dot(cyl.axis) * cyl.axis;
      gap = cyl.radius_m - rho.norm() - r;
    }
    physics::ContactPair cp;
    cp.ra = r;
    if (gap < 0.0) contact += law.wall_strain_energy(cp, -gap, wc.shear);
  }
  return contact;
}

// ---------------------------------------------------------------------------------------
// observers

std::size_t Simulation::contact_count() const {
  std::size_t n = 0;
  for (double fn : pair_fn_) n += fn > 0.0;
  return n;
}

std::size_t Simulation::cracks_of_mode(CrackMode m) const {
  std::size_t n = 0;
  for (const auto& c : cracks_) n += c.mode == m;
  return n;
}

Simulation::BondView Simulation::bond(std::size_t i) const {
  if (i >= bond_a_.size()) throw std::out_of_range("Simulation::bond: no such bond");
  const auto sec = physics::BondSection::of_radius(bond_radius(i));
  return {bond_a_[i],
          bond_b_[i],
          bond_intact_[i] != 0,
          bond_radius(i),
          bond_sigma_c_[i],
          bond_tau_c_[i],
          bond_state_[i],
          bond_law_.tensile_stress(sec, bond_state_[i]),
          bond_law_.shear_stress(sec, bond_state_[i])};
}

double Simulation::bond_strain_energy() const {
  std::vector<double> partial(chunk_count(bond_a_.size()), 0.0);
  parallel_chunks(bond_a_.size(), [&](std::size_t chunk, std::size_t begin, std::size_t end) {
    double e = 0.0;
    for (std::size_t k = begin; k < end; ++k) {
      if (!bond_intact_[k]) continue;
      e += bond_strain_energy(k);
    }
    partial[chunk] = e;
  });
  double sum = 0.0;
  for (double p : partial) sum += p;
  return sum;
}

EnergyBudget Simulation::energy() const {
  EnergyBudget e = energy_;
  e.bond_strain = bond_strain_energy();
  return e;
}

void Simulation::bond_geometry(std::size_t i, Vec3& centre, Vec3& normal) const {
  const std::uint32_t a = bond_a_.at(i), b = bond_b_[i];
  const Vec3 d = sphere_pos_[b] - sphere_pos_[a];
  const double dist = d.norm();
  normal = dist > 0 ? Vec3(d / dist) : Vec3::UnitZ();
  const double overlap = sphere_rad_[a] + sphere_rad_[b] - dist;
  centre = sphere_pos_[a] + (sphere_rad_[a] - 0.5 * overlap) * normal;
}

std::vector<Simulation::ContactView> Simulation::contacts() const {
  std::vector<ContactView> out;
  for (std::size_t k = 0; k < pair_a_.size(); ++k) {
    if (pair_fn_[k] <= 0.0 && pair_force_on_a(k).squaredNorm() == 0.0) continue;
    const std::uint32_t a = pair_a_[k], b = pair_b_[k];
    const Vec3 d = sphere_pos_[b] - sphere_pos_[a];
    const double dist = d.norm();
    const Vec3 n = d / dist;
    const double overlap = sphere_rad_[a] + sphere_rad_[b] - dist;
    out.push_back({a, b, sphere_pos_[a] + (sphere_rad_[a] - 0.5 * overlap) * n, n,
                   pair_force_on_a(k), overlap - pair_ref_overlap_[k], pair_fn_[k],
                   pair_ref_overlap_[k]});
  }
  return out;
}

void Simulation::for_each_interaction_force(
    const std::function<void(std::uint32_t, std::uint32_t, const Vec3&, const Vec3&)>& f) const {
  for (std::size_t k = 0; k < pair_a_.size(); ++k) {
    if (pair_force_on_a(k).squaredNorm() == 0.0) continue;
    const std::uint32_t a = pair_a_[k], b = pair_b_[k];
    const Vec3 d = sphere_pos_[b] - sphere_pos_[a];
    const double dist = d.norm();
    const double overlap = sphere_rad_[a] + sphere_rad_[b] - dist;
    const Vec3 c = sphere_pos_[a] + (sphere_rad_[a] - 0.5 * overlap) * (d / dist);
    f(sphere_grain_[a], sphere_grain_[b], c, pair_force_on_a(k));
  }
  for (std::size_t k = 0; k < bond_a_.size(); ++k) {
    if (!bond_intact_[k]) continue;
    Vec3 c, n;
    bond_geometry(k, c, n);
    f(sphere_grain_[bond_a_[k]], sphere_grain_[bond_b_[k]], c, bond_force_on_a(k));
  }
  for (const auto& wc : wall_contacts_) {
    if (!wc.touching) continue;
    f(sphere_grain_[wc.sphere], std::numeric_limits<std::uint32_t>::max(), wc.point, wc.force);
  }
}

Vec3 Simulation::cylinder_wall_force(std::size_t w) const {
  if (w >= cylinders_.size()) throw std::out_of_range("cylinder_wall_force: no such wall");
  const std::size_t id = planes_.size() + w;
  Vec3 f = Vec3::Zero();
  for (const auto& wc : wall_contacts_)
    if (wc.touching && wc.wall == id) f -= wc.force;
  return f;
}

std::size_t Simulation::memory_bytes() const {
  auto bytes = [](const auto& v) {
    return v.capacity() * sizeof(typename std::decay_t<decltype(v)>::value_type);
  };
  std::size_t b = 0;
  b += bytes(grain_pos_) + bytes(grain_vel_) + bytes(grain_angvel_) + bytes(grain_angmom_) +
       bytes(grain_force_) + bytes(grain_torque_) + bytes(grain_fext_) + bytes(grain_inertia_) +
       bytes(grain_pos0_) + bytes(grain_q_) + bytes(grain_mass_) + bytes(grain_first_sphere_) +
       bytes(grain_nsph_) + bytes(grain_id_) + bytes(grain_fixed_);
  b += bytes(sphere_pos_) + bytes(sphere_offset_) + bytes(sphere_ref_pos_) + bytes(sphere_rad_) +
       bytes(sphere_grain_);
  b += bytes(pair_a_) + bytes(pair_b_) + bytes(pair_shear_) + bytes(pair_ref_overlap_) +
       bytes(pair_other_) + bytes(pair_slot_) + bytes(pair_fn_) + bytes(pair_live_);
  b += bytes(bond_a_) + bytes(bond_b_) + bytes(bond_intact_) + bytes(bond_sigma_c_) +
       bytes(bond_tau_c_) + bytes(bond_radius_) + bytes(bond_state_) + bytes(bond_other_) +
       bytes(bond_slot_) + bytes(bond_id_) + bytes(bond_broke_);
  b += bytes(pair_owner_start_) + bytes(pair_csr_start_) + bytes(bond_owner_start_) +
       bytes(bond_csr_start_) + bytes(wall_contacts_);
  b += bytes(cracks_) + bytes(chunk_scratch_) + bytes(kin_) +
       bytes(sphere_kin_);  // the packed mirrors
  return b;
}

}  // namespace arenite::engine
