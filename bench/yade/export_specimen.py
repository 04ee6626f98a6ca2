#!/usr/bin/python3
"""bench/yade/export_specimen.py DIR OUT.npz

Writes a saved Arenite specimen (`arenite sample ... --out DIR`) as plain numpy arrays for
the YADE side-by-side benchmark (clumped_ucs.py): spheres (centre, radius, grain index),
grain masses, bonds (sphere a, sphere b, bond radius, strengths, stiffnesses), the sphere
pairs of different grains that overlap as built (reference overlaps δ⁰, bonded or not),
the material, the two platens as `arenite bench --specimen DIR` places them, and the time
step Arenite takes between them.

Needs Debian's python3 with the arenite module (`make build`, docs/python.md).

Everything is in the order of an Arenite Simulation made from the specimen (its sphere and
grain indices), so the bonds, the overlaps and the masses agree with one another.
"""
import math
import sys

import numpy as np

import arenite


def overlapping_pairs(x, r, grain):
    """Sphere pairs (i < j) of different grains whose spheres overlap: sweep along x."""
    order = np.argsort(x[:, 0], kind="stable")
    xs, rs, gs = x[order], r[order], grain[order]
    reach = 2.0 * float(r.max())
    hi = np.searchsorted(xs[:, 0], xs[:, 0] + reach, side="right")
    pa, pb, depth = [], [], []
    for i in range(len(xs)):
        j = np.arange(i + 1, hi[i])
        if j.size == 0:
            continue
        d = np.linalg.norm(xs[j] - xs[i], axis=1)
        ov = rs[i] + rs[j] - d
        keep = (ov > 0.0) & (gs[j] != gs[i])
        pa.append(np.full(int(keep.sum()), i))
        pb.append(j[keep])
        depth.append(ov[keep])
    pa = order[np.concatenate(pa)]
    pb = order[np.concatenate(pb)]
    lo, up = np.minimum(pa, pb), np.maximum(pa, pb)
    return lo, up, np.concatenate(depth)


def main(argv):
    if len(argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    src, out = argv[1], argv[2]
    spec = arenite.Specimen.load(src)
    summary = spec.summary
    cem = summary.get("cementation", {})
    rule = cem.get("bond_radius", "smaller_sphere")
    if rule != "smaller_sphere":
        sys.stderr.write("export_specimen: bond_radius = %r is not exported (the module does not "
                         "give the neck radii); use the default smaller_sphere\n" % rule)
        return 2
    mat = spec.material
    sim = arenite.Simulation(spec, threads=1)
    x = np.array(sim.sphere_positions, dtype=np.float64)
    r = np.array(sim.radii, dtype=np.float64)
    grain = np.array(sim.sphere_grains, dtype=np.int64)
    mass = np.array(sim.masses, dtype=np.float64)
    ba = np.array(sim.bond_sphere_a, dtype=np.int64)
    bb = np.array(sim.bond_sphere_b, dtype=np.int64)

    # the platens as `arenite bench --specimen` places them: the cylinder's end planes
    # (normals +z and -z) moved to touch the outermost sphere; the top one moves down at
    # axial strain rate 1/s, the bottom one stays
    z_bottom = float(np.min(x[:, 2] - r))
    z_top = float(np.max(x[:, 2] + r))
    gap = z_top - z_bottom
    centre = np.array([0.5 * (x[:, 0].min() + x[:, 0].max()), 0.5 * (x[:, 1].min() + x[:, 1].max())])
    radius_xy = float(np.max(np.hypot(x[:, 0] - centre[0], x[:, 1] - centre[1]) + r))
    sim.add_plane_wall([0.0, 0.0, z_bottom], [0.0, 0.0, 1.0], name="bottom")
    sim.add_plane_wall([0.0, 0.0, z_top], [0.0, 0.0, -1.0], velocity=[0.0, 0.0, -1.0 * gap],
                       name="top")
    sim.step(1)  # first neighbour build and time step, as the bench does
    dt = float(sim.timestep)

    # the laws' constants (docs/physics.md §2, §3)
    E = mat.contact_modulus_gpa * 1e9
    Eb = mat.bond_modulus_gpa * 1e9
    K = mat.stiffness_ratio
    rmin_pair = np.minimum(r[ba], r[bb])
    rsum = r[ba] + r[bb]
    bond_radius = mat.bond_radius_multiplier * rmin_pair
    area = math.pi * bond_radius**2
    bond_kn = Eb / rsum * area  # k̄n A, N/m
    bond_kr = Eb / rsum * math.pi * bond_radius**4 / 4.0  # k̄n I, N m/rad (bending)
    bond_ktw = Eb / rsum / K * math.pi * bond_radius**4 / 2.0  # k̄s J, N m/rad (twist)

    pa, pb, depth = overlapping_pairs(x, r, grain)
    contact_kn = math.pi * np.minimum(r[pa], r[pb])**2 * E / (r[pa] + r[pb])
    # which bonds sit on an overlapping pair (the rest were installed across a small gap)
    key = lambda a, b: np.minimum(a, b) * len(r) + np.maximum(a, b)
    bond_on_overlap = np.isin(key(ba, bb), key(pa, pb))

    np.savez_compressed(
        out,
        sphere_pos=x, sphere_radius=r, sphere_grain=grain, grain_mass=mass,
        bond_a=ba, bond_b=bb, bond_radius=bond_radius,
        bond_normal_strength=np.full(len(ba), mat.bond_normal_strength_mean_mpa * 1e6),
        bond_shear_strength=np.full(len(ba), mat.bond_shear_strength_mean_mpa * 1e6),
        bond_kn=bond_kn, bond_kr=bond_kr, bond_ktw=bond_ktw, bond_on_overlap=bond_on_overlap,
        overlap_a=pa, overlap_b=pb, overlap_depth=depth, overlap_kn=contact_kn,
        contact_modulus=E, bond_modulus=Eb, stiffness_ratio=K,
        friction_coefficient=mat.friction_coefficient, density=mat.grain_density_kg_m3,
        local_damping=mat.local_damping, contact_damping_ratio=mat.contact_damping_ratio,
        platen_z_bottom=z_bottom, platen_z_top=z_top, platen_speed=1.0 * gap,
        axial_strain_rate=1.0, centre_xy=centre, radius_xy=radius_xy,
        arenite_dt=dt,
        grains=sim.grain_count, spheres=sim.sphere_count, bonds=sim.bond_count,
    )
    print("export_specimen: %s -> %s: grains=%d spheres=%d bonds=%d (%d on overlapping pairs, %d "
          "across a gap) overlapping pairs=%d arenite_dt=%.4e s platen gap=%.4g m"
          % (src, out, sim.grain_count, sim.sphere_count, sim.bond_count, int(bond_on_overlap.sum()),
             int((~bond_on_overlap).sum()), len(pa), dt, gap))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
