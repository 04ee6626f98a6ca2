// lab_tests/skeleton_check.cpp — see skeleton_check.hpp.
#include "arenite/lab_tests/skeleton_check.hpp"

#include <memory>

#include "arenite/lab_tests/compression.hpp"
#include "arenite/sample/builder.hpp"

namespace arenite::lab_tests {

sample::SkeletonCheck check_skeleton(const sample::SampleOptions& specimen_options,
                                     const model::Material& material,
                                     const SkeletonCheckOptions& o) {
  sample::SampleOptions so = specimen_options;
  so.grains = o.proxy_grains;
  so.threads = o.threads;
  if (!dynamic_cast<const sample::CylinderSpecimen*>(so.geometry.get()))
    so.geometry = std::make_shared<sample::CylinderSpecimen>();
  // a proxy of a few hundred grains has more of them at the walls: take the coordination
  // number that emerges (the bonds are removed anyway)
  so.coordination_tolerance = 14.0;
  const sample::Specimen proxy = sample::build_specimen(so, material);
  engine::EngineOptions eo;
  eo.threads = o.threads;
  engine::Simulation sim = proxy.make_simulation(material, eo);
  CompressionTestOptions t;
  t.kind = TestKind::Triaxial;
  t.confining_pressure_pa = o.confining_pressure_pa;
  t.skeleton = true;
  t.post_peak_axial_strain = 0.02;
  t.max_axial_strain = 0.06;
  t.record_every_axial_strain = 5e-5;
  CompressionTestState st = start_compression_test(sim, t, proxy.stats.porosity);
  run_compression_test(sim, st, t, {});
  sample::SkeletonCheck k;
  k.done = true;
  k.grains = proxy.grains.size();
  k.confining_pressure_pa = o.confining_pressure_pa;
  k.friction_coefficient = material.friction_coefficient;
  k.friction_angle_peak_deg = mobilised_friction_angle_deg(st.curve[st.peak_index]);
  k.friction_angle_end_deg = mobilised_friction_angle_deg(st.curve.back());
  k.axial_strain_at_peak = st.curve[st.peak_index].axial_strain;
  k.peak_reached = peak_reached(st, t);
  return k;
}

}  // namespace arenite::lab_tests
