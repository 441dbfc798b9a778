"""`cmake --install build --component python` lays out an importable package (into a DESTDIR
here, so that the test leaves the interpreter's site-packages alone)."""

import os
import subprocess
import sys

import elbow


def test_installed_package_imports_and_solves(paper_table_path, tmp_path):
    env = dict(os.environ, DESTDIR=str(tmp_path))
    subprocess.run([os.environ["ELBOW_CMAKE"], "--install", os.environ["ELBOW_BUILD_DIR"], "--component", "python"],
                   env=env, check=True, capture_output=True, timeout=120)
    site = str(tmp_path) + os.environ["ELBOW_PYTHON_INSTALL_DIR"]
    code = ("import elbow, sys; r = elbow.Engine(elbow.Table.open(sys.argv[1])).forward(0.8858, 0.29, 44.0); "
            "print(elbow.__file__); print(repr(r.theta_deg))")
    p = subprocess.run([sys.executable, "-c", code, paper_table_path], env=dict(os.environ, PYTHONPATH=site),
                       capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    where, theta = p.stdout.split()
    assert where.startswith(site)
    assert float(theta) == elbow.Engine(elbow.Table.open(paper_table_path)).forward(0.8858, 0.29, 44.0).theta_deg
