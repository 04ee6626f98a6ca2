# tests/python/test_examples.py — every script in examples/python/ runs, on a small specimen.
import csv
import subprocess
import sys


def run_example(source_dir, name, *args):
    r = subprocess.run([sys.executable, str(source_dir / "examples" / "python" / name), *map(str, args)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def test_k_sweep(source_dir, tmp_path):
    out = run_example(source_dir, "k_sweep.py", "--out", tmp_path, "--grains", 150, "--k", 1, 2.5)
    with open(tmp_path / "k_sweep.csv") as f:
        rows = list(csv.DictReader(f))
    assert [float(r["stiffness_ratio"]) for r in rows] == [1.0, 2.5]
    assert all(float(r["peak_axial_stress_mpa"]) > 0 for r in rows)
    assert (tmp_path / "K1" / "curve.csv").exists() and (tmp_path / "K2.5" / "summary.json").exists()
    if "no plots" not in out:
        assert (tmp_path / "k_sweep.png").stat().st_size > 0


def test_from_arrays_ucs(source_dir, tmp_path):
    out = run_example(source_dir, "from_arrays_ucs.py", "--out", tmp_path, "--cells", 3)
    assert "UCS" in out
    assert (tmp_path / "specimen" / "specimen.bin").exists()
    assert (tmp_path / "ucs" / "summary.json").exists()


def test_custom_loading(source_dir, tmp_path):
    out = run_example(source_dir, "custom_loading.py", "--out", tmp_path)
    with open(tmp_path / "custom_loading.csv") as f:
        phases = {r["phase"] for r in csv.DictReader(f)}
    assert phases == {"load", "unload", "reload"}, out
    assert "loading modulus" in out
