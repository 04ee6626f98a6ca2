# tests/python/test_objects.py — Material, Specimen (built, saved, loaded, from arrays) and
# Simulation (stepping, callbacks, arrays, setters) from Python.
import _thread
import gc
import threading
import time

import numpy as np
import pytest

import arenite


def lattice_arrays(n=3, r=1e-3):
    """n^3 touching spheres on a cubic lattice, bonded to their face neighbours."""
    ijk = np.array([(i, j, k) for i in range(n) for j in range(n) for k in range(n)], dtype=float)
    positions = ijk * 2 * r
    radii = np.full(len(positions), r)
    bonds = [(a, b) for a in range(len(ijk)) for b in range(a + 1, len(ijk))
             if np.sum(np.abs(ijk[a] - ijk[b])) == 1]
    return positions, radii, np.array(bonds)


# ---- Material ------------------------------------------------------------------------------

def test_material_keys_units_and_validation(source_dir):
    m = arenite.Material()
    assert m.stiffness_ratio == 2.5 and m.contact_modulus_gpa == pytest.approx(18.6)
    m2 = arenite.Material(stiffness_ratio=1.0, bond_normal_strength_mean_mpa=80)
    assert m2.stiffness_ratio == 1.0 and m2.bond_normal_strength_mean_mpa == pytest.approx(80)
    assert "stiffness_ratio" in arenite.Material.keys
    with pytest.raises(arenite.InputError, match="stiffness_ratio"):
        arenite.Material(stifness_ratio=1.0)  # did you mean
    with pytest.raises(arenite.InputError, match="out of range"):
        m2.stiffness_ratio = -1.0
    assert m2.stiffness_ratio == 1.0
    loaded = arenite.Material.load(source_dir / "examples/materials/niger-delta-sandstone.toml")
    assert loaded.porosity == pytest.approx(0.22)
    assert "stiffness_ratio = 1" in m2.to_toml()


# ---- Specimen ------------------------------------------------------------------------------

def test_specimen_build_save_load(small_ucs, tmp_path):
    s = arenite.Specimen.build(small_ucs)
    assert 100 <= s.grain_count <= 200 and s.bond_count > 0
    s.save(tmp_path / "spec")
    t = arenite.Specimen.load(tmp_path / "spec")
    assert t.grain_count == s.grain_count and t.bond_count == s.bond_count
    assert t.summary["grains"] == s.grain_count
    np.testing.assert_array_equal(t.sphere_positions(), s.sphere_positions())
    with pytest.raises(arenite.InputError):
        arenite.Specimen.load(tmp_path / "missing")


def test_specimen_from_arrays():
    pos, rad, bonds = lattice_arrays()
    s = arenite.Specimen.from_arrays(pos, rad, bonds=bonds)
    assert s.grain_count == 27 and s.sphere_count == 27 and s.bond_count == len(bonds) == 54
    np.testing.assert_allclose(s.sphere_positions(), pos, atol=1e-15)
    # clumps: the spheres at k = 0 and 1 of each (i, j) column form one grain, k = 2 its own
    i, j, k = np.divmod(np.arange(27), 9)[0], np.divmod(np.arange(27), 3)[0] % 3, np.arange(27) % 3
    ids = np.where(k < 2, 3 * i + j, 100 + 3 * i + j)
    c = arenite.Specimen.from_arrays(pos, rad, grain_ids=ids, bonds=[(0, 100), (0, 1)])
    assert c.grain_count == 18 and c.sphere_count == 27 and c.bond_count == 2
    np.testing.assert_allclose(c.sphere_positions(), pos, atol=1e-15)  # rows already grain-ordered
    sim = arenite.Simulation(c)
    assert sim.grain_count == 18
    mass = dict(zip(sim.grain_ids, sim.masses))  # by stable id: the index order is spatial
    assert mass[0] == pytest.approx(2 * mass[1], rel=1e-4)  # grain 0 a doublet, 1 (id 100) single


@pytest.mark.parametrize("change, message", [
    (lambda p, r, g, b: p.__setitem__((4, 1), np.nan), r"positions\[4, 1\] is nan"),
    (lambda p, r, g, b: r.__setitem__(7, -1e-3), r"radii\[7\] is -0.001"),
    (lambda p, r, g, b: r.__setitem__(7, 0.0), r"radii\[7\] is 0"),
    (lambda p, r, g, b: b.__setitem__((3, 1), 99), r"bonds\[3\] = \(\d+, 99\): there is no grain 99"),
    (lambda p, r, g, b: b.__setitem__((0, 1), b[0, 0]), r"bonded to itself"),
    (lambda p, r, g, b: b.__setitem__(1, b[0]), r"the same pair is bonded twice"),
])
def test_bad_arrays_are_refused_and_nothing_is_written(tmp_path, change, message):
    pos, rad, bonds = lattice_arrays()
    change(pos, rad, None, bonds)
    out = tmp_path / "spec"
    with pytest.raises(arenite.InputError, match=message):
        arenite.Specimen.from_arrays(pos, rad, bonds=bonds).save(out)
    assert not out.exists()


def test_mismatched_lengths_are_refused():
    pos, rad, bonds = lattice_arrays()
    with pytest.raises(arenite.InputError, match=r"radii must be a 1-D array of n = 27"):
        arenite.Specimen.from_arrays(pos, rad[:-1])
    with pytest.raises(arenite.InputError, match=r"grain_ids must be a 1-D integer array of n = 27"):
        arenite.Specimen.from_arrays(pos, rad, grain_ids=np.arange(26))
    with pytest.raises(arenite.InputError, match=r"positions must be an \(n, 3\) array"):
        arenite.Specimen.from_arrays(pos[:, :2], rad)
    with pytest.raises(arenite.InputError, match="bonds must be an"):
        arenite.Specimen.from_arrays(pos, rad, bonds=np.arange(6))
    with pytest.raises(arenite.InputError, match="grain 0: .*"):  # a clump must be connected
        arenite.Specimen.from_arrays(pos[[0, 26]], rad[[0, 26]], grain_ids=[0, 0])
    with pytest.raises(arenite.InputError, match="grain_ids must be integers"):
        arenite.Specimen.from_arrays(pos, rad, grain_ids=np.arange(27) + 0.5)
    with pytest.raises(arenite.InputError, match="positions is empty"):
        arenite.Specimen.from_arrays(np.zeros((0, 3)), np.zeros(0))


def test_a_specimen_from_arrays_saves_and_loads(tmp_path):
    pos, rad, bonds = lattice_arrays()
    s = arenite.Specimen.from_arrays(pos, rad, bonds=bonds)
    s.save(tmp_path / "spec")
    t = arenite.Specimen.load(tmp_path / "spec")
    assert t.summary["cementation"]["method"] == "arrays" and t.bond_count == 54
    np.testing.assert_array_equal(t.sphere_positions(), s.sphere_positions())


# ---- Simulation ----------------------------------------------------------------------------

def simulation(**kw):
    pos, rad, bonds = lattice_arrays()
    return arenite.Simulation(arenite.Specimen.from_arrays(pos, rad, bonds=bonds), **kw)


def address(a):
    return a.__array_interface__["data"][0]


def test_arrays_are_zero_copy_read_only_views():
    sim = simulation()
    a, b = sim.positions, sim.positions
    assert a.shape == (27, 3) and a.dtype == np.float64
    assert address(a) == address(b)  # the engine's memory, not copies
    assert not a.flags.writeable and not a.flags.owndata
    with pytest.raises(ValueError):
        a[0, 0] = 1.0
    sim.set_velocities(np.tile([0.0, 0.0, 1e-3], (27, 1)))
    before = a.copy()
    sim.step(10)
    assert address(sim.positions) == address(a)  # same memory while valid ...
    assert not np.array_equal(a, before)         # ... showing the state after the step
    np.testing.assert_allclose(a[:, 2] - before[:, 2], 10 * sim.timestep * 1e-3, rtol=1e-6)
    assert sim.radii.shape == (27,) and sim.grain_ids.dtype == np.uint32
    assert sim.bond_intact.shape == (54,) and sim.bond_intact.sum() == 54
    assert list(sim.bond_modes()) == [-1] * 54
    for name in ("velocities", "angular_velocities", "forces", "torques", "external_forces",
                 "masses", "sphere_positions", "sphere_grains", "bond_ids", "fixed"):
        v = getattr(sim, name)
        assert not v.flags.writeable and address(v) == address(getattr(sim, name)), name


def test_arrays_outlive_the_simulation_object():
    sim = simulation()
    pos, vel = sim.positions, sim.velocities
    expected = pos.copy()
    del sim
    gc.collect()
    np.testing.assert_array_equal(pos, expected)  # the view keeps its owner alive
    assert vel.sum() == 0.0
    assert pos.base is not None


def test_setters_check_their_arrays():
    sim = simulation()
    with pytest.raises(arenite.InputError, match=r"\(27, 3\)"):
        sim.set_velocities(np.zeros((26, 3)))
    bad = np.zeros((27, 3))
    bad[5, 2] = np.inf
    with pytest.raises(arenite.InputError, match="row 5"):
        sim.set_external_forces(bad)
    f = np.zeros((27, 3))
    f[:, 2] = -1e-3
    sim.set_external_forces(f)
    np.testing.assert_array_equal(sim.external_forces, f)
    sim.set_fixed(np.arange(27) == 0)
    assert sim.fixed[0] == 1 and sim.fixed[1:].sum() == 0
    sim.step(200)
    assert sim.positions[:, 2].mean() < 2e-3  # pushed down, the held grain stays
    wall = sim.add_plane_wall([0, 0, -1e-3], [0, 0, 1], velocity=[0, 0, 0])
    assert sim.plane_wall(wall)["normal"] == [0, 0, 1]


def test_callback_every_n_steps_and_early_stop():
    sim = simulation()
    seen = []
    assert sim.step(100, callback=lambda s: seen.append(s.steps), every=25) == 100
    assert seen == [25, 50, 75, 100]
    assert sim.step(100, callback=lambda s: s.steps < 150, every=10) == 50
    assert sim.steps == 150
    with pytest.raises(ZeroDivisionError):
        sim.step(10, callback=lambda s: 1 / 0, every=5)


def test_ctrl_c_stops_a_long_step_between_two_steps():
    sim = simulation()
    timer = threading.Timer(0.3, _thread.interrupt_main)  # as if SIGINT arrived
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        sim.step(10**12)
    timer.join()
    steps = sim.steps
    assert 0 < steps < 10**12
    assert sim.step(5) == 5 and sim.steps == steps + 5  # still usable


def test_two_threads_step_two_simulations_at_once(small_ucs):
    """The GIL is released while the engine steps: the two step() calls overlap in time (with
    the GIL held they could not), and Python code runs meanwhile."""
    spec = arenite.Specimen.build(small_ucs)
    sims = [arenite.Simulation(spec), arenite.Simulation(spec)]
    for s in sims:
        s.set_velocities(np.tile([1e-4, 0, 0], (s.grain_count, 1)))
    steps = 2000
    t0 = time.perf_counter()
    sims[0].step(steps)
    one = time.perf_counter() - t0
    spans = {}

    def work(i):
        t = time.perf_counter()
        sims[i].step(4 * steps)
        spans[i] = (t, time.perf_counter())

    ticks = 0
    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    while any(t.is_alive() for t in threads):
        ticks += 1  # the main thread runs Python while both step
        time.sleep(0.001)
    for t in threads:
        t.join()
    overlap = min(spans[0][1], spans[1][1]) - max(spans[0][0], spans[1][0])
    assert overlap > 0.5 * min(e - s for s, e in spans.values()), (spans, one)
    assert ticks > 10
    # both simulations computed the same thing (same specimen, same start)
    sims[1].step(steps)
    np.testing.assert_array_equal(sims[0].positions, sims[1].positions)
