// measure/compression_curve.cpp — see compression_curve.hpp.
#include "arenite/measure/compression_curve.hpp"

namespace arenite::measure {

std::vector<double> curve_row(const CurvePoint& p) {
  return {p.time_s,
          static_cast<double>(p.step),
          p.axial_strain,
          p.lateral_strain,
          p.volumetric_strain,
          p.axial_stress_pa * 1e-6,
          p.confining_stress_pa * 1e-6,
          p.deviator_stress_pa * 1e-6,
          static_cast<double>(p.cracks_tensile),
          static_cast<double>(p.cracks_shear),
          p.kinetic_energy_j};
}

lab::IsrmResult reduce_curve(const std::vector<CurvePoint>& curve, double confining_pressure_pa) {
  std::vector<double> s, ea, el;
  s.reserve(curve.size());
  for (const auto& p : curve) {
    s.push_back(p.axial_stress_pa);
    ea.push_back(p.axial_strain);
    el.push_back(p.lateral_strain);
  }
  lab::IsrmOptions o;
  o.confining_pressure_pa = confining_pressure_pa;
  return lab::reduce_compression_curve(s, ea, el, o);
}

}  // namespace arenite::measure
