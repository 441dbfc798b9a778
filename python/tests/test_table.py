"""elbow.Table: the file's grid and forces as NumPy views, the interpolant, bad input."""

import csv

import numpy as np
import pytest

import elbow
from conftest import PAPER_CSV


def paper_rows():
    with open(PAPER_CSV) as f:
        lines = [line for line in f if not line.startswith("#")]
    return [(r["muscle"], float(r["alpha"]), float(r["theta_deg"]), float(r["force_N"])) for r in csv.DictReader(lines)]


@pytest.fixture(scope="module")
def table(paper_table_path):
    return elbow.Table.open(paper_table_path)


def test_grid_and_forces_are_the_csv_nodes(table):
    rows = paper_rows()
    theta = sorted({r[2] for r in rows})
    np.testing.assert_array_equal(table.theta_deg, theta)
    for muscle in ("biceps", "triceps"):
        alpha = sorted({r[1] for r in rows if r[0] == muscle})
        np.testing.assert_array_equal(table.alpha(muscle), alpha)
        F = table.force(muscle)
        assert F.shape == (len(theta), len(alpha))
        for m, a, th, f in rows:
            if m == muscle:  # the CSV stores the biceps negative: the table holds magnitudes
                assert F[theta.index(th), alpha.index(a)] == abs(f)


def test_arrays_are_read_only_views_of_the_table(table):
    for a in (table.theta_deg, table.alpha("biceps"), table.force("triceps")):
        assert not a.flags.owndata and not a.flags.writeable
        with pytest.raises(ValueError):
            a[0] = 1.0
    # Two reads see the same memory: no copy per access.
    assert np.shares_memory(table.force("biceps"), table.force("biceps"))


def test_metadata(table):
    attrs = table.attrs
    assert attrs["schema"] == "elbow-force-table" and attrs["schema_version"] == 2
    assert attrs["model_sha256"] == table.model_sha256 and len(table.model_sha256) == 64
    assert attrs["lever_arms_source"] == "paper-polynomial"


def test_forces_interpolate_the_nodes_and_broadcast(table):
    th = table.theta_deg
    ab, at = table.alpha("biceps"), table.alpha("triceps")
    B, T = table.forces(th[:, None], ab[None, :], at[3])
    assert B.shape == T.shape == (len(th), len(ab))
    np.testing.assert_allclose(B, table.force("biceps"), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(T[:, 0], table.force("triceps")[:, 3], rtol=1e-12, atol=1e-9)
    b, t = table.forces(70.0, 0.8858, 0.29)
    assert b.shape == () and t.shape == ()
    assert th[0] < 70.0 < th[-1] and 0.0 < float(b) and 0.0 < float(t)
    ints = table.forces(np.array([70, 80]), np.array([1, 0]), 0)  # integer dtypes are real numbers
    np.testing.assert_array_equal(ints[0], table.forces([70.0, 80.0], [1.0, 0.0], 0.0)[0])


def test_forces_are_nan_outside_the_grid(table):
    below = table.theta_deg[0] - 1.0
    B, T = table.forces([below, 70.0], 0.5, 0.5)
    assert np.isnan(B[0]) and np.isnan(T[0])
    assert np.isfinite(B[1]) and np.isfinite(T[1])


def test_forces_bad_input(table):
    with pytest.raises(ValueError, match="broadcast"):
        table.forces(np.zeros(3), np.zeros(4), 0.5)
    with pytest.raises(ValueError, match="finite"):
        table.forces([70.0, np.nan], 0.5, 0.5)
    with pytest.raises(TypeError, match="dtype complex"):
        table.forces(70.0, np.array([0.5 + 1j]), 0.5)
    with pytest.raises(TypeError, match="alpha_t"):
        table.forces(70.0, 0.5, "half")
    with pytest.raises(ValueError):
        table.alpha("deltoid")


def test_open_bad_files(tmp_path):
    with pytest.raises(ValueError):
        elbow.Table.open(tmp_path / "missing.h5")
    junk = tmp_path / "junk.h5"
    junk.write_text("not a table\n")
    with pytest.raises(ValueError):
        elbow.Table.open(str(junk))
    with pytest.raises(TypeError):
        elbow.Table.open(42)


def test_default_is_the_shipped_table():
    t = elbow.Table.default()
    assert t.path.endswith("data/elbow_table.h5")
    assert t.model_sha256 == t.attrs["model_sha256"]
    assert t.force("biceps").shape == (len(t.theta_deg), len(t.alpha("biceps")))
