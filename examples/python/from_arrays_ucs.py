#!/usr/bin/env python3
"""A specimen from arrays through a UCS test: the way a packing measured by X-ray
tomography (sphere centres, radii, grain labels, cemented contacts) enters Arenite.

Here the "measurement" is synthesised: spheres on a jittered face-centred cubic lattice
inside a cylinder, radii drawn around the lattice's touching radius, each touching or
overlapping neighbour pair cemented. Specimen.from_arrays checks the arrays (finite,
positive radii, matching lengths, bonds between existing grains), builds the rigid grains
and bonds, and arenite.run tests that specimen object. Writes OUT/specimen/ and the run in
OUT/ucs/.

    python3 examples/python/from_arrays_ucs.py --out results/from_arrays
"""
import argparse
import pathlib
import shutil

import numpy as np

import arenite

RUN = """[test]
type = "ucs"
post_peak_axial_strain = 0.004
[output]
vtk = false
plots = false
checkpoints = false
progress = "off"
"""


def synthetic_packing(diameter, height, cells_across, seed):
    """Centres, radii and cemented pairs of an FCC packing in a cylinder (SI units)."""
    a = diameter / cells_across  # cubic cell edge
    base = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    n = int(np.ceil(height / a)) + 1
    m = cells_across + 1
    cells = np.array([(i, j, k) for i in range(-m, m) for j in range(-m, m) for k in range(n)])
    pts = ((cells[:, None, :] + base[None, :, :]).reshape(-1, 3)) * a
    r0 = a / (2 * np.sqrt(2))  # touching radius of FCC
    rng = np.random.default_rng(seed)
    pts = pts + rng.normal(0, 0.02 * r0, pts.shape)
    radii = r0 * rng.uniform(0.97, 1.06, len(pts))
    inside = ((np.hypot(pts[:, 0], pts[:, 1]) + radii <= diameter / 2)
              & (pts[:, 2] - radii >= 0) & (pts[:, 2] + radii <= height))
    pts, radii = pts[inside], radii[inside]
    d = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2)
    gap = d - radii[:, None] - radii[None, :]
    i, j = np.nonzero(np.triu(gap < 0.02 * r0, 1))  # touching or overlapping: cemented
    return pts, radii, np.stack([i, j], axis=1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/from_arrays")
    ap.add_argument("--cells", type=int, default=6, help="FCC cells across the diameter")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    positions, radii, bonds = synthetic_packing(0.010, 0.020, a.cells, a.seed)
    # one sphere per grain here; a tomography label image gives grain_ids for clumps
    specimen = arenite.Specimen.from_arrays(positions, radii, bonds=bonds, seed=a.seed)
    s = specimen.summary
    print(f"from_arrays: {s['grains']} grains, {s['bonds']} bonds, porosity {s['porosity']:.3f}, "
          f"coordination {s['coordination_number']:.2f}")
    shutil.rmtree(out / "specimen", ignore_errors=True)
    specimen.save(out / "specimen")
    config = out / "ucs.toml"
    config.write_text(RUN)
    shutil.rmtree(out / "ucs", ignore_errors=True)
    r = arenite.run(config, out / "ucs", specimen=specimen)
    res = r["results"]
    print(f"from_arrays: UCS {res['peak_axial_stress_mpa']:.2f} MPa, E {res['youngs_modulus_gpa']:.2f} GPa, "
          f"{res['cracks_tensile']} tensile and {res['cracks_shear']} shear cracks")


if __name__ == "__main__":
    main()
