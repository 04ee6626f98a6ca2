# tests/python/conftest.py — shared fixtures of the Python suites: the arenite executable
# the module was built with, the source tree, and small configurations (a 150-grain lattice
# cylinder: seconds per run).
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("ARENITE_SOURCE_DIR",
                                         pathlib.Path(__file__).resolve().parents[2]))

SMALL_UCS = """[material]
stiffness_ratio = 2.5
[sample]
packing = "lattice"
grains = 300
diameter_mm = 10.0
height_mm = 20.0
[test]
type = "ucs"
[output]
vtk = false
plots = false
checkpoints = false
progress = "off"
"""


@pytest.fixture(scope="session")
def exe():
    import arenite
    return arenite.executable()


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE_DIR


@pytest.fixture
def small_ucs(tmp_path):
    p = tmp_path / "small_ucs.toml"
    p.write_text(SMALL_UCS)
    return p


def run_cli(exe, *args):
    """The command line's exit code, stdout and stderr."""
    r = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr
