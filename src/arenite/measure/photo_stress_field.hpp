// measure/photo_stress_field.hpp — the virtual photo-stress analysis (PSA) of a specimen
// face: grain-scale stress smoothed onto a regular x–z grid, the strain a birefringent
// coating bonded to that face would take, its retardation, principal directions and
// maximum shear strain, the points of interest of the paper's area scan, and the
// comparison of a crack path with the ridge of maximum shear (docs/physics.md, "Virtual
// photo-stress analysis"; docs/vnotch.md).
//
// Promise (SI units; stresses and strains compression positive, the rock-mechanics
// convention of docs/lab.md):
//   FaceGrid: nodes (x0 + i·h, z0 + j·h), row-major (index j·nx + i), a node is inside
//     when the given predicate says so; outside nodes carry NaN in every field.
//   smooth_face_stress: Gaussian kernel average of the grains' Love–Weber stresses,
//     volume-weighted: σ(x) = Σ w_g V_g σ_g / Σ w_g V_g, w_g = exp(−|x − x_g|²/(2s²)) for
//     |x − x_g| ≤ 3s, else 0 (a ratio estimator, so a uniform grain stress is reproduced
//     exactly also where the kernel is cut by the specimen's edge); a node with no grain
//     within 3s is NaN.
//   coating_strain: plane-stress Hooke's law with the rock's E and ν,
//     εxx = (σxx − νσzz)/E, εzz = (σzz − νσxx)/E, γxz = 2(1 + ν)σxz/E;
//     principal strains ε1,2 = (εxx + εzz)/2 ± √(((εxx − εzz)/2)² + (γxz/2)²) (ε1 ≥ ε2, ε1
//     the most compressive), θ1 the direction of ε1 from +x towards +z in (−90°, 90°];
//     retardation δ = 2·t·f·(ε1 − ε2) (reflection polariscope, double pass; Dally & Riley
//     1991); maximum in-plane shear strain γmax = ε1 − ε2; the two grey-field components
//     in the loading frame γ0 = εzz − εxx = (ε1 − ε2)cos 2θz and γ45 = γxz, θz the angle of
//     ε1 from the vertical (γ0 > 0: the vertical, loading direction dominates, the paper's
//     ⊥ region; γ0 < 0: the horizontal dominates, the ∥ region).
//   find_points_of_interest: within `radius` of a centre (the notch tip), the inside nodes
//     with the largest γ0 (⊥) and the smallest γ0 (∥).
//   ridge_by_rows / crack_path / mean_distance_to_path: the maximum-shear ridge as the x of
//     the largest γmax in each grid row; a crack path as the median x of the crack positions
//     in each z bin; the mean over the crack-path points of the distance to the ridge
//     polyline.
// Impossible arguments throw std::invalid_argument.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "arenite/engine/simulation.hpp"

namespace arenite::measure {

struct FaceGrid {
  double x0_m = 0.0, z0_m = 0.0, spacing_m = 0.0;
  std::size_t nx = 0, nz = 0;
  std::vector<std::uint8_t> inside;  ///< nx·nz
  double x(std::size_t i) const { return x0_m + spacing_m * static_cast<double>(i); }
  double z(std::size_t j) const { return z0_m + spacing_m * static_cast<double>(j); }
  std::size_t size() const { return nx * nz; }
  std::size_t index(std::size_t i, std::size_t j) const { return j * nx + i; }
};

/// Nodes covering [x_lo, x_hi] × [z_lo, z_hi] with spacing h (the last node at or before the
/// upper bound).
FaceGrid make_face_grid(double x_lo_m, double x_hi_m, double z_lo_m, double z_hi_m,
                        double spacing_m, const std::function<bool(double, double)>& inside);

/// One grain of the face layer: centre in the face plane, its bulk volume and its in-plane
/// Love–Weber stress components (compression positive).
struct FaceSample {
  double x_m = 0.0, z_m = 0.0;
  double volume_m3 = 0.0;
  double sxx_pa = 0.0, szz_pa = 0.0, sxz_pa = 0.0;
};

struct PlaneStressField {
  std::vector<double> sxx_pa, szz_pa, sxz_pa;  ///< per grid node, NaN outside or without data
};

PlaneStressField smooth_face_stress(const std::vector<FaceSample>& samples, const FaceGrid& grid,
                                    double kernel_sd_m);

struct CoatingParameters {
  double thickness_m = 300e-6;             ///< t
  double strain_optic_coefficient = 0.06;  ///< f
  double youngs_modulus_pa = 18.6e9;       ///< rock E
  double poisson_ratio = 0.25;             ///< rock ν
};
void check(const CoatingParameters& p);  ///< throws std::invalid_argument

struct CoatingStrain {
  double exx = 0.0, ezz = 0.0, gxz = 0.0;  ///< engineering shear γxz
  double e1 = 0.0, e2 = 0.0;
  double theta1_deg = 0.0;  ///< direction of ε1 from +x towards +z, (−90, 90]
  double retardation_m = 0.0;
  double max_shear_strain = 0.0;  ///< ε1 − ε2
  double gamma0 = 0.0;            ///< εzz − εxx
  double gamma45 = 0.0;           ///< γxz
};
CoatingStrain coating_strain(double sxx_pa, double szz_pa, double sxz_pa,
                             const CoatingParameters& p);

struct CoatingField {
  std::vector<double> exx, ezz, gxz, e1, e2, theta1_deg, retardation_m, max_shear_strain, gamma0,
      gamma45;
};
CoatingField simulate_coating(const PlaneStressField& stress, const CoatingParameters& p);

/// Bilinear interpolation of a node field at (x, z) from the surrounding inside nodes
/// (weights renormalised over the inside ones); NaN when none is inside.
double sample_grid(const FaceGrid& grid, const std::vector<double>& field, double x_m, double z_m);

struct PointsOfInterest {
  bool valid = false;
  std::size_t perp_node = 0, par_node = 0;
  double perp_x_m = 0.0, perp_z_m = 0.0, par_x_m = 0.0, par_z_m = 0.0;
  double perp_gamma0 = 0.0, par_gamma0 = 0.0;
};
PointsOfInterest find_points_of_interest(const FaceGrid& grid, const CoatingField& field,
                                         double centre_x_m, double centre_z_m, double radius_m);

using PathPoint = std::array<double, 2>;  ///< (x, z), m
/// Per grid row with z in [z_lo, z_hi]: (x of the largest finite value, z).
std::vector<PathPoint> ridge_by_rows(const FaceGrid& grid, const std::vector<double>& field,
                                     double z_lo_m, double z_hi_m);
/// Per z bin [z_lo + k·bin, z_lo + (k+1)·bin) holding ≥ min_count points: (median x, bin centre).
std::vector<PathPoint> crack_path(const std::vector<double>& x_m, const std::vector<double>& z_m,
                                  double z_lo_m, double z_hi_m, double bin_m,
                                  std::size_t min_count = 1);
/// Mean over `points` of the distance to the polyline `path` (its segments); NaN when
/// either is empty.
double mean_distance_to_path(const std::vector<PathPoint>& points,
                             const std::vector<PathPoint>& path);

/// Grains (current indices) whose centre lies within `thickness_m` of the face plane
/// y = face_y_m on the specimen side `inward_sign` (+1: y ≥ face_y_m).
std::vector<std::size_t> face_layer_grains(const engine::Simulation& sim, double face_y_m,
                                           int inward_sign, double thickness_m);
/// The FaceSamples of those grains from per-grain stresses (measure::grain_stresses order),
/// bulk volume = grain volume/(1 − φ).
std::vector<FaceSample> face_samples(const engine::Simulation& sim,
                                     const std::vector<Mat3>& stresses,
                                     const std::vector<std::size_t>& grains, double porosity);

}  // namespace arenite::measure
