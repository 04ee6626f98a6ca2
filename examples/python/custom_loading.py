#!/usr/bin/env python3
"""A custom loading path written in Python: load, unload, reload to failure.

The engine is driven directly: two rigid platens are added to a Simulation of a specimen,
and a controller called every few steps (Simulation.step's callback) sets the top
platen's velocity from what it reads back — the platen force, hence the axial stress. The
path: load at a constant strain rate until the axial stress reaches a chosen level,
unload to a tenth of it, reload until the stress has fallen to 70 % of its peak (or a
strain limit). The loading and unloading moduli come out of the recorded curve. Writes
OUT/custom_loading.csv and, with gnuplot, OUT/custom_loading.png.

    python3 examples/python/custom_loading.py --out results/custom_loading
"""
import argparse
import pathlib

import numpy as np

import arenite

CONFIG = """[sample]
packing = "lattice"
grains = {grains}
diameter_mm = 10.0
height_mm = 20.0
[test]
type = "ucs"
"""


class CyclicController:
    """Moves the top platen: down (load), up (unload), down again (reload to failure)."""

    def __init__(self, sim, top, area, length, speed, load_to_pa, max_strain):
        self.sim, self.top, self.area, self.length = sim, top, area, length
        self.speed, self.load_to, self.max_strain = speed, load_to_pa, max_strain
        self.phase, self.peak = "load", 0.0
        self.strain, self.stress, self.phases = [], [], []
        sim.set_plane_wall_velocity(top, [0, 0, -speed])

    def __call__(self, sim):
        wall = sim.plane_wall(self.top)
        strain = -wall["displacement"][2] / self.length
        stress = wall["normal_force"] / self.area
        self.strain.append(strain)
        self.stress.append(stress)
        self.phases.append(self.phase)
        if self.phase == "load" and stress >= self.load_to:
            self.phase = "unload"
            sim.set_plane_wall_velocity(self.top, [0, 0, +self.speed])
        elif self.phase == "unload" and stress <= 0.1 * self.load_to:
            self.phase = "reload"
            sim.set_plane_wall_velocity(self.top, [0, 0, -self.speed])
        elif self.phase == "reload":
            self.peak = max(self.peak, stress)
            if stress < 0.7 * self.peak and self.peak > self.load_to:
                return False  # failed: stop stepping
        return strain < self.max_strain


def modulus(strain, stress, lo, hi):
    """Secant slope of stress against strain between stress levels lo and hi (Pa)."""
    sel = (stress >= lo) & (stress <= hi)
    return np.polyfit(strain[sel], stress[sel], 1)[0] if sel.sum() >= 3 else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/custom_loading")
    ap.add_argument("--grains", type=int, default=150)
    ap.add_argument("--load-to-mpa", type=float, default=8.0)
    ap.add_argument("--strain-per-step", type=float, default=2e-7)
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    config = out / "base.toml"
    config.write_text(CONFIG.format(grains=a.grains))
    specimen = arenite.Specimen.build(config)
    sim = arenite.Simulation(specimen)
    tops = sim.sphere_positions[:, 2] + sim.radii
    bottoms = sim.sphere_positions[:, 2] - sim.radii
    z0, z1 = bottoms.min(), tops.max()
    radial = np.hypot(sim.sphere_positions[:, 0] - sim.positions[:, 0].mean(),
                      sim.sphere_positions[:, 1] - sim.positions[:, 1].mean()) + sim.radii
    area = np.pi * radial.max() ** 2
    length = z1 - z0
    sim.add_plane_wall([0, 0, z0], [0, 0, 1], name="bottom")
    top = sim.add_plane_wall([0, 0, z1], [0, 0, -1], name="top")
    sim.step(1)  # fixes the time step
    speed = a.strain_per_step * length / sim.timestep
    ctl = CyclicController(sim, top, area, length, speed, a.load_to_mpa * 1e6, max_strain=0.02)
    sim.step(2_000_000, callback=ctl, every=50)
    strain, stress = np.array(ctl.strain), np.array(ctl.stress)
    phases = np.array(ctl.phases)
    with open(out / "custom_loading.csv", "w") as f:
        f.write("axial_strain,axial_stress_mpa,phase\n")
        for e, s, p in zip(strain, stress, phases):
            f.write(f"{e:.8g},{s * 1e-6:.8g},{p}\n")
    load = phases == "load"
    unload = phases == "unload"
    e_load = modulus(strain[load], stress[load], 0.3 * ctl.load_to, 0.9 * ctl.load_to)
    e_unload = modulus(strain[unload], stress[unload], 0.3 * ctl.load_to, 0.9 * ctl.load_to)
    print(f"custom_loading: {sim.steps} steps, {sim.grain_count} grains; peak {ctl.peak * 1e-6:.2f} MPa "
          f"on reloading; loading modulus {e_load * 1e-9:.2f} GPa, unloading {e_unload * 1e-9:.2f} GPa; "
          f"{sim.bond_count - sim.intact_bond_count} bonds broken")
    if arenite.gnuplot_available():
        series = [(p, 100 * strain[phases == p], 1e-6 * stress[phases == p]) for p in ("load", "unload", "reload")]
        arenite.plot_curves(out / "custom_loading.png", "Load, unload, reload", "axial strain (%)",
                            "axial stress (MPa)", series)


if __name__ == "__main__":
    main()
