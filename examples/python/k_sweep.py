#!/usr/bin/env python3
"""K sweep: UCS strength and Young's modulus against the stiffness ratio K = kn/ks.

One specimen is built once and every K runs on that same object (no rebuild, no file);
each run writes its usual outputs under OUT/K<k>/. Writes OUT/k_sweep.csv and, with
gnuplot, OUT/k_sweep.png (stress-strain curves) and OUT/k_sweep_strength.png.

    python3 examples/python/k_sweep.py --out results/k_sweep
    python3 examples/python/k_sweep.py --out /tmp/ks --grains 150 --k 1 2.5   # seconds
"""
import argparse
import pathlib
import shutil

import arenite

CONFIG = """# the K sweep's base run: a lattice cylinder (sample.packing = "lattice": fast, regular)
[sample]
packing = "lattice"
grains = {grains}
diameter_mm = {diameter_mm}
height_mm = {height_mm}
[test]
type = "ucs"
post_peak_axial_strain = 0.004
[output]
vtk = false
plots = false
checkpoints = false
progress = "off"
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/k_sweep")
    ap.add_argument("--grains", type=int, default=1000)
    ap.add_argument("--k", type=float, nargs="+", default=[1.0, 1.5, 2.0, 2.5, 3.0])
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    scale = (a.grains / 150) ** (1 / 3)  # same grain size at any count: 150 grains in 10 x 20 mm
    config = out / "ucs.toml"
    config.write_text(CONFIG.format(grains=a.grains, diameter_mm=round(10 * scale, 2),
                                    height_mm=round(20 * scale, 2)))
    specimen = arenite.Specimen.build(config)
    print(f"k_sweep: specimen of {specimen.grain_count} grains, {specimen.bond_count} bonds")
    rows, curves = [], []
    for k in a.k:
        run_dir = out / f"K{k:g}"
        shutil.rmtree(run_dir, ignore_errors=True)  # this script's own output from before
        r = arenite.run(config, run_dir, overrides={"material.stiffness_ratio": k},
                        specimen=specimen, threads=a.threads)
        res = r["results"]
        rows.append((k, res["peak_axial_stress_mpa"], res["youngs_modulus_gpa"],
                     res["poisson_ratio"], res["cracks_tensile"], res["cracks_shear"]))
        curves.append((f"K = {k:g}", 100 * r["curve"]["axial_strain"], r["curve"]["axial_stress_mpa"]))
    with open(out / "k_sweep.csv", "w") as f:
        f.write("stiffness_ratio,peak_axial_stress_mpa,youngs_modulus_gpa,poisson_ratio,"
                "cracks_tensile,cracks_shear\n")
        for row in rows:
            f.write(",".join("" if v is None else f"{v:.6g}" for v in row) + "\n")
    print("   K   UCS (MPa)   E (GPa)    nu")
    for k, ucs, e, nu, *_ in rows:
        print(f"{k:4g}  {ucs:10.2f}  {e:8.2f}  {nu if nu is not None else float('nan'):5.3f}")
    if arenite.gnuplot_available():
        arenite.plot_curves(out / "k_sweep.png", "UCS against K", "axial strain (%)",
                            "axial stress (MPa)", curves)
        arenite.plot_curves(out / "k_sweep_strength.png", "UCS strength against K",
                            "stiffness ratio K", "peak axial stress (MPa)",
                            [("UCS", [r[0] for r in rows], [r[1] for r in rows],
                              "linespoints lw 2 pt 7")])
        print(f"k_sweep: plots in {out}/k_sweep.png, {out}/k_sweep_strength.png")
    else:
        print("k_sweep: gnuplot not found, no plots")


if __name__ == "__main__":
    main()
