// sample/jamming.cpp — see jamming.hpp; equations and sources in docs/physics.md
// ("Specimen packing: jamming by FIRE minimisation").
#include "arenite/sample/jamming.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "arenite/sample/size_distribution.hpp"

namespace arenite::sample {

namespace {

constexpr double kPi = std::numbers::pi;
/// Spheres per work item of the parallel loops and per partial sum of the reductions.
constexpr std::size_t kChunk = 1024;

/// Outcome of one minimisation.
struct Minimum {
  bool jammed = false;  ///< energy could not be brought to zero
  double energy_per_sphere = 0.0;
  int iterations = 0;
};

/// One face of the specimen's boundary in the minimiser's units (geometry.walls()): an
/// infinite plane, a finite rectangular facet, or a cylinder. Each face acts on its own,
/// so a sphere in an edge or a corner is pushed by both faces (the gradient of the solid's
/// signed distance would jump between them and stall the minimisation).
struct Face {
  enum Kind { Plane, Facet, Cylinder } kind = Plane;
  Vec3 c = Vec3::Zero(), n = Vec3::UnitZ(), u = Vec3::UnitX(), v = Vec3::UnitY();
  double hu = 0.0, hv = 0.0, radius = 0.0, length = 0.0;

  /// Overlap δ of a sphere (centre p, radius r) with the face and the unit direction
  /// pushing it back into the specimen; δ ≤ 0 when apart.
  double overlap(const Vec3& p, double r, Vec3& push) const {
    if (kind == Plane) {
      push = n;
      return r - (p - c).dot(n);
    }
    if (kind == Facet) {
      const Vec3 w = p - c;
      const double h = w.dot(n);
      if (h <= 0.0) return 0.0;  // behind the facet: not the material side
      const Vec3 q = c + std::clamp(w.dot(u), -hu, hu) * u + std::clamp(w.dot(v), -hv, hv) * v;
      const Vec3 d = p - q;
      const double dn = d.norm();
      if (dn <= 0.0) return 0.0;
      push = d / dn;
      return r - dn;
    }
    const Vec3 a = p - c;
    const double z = a.dot(n);
    if (z < 0.0 || z > length) return 0.0;
    const Vec3 radial = a - z * n;
    const double rho = radial.norm();
    if (rho <= 0.0) return 0.0;
    push = -radial / rho;
    return rho + r - radius;
  }
};

std::vector<Face> faces_of(const SpecimenGeometry& geom, double u0) {
  std::vector<Face> out;
  const SpecimenWalls w = geom.walls();
  for (const auto& p : w.planes) {
    Face f;
    f.kind = p.finite ? Face::Facet : Face::Plane;
    f.c = p.centre / u0;
    f.n = p.inward_normal;
    f.u = p.u;
    f.v = p.v;
    f.hu = p.half_extent_u_m / u0;
    f.hv = p.half_extent_v_m / u0;
    out.push_back(f);
  }
  for (const auto& cy : w.cylinders) {
    Face f;
    f.kind = Face::Cylinder;
    f.c = cy.axis_point / u0;
    f.n = cy.axis;
    f.radius = cy.radius_m / u0;
    f.length = cy.length_m / u0;
    out.push_back(f);
  }
  return out;
}

/// Soft harmonic spheres in a specimen, lengths in units of u0 (the mean input radius):
/// E = Σ_pairs ½ δ_ij² + Σ_i ½ δ_iw², δ_ij = s(ρ_i + ρ_j) − |x_i − x_j|, δ_iw = d_i + sρ_i
/// (one term per boundary face, sphere–face overlap), each only where positive. Unit stiffness and
/// mass.
class Minimiser {
 public:
  Minimiser(const SpecimenGeometry& geom, double u0, std::vector<double> rho,
            std::vector<std::uint32_t> grain_of)
      : geom_(geom),
        u0_(u0),
        rho_(std::move(rho)),
        grain_(std::move(grain_of)),
        n_(rho_.size()),
        faces_(faces_of(geom, u0)) {
    rho_max_ = *std::max_element(rho_.begin(), rho_.end());
    const auto bb = geom_.bounding_box();
    lo_ = bb.lo / u0_;
    hi_ = bb.hi / u0_;
    x.assign(n_, Vec3::Zero());
    f_.assign(n_, Vec3::Zero());
    v_.assign(n_, Vec3::Zero());
    e_.assign(n_, 0.0);
    nbr_.resize(n_);
    near_wall_.assign(n_, 0);
  }

  std::vector<Vec3> x;  ///< positions / u0
  double s = 1.0;       ///< radius scale

  double radius(std::size_t i) const { return s * rho_[i]; }

  void build_list() {
    skin_ = 0.2;
    const double cell = 2.0 * s * rho_max_ + skin_;
    const Vec3 lo = lo_ - Vec3::Constant(cell), hi = hi_ + Vec3::Constant(cell);
    nc_ = ((hi - lo) / cell).array().ceil().cast<long>().max(1L);
    const long ncell = nc_.x() * nc_.y() * nc_.z();
    std::vector<long> cell_of(n_);
    auto clampi = [](long v, long n) { return std::clamp(v, 0L, n - 1); };
    for (std::size_t i = 0; i < n_; ++i) {
      const Vec3 c = (x[i] - lo) / cell;
      const long a = clampi(static_cast<long>(std::floor(c.x())), nc_.x());
      const long b = clampi(static_cast<long>(std::floor(c.y())), nc_.y());
      const long d = clampi(static_cast<long>(std::floor(c.z())), nc_.z());
      cell_of[i] = (a * nc_.y() + b) * nc_.z() + d;
    }
    std::vector<std::size_t> start(static_cast<std::size_t>(ncell) + 1, 0);
    for (std::size_t i = 0; i < n_; ++i) ++start[static_cast<std::size_t>(cell_of[i]) + 1];
    for (long c = 0; c < ncell; ++c) start[c + 1] += start[c];
    std::vector<std::uint32_t> sorted(n_);
    {
      std::vector<std::size_t> fill(start.begin(), start.end() - 1);
      for (std::size_t i = 0; i < n_; ++i)
        sorted[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
    }
    const long nyz = nc_.y() * nc_.z();
    // each sphere's list is its own: the same lists with any number of threads
#pragma omp parallel for schedule(dynamic, kChunk)
    for (std::size_t i = 0; i < n_; ++i) {
      auto& list = nbr_[i];
      list.clear();
      const long c = cell_of[i];
      const long a = c / nyz, b = (c / nc_.z()) % nc_.y(), d = c % nc_.z();
      for (long da = -1; da <= 1; ++da)
        for (long db = -1; db <= 1; ++db)
          for (long dd = -1; dd <= 1; ++dd) {
            const long aa = a + da, bb = b + db, cc = d + dd;
            if (aa < 0 || bb < 0 || cc < 0 || aa >= nc_.x() || bb >= nc_.y() || cc >= nc_.z())
              continue;
            const long k = (aa * nc_.y() + bb) * nc_.z() + cc;
            for (std::size_t p = start[k]; p < start[k + 1]; ++p) {
              const std::uint32_t j = sorted[p];
              if (grain_[j] == grain_[i]) continue;  // members of one grain: held by springs
              const double reach = s * (rho_[i] + rho_[j]) + skin_;
              if ((x[i] - x[j]).squaredNorm() < reach * reach) list.push_back(j);
            }
          }
      std::sort(list.begin(), list.end());
      near_wall_[i] = geom_.signed_distance(x[i] * u0_) / u0_ > -(s * rho_[i] + skin_) ? 1 : 0;
    }
    x_built_ = x;
  }

  /// Stiff springs between every pair of members of a grain (all pairwise distances fixed
  /// = a rigid body): member_first_[g] .. member_first_[g+1] are grain g's spheres.
  std::vector<std::uint32_t> member_first;
  std::vector<std::size_t> input_index;  ///< per grain: index in the caller's list
  std::vector<std::vector<std::pair<std::uint32_t, double>>>
      springs;  ///< per sphere: (j, rest length at s = 1)
  double spring_stiffness = 10.0;

  /// Forces into f_, per-sphere energies into e_ (each sphere's own slot: the same bits with
  /// any number of threads); returns the total energy, summed in fixed chunks.
  double forces() {
#pragma omp parallel for schedule(dynamic, kChunk)
    for (std::size_t i = 0; i < n_; ++i) {
      Vec3 fi = Vec3::Zero();
      double ei = 0.0;
      for (const auto& [j, l1] : springs[i]) {
        const Vec3 dx = x[i] - x[j];
        const double d = dx.norm();
        const double stretch = d - s * l1;
        fi -= (spring_stiffness * stretch / std::max(d, 1e-12)) * dx;
        ei += 0.25 * spring_stiffness * stretch * stretch;
      }
      const double ri = s * rho_[i];
      for (const std::uint32_t j : nbr_[i]) {
        const Vec3 dx = x[i] - x[j];
        const double d2 = dx.squaredNorm();
        const double rr = ri + s * rho_[j];
        if (d2 >= rr * rr) continue;
        const double d = std::sqrt(d2);
        const double delta = rr - d;
        fi += (delta / std::max(d, 1e-12)) * dx;
        ei += 0.25 * delta * delta;  // half of ½δ²: the pair is visited from both sides
      }
      if (near_wall_[i]) {
        for (const Face& face : faces_) {
          Vec3 push;
          const double dw = face.overlap(x[i], ri, push);
          if (dw > 0.0) {
            fi += dw * push;
            ei += 0.5 * dw * dw;
          }
        }
      }
      f_[i] = fi;
      e_[i] = ei;
    }
    double e = 0.0;
    for (std::size_t i = 0; i < n_; ++i) e += e_[i];
    return e;
  }

  /// Σ|F|², max |F|², Σ F·v, Σ|v|² over fixed chunks of kChunk spheres, chunk sums added in
  /// chunk order: the same bits with any number of threads (no atomics on doubles).
  struct Sums {
    double fmax2 = 0.0, f2 = 0.0, p = 0.0, v2 = 0.0;
  };
  Sums sums() {
    const std::size_t nchunk = (n_ + kChunk - 1) / kChunk;
    chunk_sums_.assign(nchunk, Sums{});
#pragma omp parallel for schedule(static)
    for (std::size_t c = 0; c < nchunk; ++c) {
      Sums s;
      const std::size_t end = std::min(n_, (c + 1) * kChunk);
      for (std::size_t i = c * kChunk; i < end; ++i) {
        const double fi2 = f_[i].squaredNorm();
        s.fmax2 = std::max(s.fmax2, fi2);
        s.f2 += fi2;
        s.p += f_[i].dot(v_[i]);
        s.v2 += v_[i].squaredNorm();
      }
      chunk_sums_[c] = s;
    }
    Sums t;
    for (const Sums& s : chunk_sums_) {
      t.fmax2 = std::max(t.fmax2, s.fmax2);
      t.f2 += s.f2;
      t.p += s.p;
      t.v2 += s.v2;
    }
    return t;
  }

  /// FIRE (Bitzek et al. 2006) with unit masses: stops at zero energy (unjammed), at force
  /// balance (max |F| below 1 % of the rms overlap), or after max_it iterations.
  Minimum minimise(int max_it) {
    const bool clumps =
        std::any_of(springs.begin(), springs.end(), [](const auto& v) { return !v.empty(); });
    const double dt_max = clumps ? 1.6 / std::sqrt(4.0 * spring_stiffness + 12.0) : 0.5;
    const double dt0 = 0.2 * dt_max, f_inc = 1.1, f_dec = 0.5, alpha0 = 0.1, f_alpha = 0.99;
    const int n_min = 5;
    const double e_zero = 1e-11;  // per sphere: overlaps below ~3e-6 of a radius
    double dt = dt0, alpha = alpha0;
    int n_pos = 0;
    std::fill(v_.begin(), v_.end(), Vec3::Zero());
    build_list();
    Minimum m;
    const double nd = static_cast<double>(n_);
    for (int it = 0; it < max_it; ++it) {
      const double e = forces();
      m.iterations = it + 1;
      m.energy_per_sphere = e / nd;
      if (m.energy_per_sphere < e_zero) {
        m.jammed = false;
        return m;
      }
      const Sums sm = sums();
      const double fmax2 = sm.fmax2, p = sm.p, v2 = sm.v2, f2 = sm.f2;
      const double rms_overlap = std::sqrt(2.0 * e / nd);
      if (std::sqrt(fmax2) < 2e-2 * rms_overlap) {
        m.jammed = true;
        return m;
      }
      double mix_v = 1.0, mix_f = 0.0;
      if (p > 0.0) {
        mix_v = 1.0 - alpha;
        mix_f = f2 > 0.0 ? alpha * std::sqrt(v2 / f2) : 0.0;
        if (++n_pos > n_min) {
          dt = std::min(dt * f_inc, dt_max);
          alpha *= f_alpha;
        }
      } else {
        mix_v = 0.0;
        dt *= f_dec;
        alpha = alpha0;
        n_pos = 0;
      }
      double disp2 = 0.0;
#pragma omp parallel for schedule(static) reduction(max : disp2)
      for (std::size_t i = 0; i < n_; ++i) {
        v_[i] = mix_v * v_[i] + mix_f * f_[i];
        v_[i] += dt * f_[i];
        x[i] += dt * v_[i];
        disp2 = std::max(disp2, (x[i] - x_built_[i]).squaredNorm());
      }
      if (std::sqrt(disp2) > 0.5 * skin_) build_list();
    }
    const double e = forces();
    m.energy_per_sphere = e / nd;
    m.jammed = m.energy_per_sphere >= e_zero;
    return m;
  }

  /// Reorders the grains by the cell of their first sphere (memory locality of
  /// neighbours), members kept together; the order is deterministic.
  void sort_spatially() {
    const double cell = 2.0 * s * rho_max_;
    const std::size_t ng = member_first.size() - 1;
    std::vector<std::pair<std::int64_t, std::uint32_t>> key(ng);
    for (std::size_t g = 0; g < ng; ++g) {
      const Eigen::Array3d c = ((x[member_first[g]] - lo_) / cell).array().floor();
      key[g] = {(static_cast<std::int64_t>(c.z()) << 40) +
                    (static_cast<std::int64_t>(c.y()) << 20) + static_cast<std::int64_t>(c.x()),
                static_cast<std::uint32_t>(g)};
    }
    std::sort(key.begin(), key.end());
    std::vector<Vec3> x2;
    std::vector<double> r2;
    std::vector<std::uint32_t> g2, first2{0};
    std::vector<std::vector<std::pair<std::uint32_t, double>>> sp2;
    std::vector<std::size_t> in2;
    for (std::size_t k = 0; k < ng; ++k) {
      const std::uint32_t g = key[k].second;
      in2.push_back(input_index[g]);
      const std::uint32_t a = member_first[g], b = member_first[g + 1];
      const auto shift = static_cast<std::int64_t>(x2.size()) - static_cast<std::int64_t>(a);
      for (std::uint32_t i = a; i < b; ++i) {
        x2.push_back(x[i]);
        r2.push_back(rho_[i]);
        g2.push_back(static_cast<std::uint32_t>(k));
        auto sp = springs[i];
        for (auto& e : sp) e.first = static_cast<std::uint32_t>(e.first + shift);
        sp2.push_back(std::move(sp));
      }
      first2.push_back(static_cast<std::uint32_t>(x2.size()));
    }
    x = std::move(x2);
    rho_ = std::move(r2);
    grain_ = std::move(g2);
    member_first = std::move(first2);
    springs = std::move(sp2);
    input_index = std::move(in2);
  }

  /// Overlap statistics of the current state.
  void overlap_stats(double& mean_frac, double& max_frac, double& contacts_per_sphere) {
    build_list();
    double sum = 0.0, mx = 0.0;
    std::size_t count = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      const double ri = radius(i);
      for (const std::uint32_t j : nbr_[i]) {
        if (j <= i) continue;
        const double rj = radius(j);  // other grains only (the list skips members)
        const double delta = ri + rj - (x[i] - x[j]).norm();
        if (delta <= 0.0) continue;
        const double fr = delta / std::min(ri, rj);
        sum += fr;
        mx = std::max(mx, fr);
        ++count;
      }
      for (const Face& face : faces_) {
        Vec3 push;
        const double dw = face.overlap(x[i], ri, push);
        if (dw > 0.0) mx = std::max(mx, dw / ri);
      }
    }
    mean_frac = count ? sum / static_cast<double>(count) : 0.0;
    max_frac = mx;
    contacts_per_sphere = 2.0 * static_cast<double>(count) / static_cast<double>(n_);
  }

 private:
  const SpecimenGeometry& geom_;
  double u0_;
  std::vector<double> rho_;
  std::vector<std::uint32_t> grain_;
  std::size_t n_;
  double rho_max_ = 1.0;
  Vec3 lo_, hi_;
  Eigen::Array<long, 3, 1> nc_;
  double skin_ = 0.3;
  std::vector<Vec3> f_, v_, x_built_;
  std::vector<double> e_;
  std::vector<std::vector<std::uint32_t>> nbr_;
  std::vector<char> near_wall_;
  std::vector<Face> faces_;
  std::vector<Sums> chunk_sums_;
};

}  // namespace

/// Uniform random rotation (Shoemake 1992, "Uniform random rotations").
Quat random_rotation(SeededRandom& rng) {
  const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Quat(b * std::cos(2 * kPi * u3), a * std::sin(2 * kPi * u2), a * std::cos(2 * kPi * u2),
              b * std::sin(2 * kPi * u3))
      .normalized();
}

JammedPacking jam_grains(const SpecimenGeometry& geom, const std::vector<RigidShape>& shapes,
                         const JammingOptions& o) {
  const std::size_t ng = shapes.size();
  if (ng < 2) throw std::invalid_argument("jam_grains: need at least 2 grains");
  double u0 = 0.0, vol_unit = 0.0;
  std::size_t n = 0;
  for (const auto& sh : shapes) {
    if (sh.radii_m.empty() || sh.radii_m.size() != sh.offsets_m.size() || !(sh.volume_m3 > 0.0)) {
      throw std::invalid_argument(
          "jam_grains: a shape needs spheres (offset and radius each) and a volume");
    }
    for (double r : sh.radii_m) {
      if (!(r > 0.0) || !std::isfinite(r))
        throw std::invalid_argument("jam_grains: radius must be > 0");
      u0 += r;
      ++n;
    }
    vol_unit += sh.volume_m3;
  }
  u0 /= static_cast<double>(n);
  std::vector<double> rho;
  std::vector<std::uint32_t> grain_of;
  std::vector<std::uint32_t> first{0};
  for (std::size_t g = 0; g < ng; ++g) {
    for (double r : shapes[g].radii_m) {
      rho.push_back(r / u0);
      grain_of.push_back(static_cast<std::uint32_t>(g));
    }
    first.push_back(static_cast<std::uint32_t>(rho.size()));
  }
  const double volume = geom.volume_m3();
  auto scale_for = [&](double phi) { return std::cbrt(phi * volume / vol_unit); };
  auto phi_of = [&](double s) { return s * s * s * vol_unit / volume; };
  auto say = [&](const std::string& line) {
    if (o.progress) o.progress(line);
  };

  Minimiser M(geom, u0, rho, grain_of);
  M.member_first = first;
  M.input_index.resize(ng);
  for (std::size_t g = 0; g < ng; ++g) M.input_index[g] = g;
  M.springs.assign(n, {});
  for (std::size_t g = 0; g < ng; ++g) {
    const auto& sh = shapes[g];
    for (std::size_t a = 0; a < sh.radii_m.size(); ++a)
      for (std::size_t b = 0; b < sh.radii_m.size(); ++b) {
        if (a == b) continue;
        M.springs[first[g] + a].push_back({static_cast<std::uint32_t>(first[g] + b),
                                           (sh.offsets_m[a] - sh.offsets_m[b]).norm() / u0});
      }
  }
  M.s = scale_for(o.start_solid_fraction);
  // random start: grain centres uniform in the specimen, each grain's bounding sphere
  // inside the boundary, orientations uniformly random; grains may overlap each other
  SeededRandom rng(o.seed * 0x9E3779B97F4A7C15ULL + 0x4A11);
  const auto bb = geom.bounding_box();
  for (std::size_t g = 0; g < ng; ++g) {
    const auto& sh = shapes[g];
    double rb = 0.0;
    for (std::size_t a = 0; a < sh.radii_m.size(); ++a)
      rb = std::max(rb, sh.offsets_m[a].norm() + sh.radii_m[a]);
    rb *= M.s;
    Vec3 p = Vec3::Zero();
    for (int tries = 0;; ++tries) {
      p = Vec3(rng.uniform(bb.lo.x(), bb.hi.x()), rng.uniform(bb.lo.y(), bb.hi.y()),
               rng.uniform(bb.lo.z(), bb.hi.z()));
      if (geom.signed_distance(p) <= -rb || tries > 100000) break;
    }
    const Mat3 R =
        sh.radii_m.size() > 1 ? random_rotation(rng).toRotationMatrix() : Mat3::Identity();
    for (std::size_t a = 0; a < sh.radii_m.size(); ++a)
      M.x[first[g] + a] = (p + M.s * (R * sh.offsets_m[a])) / u0;
  }
  M.sort_spatially();

  JammedPacking res;
  std::vector<Vec3> lo_x, hi_x;
  double lo_s = 0.0, hi_s = 0.0;
  bool have_hi = false;
  for (int stage = 0; stage < o.max_stages; ++stage) {
    const Minimum m = M.minimise(o.max_fire_iterations);
    res.fire_iterations += m.iterations;
    res.stages = stage + 1;
    if (m.jammed) {
      hi_s = M.s;
      hi_x = M.x;
      have_hi = true;
    } else {
      lo_s = M.s;
      lo_x = M.x;
    }
    say(fmt::format(
        "  jamming stage {:2d}: solid fraction {:.5f} {} (E/N {:.2e}, {} FIRE iterations)",
        stage + 1, phi_of(M.s), m.jammed ? "jammed  " : "unjammed", m.energy_per_sphere,
        m.iterations));
    if (!have_hi) {
      M.s *= std::cbrt(1.0 + o.compression_step);
      continue;
    }
    if (lo_s <= 0.0) {  // the start was already jammed: decompress until a state is not
      M.s = hi_s / std::cbrt(1.0 + o.compression_step);
      M.x = hi_x;
      continue;
    }
    if ((hi_s - lo_s) / lo_s < o.scale_tolerance) break;
    M.s = 0.5 * (lo_s + hi_s);
    M.x = hi_x;  // decompress from the jammed state (O'Hern et al. 2003)
  }
  if (!have_hi || lo_s <= 0.0) {
    throw std::runtime_error(
        fmt::format("jam_grains: no {} state found in {} stages (solid fraction {:.4f})",
                    have_hi ? "unjammed" : "jammed", o.max_stages, phi_of(M.s)));
  }
  // the result: the densest state the minimisation brought to zero energy, just below the
  // jamming point (force-free, at rest, contacts at vanishing gaps)
  M.s = lo_s;
  M.x = lo_x;
  M.overlap_stats(res.mean_overlap_fraction, res.max_overlap_fraction, res.contacts_per_sphere);
  res.scale = lo_s;
  res.nominal_solid_fraction = phi_of(lo_s);
  res.jammed_solid_fraction = phi_of(hi_s);
  res.input_index = M.input_index;
  res.centres.assign(ng, {});
  res.radii.assign(ng, {});
  for (std::size_t g = 0; g < ng; ++g) {
    for (std::uint32_t i = M.member_first[g]; i < M.member_first[g + 1]; ++i) {
      res.centres[g].push_back(M.x[i] * u0);
      res.radii[g].push_back(M.radius(i) * u0);
    }
  }
  return res;
}

}  // namespace arenite::sample
