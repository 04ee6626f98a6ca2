# tests/python/test_commands.py — the commands as Python functions: the same outputs as the
# command line, byte for byte, and the same error messages (issue: a Python interface).
import json
import os

import numpy as np
import pytest

import arenite
from conftest import run_cli


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def without_performance(summary):
    s = dict(summary)
    s.pop("performance", None)
    return s


def test_run_is_byte_identical_to_the_command_line(exe, small_ucs, tmp_path):
    py_out, cli_out = tmp_path / "py", tmp_path / "cli"
    sets = {"material.stiffness_ratio": 2.0, "test.post_peak_axial_strain": 0.004}
    r = arenite.run(small_ucs, py_out, overrides=sets, threads=1)
    code, stdout, stderr = run_cli(exe, "run", small_ucs, "--out", cli_out, "--threads", 1,
                                   "--set", "material.stiffness_ratio=2.0",
                                   "--set", "test.post_peak_axial_strain=0.004")
    assert code == 0, stderr
    for name in ("curve.csv", "cracks.csv"):
        assert read_bytes(py_out / name) == read_bytes(cli_out / name), name
    with open(cli_out / "summary.json") as f:
        cli_summary = json.load(f)
    with open(py_out / "summary.json") as f:
        py_file = json.load(f)
    # everything but the timings (wall and CPU seconds, load) is the same
    assert without_performance(py_file) == without_performance(cli_summary)
    # the dict returned is the file, plus the curves as arrays
    assert {k: v for k, v in r.items() if k not in ("curve", "cracks")} == py_file
    assert r["results"]["peak_axial_stress_mpa"] > 0
    curve = r["curve"]
    assert isinstance(curve["axial_strain"], np.ndarray) and curve["axial_strain"].dtype == np.float64
    assert len(curve["axial_strain"]) == len(curve["axial_stress_mpa"]) > 10
    assert np.max(curve["axial_stress_mpa"]) == pytest.approx(
        r["results"]["peak_axial_stress_mpa"], rel=1e-6)
    assert len(r["cracks"]["step"]) == r["results"]["cracks_tensile"] + r["results"]["cracks_shear"]
    assert "arenite run: ucs" in stdout
    # a directory that holds a run is refused (as by the CLI) unless overwrite
    with pytest.raises(arenite.InputError) as e:
        arenite.run(small_ucs, cli_out)
    code, _, stderr = run_cli(exe, "run", small_ucs, "--out", py_out)
    assert code == 2
    assert stderr.strip() == "arenite: error: " + str(e.value).strip().replace(str(cli_out), str(py_out))


def test_a_config_error_is_an_input_error_with_the_cli_message(exe, small_ucs, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(small_ucs.read_text().replace("stiffness_ratio = 2.5", "stiffness_ratio = -1"))
    out = tmp_path / "out"
    with pytest.raises(arenite.InputError) as e:
        arenite.run(bad, out)
    assert not out.exists()  # raised before anything is written
    code, _, stderr = run_cli(exe, "run", bad, "--out", tmp_path / "cli")
    assert code == 2
    assert stderr.strip() == "arenite: error: " + str(e.value).strip()
    assert f"{bad}:2" in str(e.value)  # file:line
    issue = e.value.issues[0]
    assert issue["file"] == str(bad) and issue["line"] == 2 and issue["key"] == "material.stiffness_ratio"
    assert isinstance(e.value, ValueError)


def test_a_bad_override_names_the_key(small_ucs, tmp_path):
    with pytest.raises(arenite.InputError, match="materail"):
        arenite.run(small_ucs, tmp_path / "out", overrides={"materail.stiffness_ratio": 1.0})
    assert not (tmp_path / "out").exists()


def test_check(exe, small_ucs):
    r = arenite.check(small_ucs)
    assert r["kind"] == "run" and "lattice" in r["description"]
    code, stdout, _ = run_cli(exe, "check", small_ucs)
    assert code == 0 and stdout.strip() == f"{small_ucs}: valid — {r['description']}"
    assert "[material]" in r["effective_toml"]
    with pytest.raises(arenite.InputError, match="does not exist"):
        arenite.check(small_ucs.parent / "missing.toml")


def test_lab_is_byte_identical_to_the_command_line(exe, source_dir, tmp_path):
    lab_toml = source_dir / "examples" / "lab" / "lab.toml"
    r = arenite.lab(lab_toml, tmp_path / "py")
    code, _, stderr = run_cli(exe, "lab", lab_toml, "--out", tmp_path / "cli")
    assert code == 0, stderr
    for name in ("lab-summary.json", "material.toml", "psa-steps.csv"):
        assert read_bytes(tmp_path / "py" / name) == read_bytes(tmp_path / "cli" / name), name
    with open(tmp_path / "py" / "lab-summary.json") as f:
        assert r == json.load(f)


def test_resume_without_checkpoints_is_an_input_error(exe, tmp_path):
    with pytest.raises(arenite.InputError) as e:
        arenite.resume(tmp_path)
    code, _, stderr = run_cli(exe, "resume", tmp_path)
    assert code == 2 and stderr.strip() == "arenite: error: " + str(e.value).strip()


def test_sample_reproduce_calibrate_refuse_bad_input_like_the_cli(exe, small_ucs, tmp_path):
    bad = tmp_path / "s.toml"
    bad.write_text("[sample]\ngrains = -3\n")
    with pytest.raises(arenite.InputError) as e:
        arenite.sample(bad, tmp_path / "s")
    code, _, stderr = run_cli(exe, "sample", bad, "--out", tmp_path / "s2")
    assert code == 2 and stderr.strip() == "arenite: error: " + str(e.value).strip()
    with pytest.raises(arenite.InputError, match="only sample"):
        arenite.reproduce(tmp_path / "r", quick=True, overrides={"material.stiffness_ratio": 1})
    with pytest.raises(arenite.InputError):
        arenite.calibrate(small_ucs, tmp_path / "c")  # a run config is no calibration file
    assert not (tmp_path / "s").exists() and not (tmp_path / "c").exists()


def test_sigint_during_a_run_is_interrupted_with_a_checkpoint(small_ucs, tmp_path):
    """SIGINT stops a run as it stops the CLI's (checkpoint, then arenite.Interrupted, a
    KeyboardInterrupt), and Python's own SIGINT handler is back afterwards."""
    import signal
    import threading
    out = tmp_path / "out"
    slow = {"output.checkpoints": True, "test.axial_strain_rate_per_s": 0.05,
            "test.max_steps": 3_000_000}
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(arenite.Interrupted) as e:
        arenite.run(small_ucs, out, overrides=slow)
    timer.join()
    assert isinstance(e.value, KeyboardInterrupt) and e.value.signal == signal.SIGINT
    assert f"arenite resume {out}" in str(e.value)
    assert any((out / "checkpoints").iterdir())
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_sample_is_the_command_lines(exe, tmp_path):
    cfg = tmp_path / "s.toml"
    cfg.write_text("[sample]\ngrains = 100\ndiameter_mm = 8.0\nheight_mm = 16.0\n"
                   "target_coordination_number = 7.5\n")
    r = arenite.sample(cfg, tmp_path / "py", skeleton_check=False)
    code, _, stderr = run_cli(exe, "sample", cfg, "--out", tmp_path / "cli", "--no-skeleton-check")
    assert code == 0, stderr
    with open(tmp_path / "py" / "specimen.json") as f:
        assert r == json.load(f)
    with open(tmp_path / "cli" / "specimen.json") as f:
        cli = json.load(f)
    timing = ("build_wall_s",)
    assert {k: v for k, v in r.items() if k not in timing} == {k: v for k, v in cli.items() if k not in timing}
    a, b = arenite.Specimen.load(tmp_path / "py"), arenite.Specimen.load(tmp_path / "cli")
    assert r["grains"] == a.grain_count == 100
    np.testing.assert_array_equal(a.sphere_positions(), b.sphere_positions())
    np.testing.assert_array_equal(a.sphere_radii(), b.sphere_radii())
    np.testing.assert_array_equal(a.bond_spheres(), b.bond_spheres())
