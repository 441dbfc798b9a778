"""Fixtures of the figure and export tests: the `elbow` binary (ELBOW_BIN) and small tables
the tests make themselves, never the shipped default table."""
import os
import re
import subprocess
import sys

import h5py
import numpy as np
import pytest

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(SOURCE, "scripts"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
PAPER_CSV = os.path.join(SOURCE, "tests", "data", "paper_force_tables.csv")
TABLE5_CSV = os.path.join(SOURCE, "data", "table5_series.csv")
# The coarse mesh of the C++ fixtures (tests/coarse_model_text.hpp): 3 x 1 x 8 cells.
COARSE_CELLS = (3, 1, 8)
COARSE_ZONES = "1, 1, 2, 2, 1, 1"


@pytest.fixture(scope="session")
def elbow():
    path = os.environ.get("ELBOW_BIN", os.path.join(SOURCE, "build", "apps", "elbow"))
    assert os.access(path, os.X_OK), f"no elbow binary at {path} (set ELBOW_BIN)"
    return path


def run(args, check=True):
    p = subprocess.run(args, capture_output=True, text=True, timeout=300)
    if check:
        assert p.returncode == 0, f"{args}: exit {p.returncode}\n{p.stderr}"
    return p


@pytest.fixture(scope="session")
def paper_table(elbow, tmp_path_factory):
    """The paper's 141 x 11 force tables as a schema table (`elbow import-table`)."""
    path = str(tmp_path_factory.mktemp("paper") / "paper.h5")
    run([elbow, "import-table", "--csv", PAPER_CSV, "--out", path])
    return path


def coarse_model_text():
    with open(os.path.join(SOURCE, "data", "upper_limb.toml")) as f:
        text = f.read()
    text = re.sub(r"cells = \[[0-9, ]+\]", "cells = [%d, %d, %d]" % COARSE_CELLS, text)
    return re.sub(r"cells_along_zones = \[[0-9, ]+\]", f"cells_along_zones = [{COARSE_ZONES}]", text)


@pytest.fixture(scope="session")
def field_table(paper_table, tmp_path_factory):
    """The paper's table plus synthetic contact forces and fibre-stretch fields on the coarse
    model's mesh, with one node not converged: every figure has data."""
    path = str(tmp_path_factory.mktemp("fields") / "fields.h5")
    rng = np.random.default_rng(7)
    n_el = int(np.prod(COARSE_CELLS))
    with h5py.File(paper_table, "r") as src, h5py.File(path, "w") as dst:
        for k, v in src.attrs.items():
            dst.attrs[k] = v
        dst.attrs["model_config"] = coarse_model_text()
        # h5py writes variable-length strings and datasets without checksums, which schema
        # version 2 refuses; version 1 allows both (docs/equilibrium.md, "Table file").
        dst.attrs["schema_version"] = np.int32(1)
        for g in ("grid", "biceps", "triceps", "lever_arms"):
            src.copy(g, dst)
        n_th = dst["grid/theta_deg"].shape[0]
        for m, share in (("biceps", 0.2), ("triceps", 0.35)):
            g = dst[m]
            n_al = g["alpha"].shape[0]
            g["contact_force_N"] = share * g["force_N"][()] * np.linspace(0.5, 1.5, n_th)[:, None]
            g["hinge_moment_Nmm"] = g["force_N"][()] * np.linspace(20.0, 45.0, n_th)[:, None]
            stretch = rng.uniform(0.9, 1.3, (n_th, n_al, n_el, 27)).astype(np.float32)
            change = rng.uniform(-0.03, 0.03, stretch.shape).astype(np.float32)
            g["fibre_stretch"] = stretch
            g["fibre_stretch_no_contact"] = (stretch * (1 - change)).astype(np.float32)
            g["force_no_contact_N"] = g["force_N"][()]
            conv = np.ones((n_th, n_al), dtype=np.uint8)
            conv[5, n_al - 1] = 0  # theta node 5 without contact did not converge at alpha = 1
            g["converged_no_contact"] = conv
    return path
