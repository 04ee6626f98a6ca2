// measure/compression_curve.hpp — the recorded curve of a compression test and its
// reduction by the same ISRM rules as a laboratory curve (lab/isrm.hpp).
//
// Promise: a CurvePoint is one row of curve.csv (the column names are kCurveColumns, in
// that order, units in the names). reduce_curve passes (σ1, ε_a, ε_l) of the loading stage
// to lab::reduce_compression_curve with σ3, so simulated and laboratory curves are reduced
// number for number; it refuses (std::invalid_argument) a curve the ISRM reduction refuses.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "arenite/lab/isrm.hpp"

namespace arenite::measure {

struct CurvePoint {
  double time_s = 0.0;
  std::uint64_t step = 0;
  double axial_strain = 0.0;
  double lateral_strain = 0.0;
  double volumetric_strain = 0.0;
  double axial_stress_pa = 0.0;      ///< σ1
  double confining_stress_pa = 0.0;  ///< σ3 (applied by the membrane, or read from the cylinder)
  double deviator_stress_pa = 0.0;   ///< q = σ1 − σ3
  std::uint64_t cracks_tensile = 0;
  std::uint64_t cracks_shear = 0;
  double kinetic_energy_j = 0.0;
};

inline const std::vector<std::string>& curve_columns() {
  static const std::vector<std::string> c = {"time_s",
                                             "step",
                                             "axial_strain",
                                             "lateral_strain",
                                             "volumetric_strain",
                                             "axial_stress_mpa",
                                             "confining_stress_mpa",
                                             "deviator_stress_mpa",
                                             "cracks_tensile",
                                             "cracks_shear",
                                             "kinetic_energy_j"};
  return c;
}
std::vector<double> curve_row(const CurvePoint& p);

lab::IsrmResult reduce_curve(const std::vector<CurvePoint>& curve, double confining_pressure_pa);

}  // namespace arenite::measure
