# tests/python/test_install.py — scripts/install-python.sh makes `import arenite` work for
# /usr/bin/python3 from any directory (here into a scratch site directory, not the system's).
import os
import pathlib
import subprocess

import arenite


def test_install_script_points_a_site_directory_at_the_build(source_dir, tmp_path):
    build_python = pathlib.Path(arenite.__file__).resolve().parents[1]
    site = tmp_path / "site"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["ARENITE_SITE_DIR"] = str(site)
    subprocess.run(["bash", str(source_dir / "scripts" / "install-python.sh"), str(build_python)],
                   check=True, env=env, capture_output=True)
    assert (site / "arenite.pth").read_text().strip() == str(build_python)
    env.pop("ARENITE_SITE_DIR")
    r = subprocess.run(["/usr/bin/python3", "-c",
                        f"import site; site.addsitedir({str(site)!r}); import arenite; "
                        "print(arenite.__file__, arenite.__version__)"],
                       cwd="/", env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(str(build_python / "arenite" / "__init__.py"))
