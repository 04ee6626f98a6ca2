#!/usr/bin/env python3
"""Writes psa_load_steps.csv: SYNTHETIC photo-stress (PSA) load steps for the worked example.

The paper (Antony et al., Fig. 5) gives only the fitted slopes k1 = 6 MN/m and
k2 = 2.4 MN/m, not its raw readings, so this script makes readings that a reflection
polariscope and the image analysis could have produced for a V-notch sample of Niger Delta
sandstone, by running the reduction of src/arenite/lab/photo_stress.hpp backwards:

  1. deviator stress at the ⊥ point grows linearly with the load fraction P/Pu
     (20 MPa at P/Pu = 0.5); the ∥ point carries 60 % of it;
  2. grain force F = σ A / [C (1 − φ)] with A = π d² (sphere surface, d = 80 µm), C = 9,
     φ = 0.22 (Mavko et al. 2009);
  3. grain displacement u = F / k with k1 = 6e6 N/m at ⊥ and k2 = 2.4e6 N/m at ∥;
  4. retardation δ = 2 t f (1 + ν) σ / E with t = 300 µm, f = 0.06, E = 18.6 GPa, ν = 0.25;
  5. noise: Gaussian, σ_δ = 0.4 nm on each retardation (grey-field polariscope resolution
     is of the order of 1–2 nm) and σ_u = 0.0002 µm on each displacement, from a fixed seed
     so the file is reproducible.

Only the Python 3 standard library is used.  Run:  python3 make_synthetic_psa.py
"""
import math
import random

K1_N_PER_M = 6.0e6
K2_N_PER_M = 2.4e6
COATING_THICKNESS_M = 300e-6
STRAIN_OPTIC_COEFFICIENT = 0.06
YOUNGS_MODULUS_PA = 18.6e9
POISSON_RATIO = 0.25
COORDINATION_NUMBER = 9.0
POROSITY = 0.22
GRAIN_DIAMETER_M = 80e-6
STRESS_PERP_AT_HALF_LOAD_PA = 20e6
PAR_TO_PERP = 0.6
RETARDATION_NOISE_NM = 0.4
DISPLACEMENT_NOISE_UM = 0.0002
SEED = 2019


def main():
    rng = random.Random(SEED)
    area = math.pi * GRAIN_DIAMETER_M ** 2
    force_per_stress = area / (COORDINATION_NUMBER * (1.0 - POROSITY))
    retardation_per_stress = (2.0 * COATING_THICKNESS_M * STRAIN_OPTIC_COEFFICIENT
                              * (1.0 + POISSON_RATIO) / YOUNGS_MODULUS_PA)
    lines = [
        "# SYNTHETIC data, not a measurement: made by make_synthetic_psa.py from",
        "# k1 = 6 MN/m, k2 = 2.4 MN/m (Antony et al., Fig. 5) with Gaussian noise",
        f"# (retardation SD {RETARDATION_NOISE_NM} nm, displacement SD {DISPLACEMENT_NOISE_UM} um, seed {SEED}).",
        "step,load_fraction,retardation_perp_nm,retardation_par_nm,displacement_perp_um,displacement_par_um",
    ]
    for step in range(1, 11):
        load_fraction = 0.05 * step
        s_perp = STRESS_PERP_AT_HALF_LOAD_PA * load_fraction / 0.5
        s_par = PAR_TO_PERP * s_perp
        d_perp = s_perp * retardation_per_stress * 1e9 + rng.gauss(0.0, RETARDATION_NOISE_NM)
        d_par = s_par * retardation_per_stress * 1e9 + rng.gauss(0.0, RETARDATION_NOISE_NM)
        u_perp = s_perp * force_per_stress / K1_N_PER_M * 1e6 + rng.gauss(0.0, DISPLACEMENT_NOISE_UM)
        u_par = s_par * force_per_stress / K2_N_PER_M * 1e6 + rng.gauss(0.0, DISPLACEMENT_NOISE_UM)
        lines.append(f"{step},{load_fraction:.2f},{d_perp:.2f},{d_par:.2f},{u_perp:.6f},{u_par:.6f}")
    with open("psa_load_steps.csv", "w", encoding="utf-8") as out:
        out.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
