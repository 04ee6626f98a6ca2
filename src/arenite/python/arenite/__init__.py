"""Arenite from Python: the commands as functions, the specimen and the engine as objects.

The commands (``run``, ``resume``, ``reproduce``, ``sample``, ``lab``, ``calibrate``,
``check``) call the very functions the ``arenite`` command line calls, so a run from here
writes byte for byte what the same run from the command line writes. Each returns the
summary the command wrote, as a dict. Units are SI except where a key's name says
otherwise (``..._mpa``, ``..._gpa``), as in the files. See docs/python.md.
"""

import json
import os

import numpy as np

from . import _arenite
from ._arenite import InputError, InstabilityError, Interrupted, Material, Simulation, Specimen

__version__ = _arenite.version
__all__ = [
    "InputError", "InstabilityError", "Interrupted", "Material", "Simulation", "Specimen",
    "run", "resume", "reproduce", "sample", "lab", "calibrate", "check", "read_csv",
    "executable", "plot_curves", "gnuplot_available",
]


def executable():
    """The ``arenite`` executable that reproduce and calibrate start their runs with:
    $ARENITE_EXECUTABLE, else the one built with this module."""
    return os.environ.get("ARENITE_EXECUTABLE", _arenite.default_executable)


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float, np.integer, np.floating)):
        return repr(float(v)) if isinstance(v, (float, np.floating)) else str(int(v))
    if isinstance(v, (str, os.PathLike)):
        return json.dumps(os.fspath(v))  # a TOML basic string
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"override value {v!r}: expected a bool, number, string or list")


def _overrides(overrides):
    """{"material.stiffness_ratio": 1.0} or {"material": {"stiffness_ratio": 1.0}} or
    ["material.stiffness_ratio=1.0"] -> ["material.stiffness_ratio=1.0"] (the CLI's --set)."""
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        out = []
        for key, value in overrides.items():
            if isinstance(value, dict):
                out += _overrides({f"{key}.{k}": v for k, v in value.items()})
            else:
                out.append(f"{key}={_toml_value(value)}")
        return out
    if isinstance(overrides, str):
        return [overrides]
    return [str(o) for o in overrides]


def read_csv(path):
    """A numeric CSV as written by a run (curve.csv, cracks.csv): {column: float64 array}."""
    with open(path, encoding="utf-8") as f:
        lines = [line for line in f if line.strip() and not line.startswith("#")]
    header = [h.strip() for h in lines[0].split(",")] if lines else []
    data = np.array([[float(x) for x in line.split(",")] for line in lines[1:]],
                    dtype=np.float64).reshape(-1, len(header))
    return {name: np.ascontiguousarray(data[:, i]) for i, name in enumerate(header)}


def _with_curves(summary, out):
    summary["curve"] = read_csv(os.path.join(out, "curve.csv"))
    summary["cracks"] = read_csv(os.path.join(out, "cracks.csv"))
    return summary


def _path(p):
    return "" if p is None else os.fspath(p)


def run(config, out, overrides=None, threads=1, specimen=None, lab_curve=None, force=False,
        overwrite=False):
    """``arenite run CONFIG --out OUT``: one virtual lab test (UCS, triaxial, V-notch).

    overrides: the ``--set`` keys, as a dict ({"material.stiffness_ratio": 1.0}).
    specimen: a saved specimen's directory (``--specimen``) or a Specimen object.
    overwrite: OUT may hold a previous run, whose files are removed first (else refused).
    Returns summary.json's content plus "curve" and "cracks": the run's curve.csv and
    cracks.csv as {column: numpy array}.
    """
    spec_dir, spec = "", None
    if isinstance(specimen, Specimen):
        spec = specimen
    elif specimen is not None:
        spec_dir = os.fspath(specimen)
    text = _arenite.run(os.fspath(config), os.fspath(out), _overrides(overrides), int(threads),
                        spec_dir, _path(lab_curve), bool(force), bool(overwrite), spec)
    return _with_curves(json.loads(text), os.fspath(out))


def resume(out, threads=0):
    """``arenite resume OUT``: continue a run from its newest valid checkpoint."""
    return _with_curves(json.loads(_arenite.resume(os.fspath(out), int(threads))), os.fspath(out))


def sample(config, out, overrides=None, threads=0, force=False, skeleton_check=True):
    """``arenite sample CONFIG --out OUT``: build and save a specimen; returns
    specimen.json's content (``Specimen.load(out)`` reads the specimen)."""
    return json.loads(_arenite.sample(os.fspath(config), os.fspath(out), _overrides(overrides),
                                      int(threads), bool(force), bool(skeleton_check)))


def lab(config, out, overrides=None):
    """``arenite lab LAB.toml --out OUT``: reduce lab data; returns lab-summary.json."""
    return json.loads(_arenite.lab(os.fspath(config), os.fspath(out), _overrides(overrides)))


def calibrate(config, out, overrides=None):
    """``arenite calibrate CALIB.toml --out OUT``; returns calibration.json's content with
    "exit_code" added (0 converged, 4 conflicting targets, 5 not converged)."""
    code, text = _arenite.calibrate(os.fspath(config), os.fspath(out), _overrides(overrides),
                                    executable())
    summary = json.loads(text)
    summary["exit_code"] = code
    return summary


def check(config, kind="auto", overrides=None, print_effective=False):
    """``arenite check CONFIG``: validate without running; raises InputError listing every
    problem. Returns {"kind", "description", "effective_toml"}."""
    return _arenite.check(os.fspath(config), kind, _overrides(overrides), bool(print_effective))


def reproduce(out, quick=False, jobs=2, grains=0, specimen=None, overrides=None,
              lab_curve=None, seeds=0):
    """``arenite reproduce --out OUT [--seeds N]``: the paper's study, as stated and
    calibrated (seeds 0: the default, 1 with quick or a specimen, else 3). Returns {"report": path,
    "calibration": calibration.json, "as_stated": {run: summary.json or None},
    "calibrated": {...}, "exit_code": 0 when the calibration converged and every run
    succeeded}; run names as the folders of OUT/<set>/runs/."""
    code, text = _arenite.reproduce(os.fspath(out), bool(quick), int(jobs), int(grains),
                                    _path(lab_curve), _path(specimen), _overrides(overrides),
                                    executable(), int(seeds))
    summary = json.loads(text)
    summary["exit_code"] = code
    return summary


# ---- Specimen: the Python side of its constructors ---------------------------------------

_specimen_build = Specimen.build


def _build(config, overrides=None):
    """Specimen.build(CONFIG, overrides=None): the specimen a run configuration asks for
    (the builder's random packing, the lattice cylinder, or test.specimen_dir), in memory."""
    return _specimen_build(os.fspath(config), _overrides(overrides))


Specimen.build = staticmethod(_build)
Specimen.summary = property(lambda self: json.loads(self.summary_json()),
                            doc="specimen.json's content, as a dict")


# ---- plots: the project's gnuplot renderer ------------------------------------------------

def gnuplot_available():
    """Whether gnuplot with its pngcairo terminal is installed (the project's plots use it)."""
    return _arenite.gnuplot_available()


def plot_curves(png, title, xlabel, ylabel, series):
    """Line plot into PNG with gnuplot, as the run's own plots: series is a list of
    (label, x, y) or (label, x, y, gnuplot style) with x, y sequences or numpy arrays."""
    rows = []
    for s in series:
        label, x, y = s[0], np.asarray(s[1], dtype=float), np.asarray(s[2], dtype=float)
        rows.append((str(label), x.tolist(), y.tolist(), s[3] if len(s) > 3 else "lines lw 2"))
    _arenite.plot_curves(os.fspath(png), title, xlabel, ylabel, rows)
