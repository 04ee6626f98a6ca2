#!/usr/bin/env python3
"""Writes ucs_curve.csv: a SYNTHETIC uniaxial compression curve for the worked example.

The paper (Antony et al., Fig. 9) shows its lab curves only as plots; this script makes a
curve with the paper's headline values (UCS ≈ 125 MPa, E ≈ 18.6 GPa, ν ≈ 0.25 in the linear
part) and the usual shape of a sandstone UCS test, in the CSV layout `arenite lab` reads
(rock-mechanics convention, compression positive; strains as plain fractions):

  pre-peak, written as strain as a function of stress σ (MPa) up to σp = 125 MPa:
    ε_a = σ/E + c0 (1 − exp(−σ/σ0)) + b (σ/σp)^8        crack closure, linear, damage
    ε_l = −ν σ/E − d (σ/σp)^10                           linear, then dilatant cracking
  with E = 18 600 MPa, ν = 0.25, c0 = 4e-4, σ0 = 8 MPa, b = 6e-4, d = 1.5e-3;
  post-peak: 8 points of stress falling to 45 % of σp while ε_a grows by 1.2e-4 and ε_l
  by −4e-4 per point (brittle softening);
  noise: Gaussian, 0.05 MPa on stress and 2e-6 on each strain (strain-gauge level), from a
  fixed seed so the file is reproducible.

Only the Python 3 standard library is used.  Run:  python3 make_synthetic_ucs_curve.py
"""
import math
import random

E_MPA = 18600.0
NU = 0.25
PEAK_MPA = 125.0
C0, SIGMA0 = 4e-4, 8.0
B_DAMAGE, D_DILATION = 6e-4, 1.5e-3
STRESS_NOISE_MPA = 0.05
STRAIN_NOISE = 2e-6
SEED = 38


def main():
    rng = random.Random(SEED)
    rows = []
    steps = 60
    for i in range(steps + 1):
        s = PEAK_MPA * i / steps
        ea = s / E_MPA + C0 * (1.0 - math.exp(-s / SIGMA0)) + B_DAMAGE * (s / PEAK_MPA) ** 8
        el = -NU * s / E_MPA - D_DILATION * (s / PEAK_MPA) ** 10
        rows.append((s, ea, el))
    s_p, ea_p, el_p = rows[-1]
    for j in range(1, 9):
        rows.append((s_p * (1.0 - 0.55 * j / 8), ea_p + 1.2e-4 * j, el_p - 4e-4 * j))
    lines = [
        "# SYNTHETIC data, not a measurement: made by make_synthetic_ucs_curve.py",
        "# (UCS 125 MPa, E 18.6 GPa, nu 0.25 in the linear part; seed 38).",
        "# Compression positive; strains are fractions; lateral strain < 0 = expansion.",
        "axial_stress_mpa,axial_strain,lateral_strain",
    ]
    for k, (s, ea, el) in enumerate(rows):
        if k > 0:
            s += rng.gauss(0.0, STRESS_NOISE_MPA)
            ea += rng.gauss(0.0, STRAIN_NOISE)
            el += rng.gauss(0.0, STRAIN_NOISE)
        lines.append(f"{s + 0.0:.3f},{ea + 0.0:.7f},{el + 0.0:.7f}")
    with open("ucs_curve.csv", "w", encoding="utf-8") as out:
        out.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
