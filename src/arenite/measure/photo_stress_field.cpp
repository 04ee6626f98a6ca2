// measure/photo_stress_field.cpp — see photo_stress_field.hpp.
#include "arenite/measure/photo_stress_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace arenite::measure {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;
}  // namespace

FaceGrid make_face_grid(double x_lo, double x_hi, double z_lo, double z_hi, double h,
                        const std::function<bool(double, double)>& inside) {
  if (!(h > 0) || !std::isfinite(h)) throw std::invalid_argument("face grid: spacing must be > 0");
  if (!(x_hi > x_lo) || !(z_hi > z_lo)) throw std::invalid_argument("face grid: empty extent");
  FaceGrid g;
  g.x0_m = x_lo;
  g.z0_m = z_lo;
  g.spacing_m = h;
  g.nx = static_cast<std::size_t>(std::floor((x_hi - x_lo) / h * (1 + 1e-12))) + 1;
  g.nz = static_cast<std::size_t>(std::floor((z_hi - z_lo) / h * (1 + 1e-12))) + 1;
  if (g.nx * g.nz > 50'000'000)
    throw std::invalid_argument("face grid: more than 5e7 nodes (spacing too fine)");
  g.inside.assign(g.nx * g.nz, 0);
  for (std::size_t j = 0; j < g.nz; ++j)
    for (std::size_t i = 0; i < g.nx; ++i) g.inside[g.index(i, j)] = inside(g.x(i), g.z(j)) ? 1 : 0;
  return g;
}

PlaneStressField smooth_face_stress(const std::vector<FaceSample>& samples, const FaceGrid& grid,
                                    double s) {
  if (!(s > 0) || !std::isfinite(s))
    throw std::invalid_argument("smooth_face_stress: kernel width must be > 0");
  const std::size_t n = grid.size();
  std::vector<double> wsum(n, 0.0), axx(n, 0.0), azz(n, 0.0), axz(n, 0.0);
  const double cut = 3.0 * s, h = grid.spacing_m;
  for (const auto& p : samples) {
    if (!(p.volume_m3 > 0))
      throw std::invalid_argument("smooth_face_stress: a sample has no volume");
    const auto lo_i = static_cast<long>(std::ceil((p.x_m - cut - grid.x0_m) / h));
    const auto hi_i = static_cast<long>(std::floor((p.x_m + cut - grid.x0_m) / h));
    const auto lo_j = static_cast<long>(std::ceil((p.z_m - cut - grid.z0_m) / h));
    const auto hi_j = static_cast<long>(std::floor((p.z_m + cut - grid.z0_m) / h));
    for (long j = std::max(0L, lo_j); j <= std::min(static_cast<long>(grid.nz) - 1, hi_j); ++j)
      for (long i = std::max(0L, lo_i); i <= std::min(static_cast<long>(grid.nx) - 1, hi_i); ++i) {
        const auto k = grid.index(static_cast<std::size_t>(i), static_cast<std::size_t>(j));
        if (!grid.inside[k]) continue;
        const double dx = grid.x(static_cast<std::size_t>(i)) - p.x_m,
                     dz = grid.z(static_cast<std::size_t>(j)) - p.z_m;
        const double r2 = dx * dx + dz * dz;
        if (r2 > cut * cut) continue;
        const double w = std::exp(-0.5 * r2 / (s * s)) * p.volume_m3;
        wsum[k] += w;
        axx[k] += w * p.sxx_pa;
        azz[k] += w * p.szz_pa;
        axz[k] += w * p.sxz_pa;
      }
  }
  PlaneStressField f;
  f.sxx_pa.assign(n, kNaN);
  f.szz_pa.assign(n, kNaN);
  f.sxz_pa.assign(n, kNaN);
  for (std::size_t k = 0; k < n; ++k) {
    if (!grid.inside[k] || !(wsum[k] > 0)) continue;
    f.sxx_pa[k] = axx[k] / wsum[k];
    f.szz_pa[k] = azz[k] / wsum[k];
    f.sxz_pa[k] = axz[k] / wsum[k];
  }
  return f;
}

void check(const CoatingParameters& p) {
  if (!(p.thickness_m > 0) || !std::isfinite(p.thickness_m))
    throw std::invalid_argument("coating: thickness must be > 0");
  if (!(p.strain_optic_coefficient > 0) || !std::isfinite(p.strain_optic_coefficient))
    throw std::invalid_argument("coating: strain-optic coefficient must be > 0");
  if (!(p.youngs_modulus_pa > 0) || !std::isfinite(p.youngs_modulus_pa))
    throw std::invalid_argument("coating: Young's modulus must be > 0");
  if (!(p.poisson_ratio > -1 && p.poisson_ratio < 0.5))
    throw std::invalid_argument("coating: Poisson's ratio in (-1, 0.5)");
}

CoatingStrain coating_strain(double sxx, double szz, double sxz, const CoatingParameters& p) {
  CoatingStrain c;
  const double E = p.youngs_modulus_pa, nu = p.poisson_ratio;
  c.exx = (sxx - nu * szz) / E;
  c.ezz = (szz - nu * sxx) / E;
  c.gxz = 2.0 * (1.0 + nu) * sxz / E;
  const double mean = 0.5 * (c.exx + c.ezz);
  const double radius = std::hypot(0.5 * (c.exx - c.ezz), 0.5 * c.gxz);
  c.e1 = mean + radius;
  c.e2 = mean - radius;
  double theta = 0.5 * std::atan2(c.gxz, c.exx - c.ezz) * 180.0 / kPi;  // (−90, 90]
  if (theta <= -90.0) theta += 180.0;
  c.theta1_deg = theta;
  c.max_shear_strain = c.e1 - c.e2;
  c.retardation_m = 2.0 * p.thickness_m * p.strain_optic_coefficient * c.max_shear_strain;
  c.gamma0 = c.ezz - c.exx;
  c.gamma45 = c.gxz;
  return c;
}

CoatingField simulate_coating(const PlaneStressField& s, const CoatingParameters& p) {
  check(p);
  const std::size_t n = s.sxx_pa.size();
  if (s.szz_pa.size() != n || s.sxz_pa.size() != n)
    throw std::invalid_argument("simulate_coating: field sizes differ");
  CoatingField f;
  for (auto* v : {&f.exx, &f.ezz, &f.gxz, &f.e1, &f.e2, &f.theta1_deg, &f.retardation_m,
                  &f.max_shear_strain, &f.gamma0, &f.gamma45})
    v->assign(n, kNaN);
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(s.sxx_pa[k])) continue;
    const auto c = coating_strain(s.sxx_pa[k], s.szz_pa[k], s.sxz_pa[k], p);
    f.exx[k] = c.exx;
    f.ezz[k] = c.ezz;
    f.gxz[k] = c.gxz;
    f.e1[k] = c.e1;
    f.e2[k] = c.e2;
    f.theta1_deg[k] = c.theta1_deg;
    f.retardation_m[k] = c.retardation_m;
    f.max_shear_strain[k] = c.max_shear_strain;
    f.gamma0[k] = c.gamma0;
    f.gamma45[k] = c.gamma45;
  }
  return f;
}

double sample_grid(const FaceGrid& g, const std::vector<double>& field, double x, double z) {
  if (field.size() != g.size())
    throw std::invalid_argument("sample_grid: field size differs from the grid");
  const double fx = (x - g.x0_m) / g.spacing_m, fz = (z - g.z0_m) / g.spacing_m;
  const double i0 = std::floor(fx), j0 = std::floor(fz);
  double sum = 0.0, wsum = 0.0;
  for (int dj = 0; dj <= 1; ++dj)
    for (int di = 0; di <= 1; ++di) {
      const double i = i0 + di, j = j0 + dj;
      if (i < 0 || j < 0 || i >= static_cast<double>(g.nx) || j >= static_cast<double>(g.nz))
        continue;
      const auto k = g.index(static_cast<std::size_t>(i), static_cast<std::size_t>(j));
      if (!g.inside[k] || !std::isfinite(field[k])) continue;
      const double w = (di ? fx - i0 : 1 - (fx - i0)) * (dj ? fz - j0 : 1 - (fz - j0));
      sum += w * field[k];
      wsum += w;
    }
  return wsum > 1e-12 ? sum / wsum : kNaN;
}

PointsOfInterest find_points_of_interest(const FaceGrid& g, const CoatingField& f, double cx,
                                         double cz, double radius) {
  if (!(radius > 0)) throw std::invalid_argument("find_points_of_interest: radius must be > 0");
  PointsOfInterest p;
  double hi = -1e300, lo = 1e300;
  for (std::size_t j = 0; j < g.nz; ++j)
    for (std::size_t i = 0; i < g.nx; ++i) {
      const auto k = g.index(i, j);
      if (!g.inside[k] || !std::isfinite(f.gamma0[k])) continue;
      if (std::hypot(g.x(i) - cx, g.z(j) - cz) > radius) continue;
      if (f.gamma0[k] > hi) {
        hi = f.gamma0[k];
        p.perp_node = k;
        p.perp_x_m = g.x(i);
        p.perp_z_m = g.z(j);
      }
      if (f.gamma0[k] < lo) {
        lo = f.gamma0[k];
        p.par_node = k;
        p.par_x_m = g.x(i);
        p.par_z_m = g.z(j);
      }
      p.valid = true;
    }
  p.perp_gamma0 = p.valid ? hi : kNaN;
  p.par_gamma0 = p.valid ? lo : kNaN;
  return p;
}

std::vector<PathPoint> ridge_by_rows(const FaceGrid& g, const std::vector<double>& field,
                                     double z_lo, double z_hi) {
  if (field.size() != g.size())
    throw std::invalid_argument("ridge_by_rows: field size differs from the grid");
  std::vector<PathPoint> out;
  for (std::size_t j = 0; j < g.nz; ++j) {
    if (g.z(j) < z_lo || g.z(j) > z_hi) continue;
    double best = -1e300;
    double bx = kNaN;
    for (std::size_t i = 0; i < g.nx; ++i) {
      const auto k = g.index(i, j);
      if (g.inside[k] && std::isfinite(field[k]) && field[k] > best) {
        best = field[k];
        bx = g.x(i);
      }
    }
    if (std::isfinite(bx)) out.push_back({bx, g.z(j)});
  }
  return out;
}

std::vector<PathPoint> crack_path(const std::vector<double>& x, const std::vector<double>& z,
                                  double z_lo, double z_hi, double bin, std::size_t min_count) {
  if (x.size() != z.size()) throw std::invalid_argument("crack_path: x and z differ in length");
  if (!(bin > 0) || !(z_hi > z_lo))
    throw std::invalid_argument("crack_path: bin must be > 0 and z_hi > z_lo");
  const auto nb = static_cast<std::size_t>(std::ceil((z_hi - z_lo) / bin));
  std::vector<std::vector<double>> bins(nb);
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (z[k] < z_lo || z[k] >= z_hi) continue;
    bins[std::min(nb - 1, static_cast<std::size_t>((z[k] - z_lo) / bin))].push_back(x[k]);
  }
  std::vector<PathPoint> out;
  for (std::size_t b = 0; b < nb; ++b) {
    auto& v = bins[b];
    if (v.size() < std::max<std::size_t>(1, min_count)) continue;
    std::sort(v.begin(), v.end());
    const double med =
        v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
    out.push_back({med, z_lo + (static_cast<double>(b) + 0.5) * bin});
  }
  return out;
}

double mean_distance_to_path(const std::vector<PathPoint>& pts,
                             const std::vector<PathPoint>& path) {
  if (pts.empty() || path.empty()) return kNaN;
  double sum = 0.0;
  for (const auto& p : pts) {
    double best = std::hypot(p[0] - path[0][0], p[1] - path[0][1]);
    for (std::size_t s = 1; s < path.size(); ++s) {
      const double ax = path[s - 1][0], az = path[s - 1][1], bx = path[s][0] - ax,
                   bz = path[s][1] - az;
      const double len2 = bx * bx + bz * bz;
      double t = len2 > 0 ? ((p[0] - ax) * bx + (p[1] - az) * bz) / len2 : 0.0;
      t = std::clamp(t, 0.0, 1.0);
      best = std::min(best, std::hypot(p[0] - ax - t * bx, p[1] - az - t * bz));
    }
    sum += best;
  }
  return sum / static_cast<double>(pts.size());
}

std::vector<std::size_t> face_layer_grains(const engine::Simulation& sim, double face_y,
                                           int inward_sign, double thickness) {
  if (!(thickness > 0)) throw std::invalid_argument("face_layer_grains: thickness must be > 0");
  if (inward_sign != 1 && inward_sign != -1)
    throw std::invalid_argument("face_layer_grains: inward_sign must be +1 or -1");
  std::vector<std::size_t> out;
  const auto& pos = sim.grain_positions();
  for (std::size_t g = 0; g < pos.size(); ++g) {
    const double depth = inward_sign * (pos[g].y() - face_y);
    if (depth >= -1e-12 && depth <= thickness) out.push_back(g);
  }
  return out;
}

std::vector<FaceSample> face_samples(const engine::Simulation& sim,
                                     const std::vector<Mat3>& stresses,
                                     const std::vector<std::size_t>& grains, double porosity) {
  if (stresses.size() != sim.grain_count())
    throw std::invalid_argument("face_samples: one stress per grain expected");
  if (!(porosity >= 0 && porosity < 1))
    throw std::invalid_argument("face_samples: porosity in [0, 1)");
  std::vector<FaceSample> out;
  out.reserve(grains.size());
  const double rho = sim.material().grain_density_kg_m3;
  for (const std::size_t g : grains) {
    FaceSample s;
    s.x_m = sim.grain_positions()[g].x();
    s.z_m = sim.grain_positions()[g].z();
    s.volume_m3 = sim.grain_masses()[g] / rho / (1.0 - porosity);
    s.sxx_pa = stresses[g](0, 0);
    s.szz_pa = stresses[g](2, 2);
    s.sxz_pa = stresses[g](0, 2);
    out.push_back(s);
  }
  return out;
}

}  // namespace arenite::measure
