// lab_tests/tensile.hpp — the tensile strength tests as lab tests of the protocol
// (lab_test.hpp): test.type = "brazilian" (ISRM suggested method 1978) and
// "direct_tension".
//
// Promise:
//   brazilian: the disc (sample.geometry = "brazilian": axis y through (0, 0, R), 38 mm ×
//     19 mm by default) between two flat rigid platens at its lowest and highest grain
//     (z = 0 and z = D), or (test.platen_shape = "curved_jaws") the ISRM curved jaws: two
//     cylinder walls of radius 1.5 R touching those grains, closing by shrinking their
//     radii; at a constant rate (each at ε̇·D/2). The load P is the mean of the two
//     platens' forces (the jaws': their forces along the loaded diameter); the tensile strength is
//     σt = 2P/(πDt) at the peak load (D, t the disc's nominal diameter and thickness).
//   direct_tension: the cylinder's end layers of grains (within grip_layer_diameters mean
//     grain diameters of its lowest and highest grain) are gripped — made kinematic, they
//     move with the grips and the bonds among them never deform — and pulled apart at a
//     constant rate (each grip at ε̇·L/2); σt = peak force / (πR²) of the nominal section.
//   Both: the loading strain is the grips' or platens' approach (or separation) over the
//     loaded length (D or L); the rate, when 0, is chosen as the compression tests' is
//     (compression.hpp: the smaller of the inertial-number rate at p_ref = σ̄c/3 and the
//     rate taking wave_transits_to_peak elastic-wave transits of the loaded length to
//     reach σ̄c/E); a record every record_every_axial_strain; stop when the stress has
//     fallen to stop_stress_fraction of its peak (once the peak passed peak_guard_fraction
//     of σ̄c), at max_axial_strain, post_peak_axial_strain past the peak, or max_steps.
//   The Brazilian test also samples, at each new maximum of the load, the mean Love–Weber
//   stress (measure::grain_stresses) of the grains within centre_radius_fraction·R of the
//   disc centre, with the elastic solution of a disc under two diametral point loads
//   (Hondros 1959; Timoshenko & Goodier 1970 §41) averaged over the same grains; summarize
//   compares them at the sample nearest half the peak load (docs/lab-tests.md).
// All state is plain values visited by the archive: checkpoints resume bitwise.
#pragma once

#include "arenite/lab_tests/lab_test.hpp"
#include "arenite/lab_tests/run_config.hpp"

namespace arenite::lab_tests {

LabTestType brazilian_lab_test();
LabTestType direct_tension_lab_test();

/// The elastic stress of a disc of diameter D, thickness t under two point loads P along
/// its z diameter (Timoshenko & Goodier 1970 §41), at (x, z) from the centre; tension
/// positive: at the centre σxx = 2P/(πDt), σzz = −6P/(πDt).
struct DiscStress {
  double xx = 0.0, zz = 0.0, xz = 0.0;
};
DiscStress diametral_disc_stress(double load_n, double diameter_m, double thickness_m, double x_m,
                                 double z_m);

}  // namespace arenite::lab_tests
