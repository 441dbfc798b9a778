"""`elbow solve series --sto/--mot/--sto-forces`, `elbow export-table --sto` and
`elbow export-fields --pvd`: files that parse in OpenSim's storage format and as VTK XML, with
the solver's and the table's numbers."""
import json
import math
import os
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

from conftest import TABLE5_CSV, run
from sto_reader import read_sto


def series_json(elbow, table):
    out = run([elbow, "solve", "series", "--table", table, "--input", TABLE5_CSV, "--json", "--no-live-fallback"]).stdout
    return [json.loads(x) for x in out.splitlines()]


def test_series_motion_and_forces_storage_files(elbow, paper_table, tmp_path):
    sto, mot, forces = (str(tmp_path / n) for n in ("elbow.sto", "elbow.mot", "forces.sto"))
    run([elbow, "solve", "series", "--table", paper_table, "--input", TABLE5_CSV, "--no-live-fallback",
         "--sto", sto, "--mot", mot, "--sto-forces", forces])
    answers = series_json(elbow, paper_table)
    for path in (sto, mot):
        s = read_sto(path)
        assert s["header"]["inDegrees"] == "yes" and s["labels"] == ["time", "r_elbow_flex"]
        assert [r[0] for r in s["rows"]] == [a["t"] for a in answers]
        assert [r[1] for r in s["rows"]] == pytest.approx([a["theta_deg"] for a in answers], rel=1e-9)
    f = read_sto(forces)
    assert f["labels"] == ["time", "r_elbow_flex", "BIClong_activation", "TRIlong_activation", "BIClong_force_N",
                           "TRIlong_force_N", "external_force_N"]
    for row, a in zip(f["rows"], answers):
        assert row[1:] == pytest.approx([a["theta_deg"], a["alpha_b"], a["alpha_t"], a["biceps_force_N"],
                                         a["triceps_force_N"], a["force_N"]], rel=1e-9)


def test_series_storage_into_a_missing_directory_is_bad_input(elbow, paper_table, tmp_path):
    p = run([elbow, "solve", "series", "--table", paper_table, "--input", TABLE5_CSV, "--no-live-fallback",
             "--sto", str(tmp_path / "no" / "x.sto")], check=False)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and p.stdout == ""
    assert "does not exist" in p.stderr


def test_series_storage_needs_increasing_time_before_solving(elbow, paper_table, tmp_path):
    series = tmp_path / "back.csv"
    series.write_text("t,alpha_b,alpha_t,force_N\n1,0.8858,0.29,44\n1,0.32,0.29,44\n")
    p = run([elbow, "solve", "series", "--table", paper_table, "--input", str(series), "--no-live-fallback",
             "--mot", str(tmp_path / "x.mot")], check=False)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and p.stdout == ""
    assert "t must increase strictly" in p.stderr and not (tmp_path / "x.mot").exists()
    # without a storage file the same series is fine: the rule is OpenSim's, not the solver's
    run([elbow, "solve", "series", "--table", paper_table, "--input", str(series), "--no-live-fallback"])


def test_export_table_storage_files_hold_the_table(elbow, field_table, tmp_path):
    run([elbow, "export-table", field_table, "--sto", str(tmp_path / "sto")])
    with h5py.File(field_table, "r") as h:
        theta = h["grid/theta_deg"][()]
        for m in ("biceps", "triceps"):
            alpha, force = h[m]["alpha"][()], h[m]["force_N"][()]
            for name, values in (("force_N", force), ("contact_force_N", h[m]["contact_force_N"][()])):
                s = read_sto(str(tmp_path / "sto" / f"{m}_{name}.sto"))
                assert s["header"]["independent_variable"] == "theta_deg"
                assert len(s["rows"]) == theta.size and len(s["labels"]) == alpha.size + 1
                assert s["labels"][1:] == [f"alpha_{a:.6g}" for a in alpha]
                rows = np.array(s["rows"])
                np.testing.assert_array_equal(rows[:, 0], theta)
                np.testing.assert_allclose(rows[:, 1:], values, rtol=1e-9)
        la = read_sto(str(tmp_path / "sto" / "lever_arms_mm.sto"))
        rows = np.array(la["rows"])
        np.testing.assert_allclose(rows[:, 1], h["lever_arms/biceps_mm"][()], rtol=1e-9)
        np.testing.assert_allclose(rows[:, 3], -282.5 * np.sin(np.radians(rows[:, 0])), rtol=1e-9)


def test_export_table_marks_unconverged_nodes_nan(elbow, paper_table, tmp_path):
    table = str(tmp_path / "holes.h5")
    with h5py.File(paper_table, "r") as src, h5py.File(table, "w") as dst:
        for k, v in src.attrs.items():
            dst.attrs[k] = v
        for g in ("grid", "biceps", "triceps", "lever_arms"):
            src.copy(g, dst)
        conv = dst["biceps/converged"][()]
        conv[3, 4] = 0
        dst["biceps/converged"][...] = conv
    run([elbow, "export-table", table, "--sto", str(tmp_path)])
    rows = np.array(read_sto(str(tmp_path / "biceps_force_N.sto"))["rows"])
    assert math.isnan(rows[3, 5]) and np.isfinite(np.delete(rows.ravel(), 3 * rows.shape[1] + 5)).all()


def test_export_fields_column_is_a_pvd_series_over_theta(elbow, field_table, tmp_path):
    pvd = str(tmp_path / "tri.pvd")
    p = run([elbow, "export-fields", field_table, "--muscle", "triceps", "--alpha", "1", "--pvd", pvd])
    with h5py.File(field_table, "r") as h:
        theta = h["grid/theta_deg"][()]
        a = h["triceps/fibre_stretch"][:, -1].astype(float)
        b = h["triceps/fibre_stretch_no_contact"][:, -1].astype(float)
    sets = ET.parse(pvd).getroot().find("Collection").findall("DataSet")
    # theta node 5 did not converge without contact at alpha = 1 (conftest): no file for it
    assert [float(s.get("timestep")) for s in sets] == list(np.delete(theta, 5))
    assert "skipped 1 unconverged nodes at theta_deg %g" % theta[5] in p.stdout
    piece = ET.parse(str(tmp_path / sets[-1].get("file"))).getroot().find("UnstructuredGrid/Piece")
    cells = {d.get("Name"): np.array(d.text.split(), float) for d in piece.iter("DataArray") if d.get("Name")}
    np.testing.assert_allclose(cells["fibre_stretch_change_mean"], (a[-1] - b[-1]).mean(axis=1), atol=1e-6)
    np.testing.assert_allclose(cells["fibre_stretch_no_contact_mean"], b[-1].mean(axis=1), rtol=1e-6)


@pytest.mark.parametrize("args,says", [
    (["export-fields", "{paper}", "--muscle", "biceps", "--alpha", "1", "--pvd", "{tmp}/x.pvd"], "no fibre_stretch"),
    (["export-fields", "{fields}", "--muscle", "biceps", "--alpha", "0.55", "--pvd", "{tmp}/x.pvd"], "not a node"),
    (["export-fields", "{fields}", "--muscle", "biceps", "--alpha", "1", "--theta", "10.5", "--pvd", "{tmp}/x.pvd"],
     "theta 10.5 is not a node"),
    (["export-fields", "{fields}", "--muscle", "elbow", "--alpha", "1", "--pvd", "{tmp}/x.pvd"], "is not biceps or triceps"),
    (["export-fields", "{fields}", "--muscle", "biceps", "--alpha", "1", "--pvd", "{tmp}/no/x.pvd"], "does not exist"),
    (["export-table", "{tmp}/missing.h5", "--sto", "{tmp}/out"], "missing.h5"),
])
def test_bad_export_input_is_one_line_and_exit_2(elbow, paper_table, field_table, tmp_path, args, says):
    args = [a.format(paper=paper_table, fields=field_table, tmp=tmp_path) for a in args]
    p = run([elbow, *args], check=False)
    assert p.returncode == 2, p.stderr
    assert p.stderr.count("\n") == 1 and p.stderr.startswith("elbow: error: ") and p.stdout == ""
    assert says in p.stderr
    assert not os.path.exists(tmp_path / "x.pvd")


def test_export_fields_at_a_node_without_data_is_exit_3(elbow, field_table, tmp_path):
    with h5py.File(field_table, "r") as h:
        theta5 = h["grid/theta_deg"][5]  # not converged without contact at alpha = 1 (conftest)
    p = run([elbow, "export-fields", field_table, "--muscle", "biceps", "--alpha", "1", "--theta", "%g" % theta5,
             "--pvd", str(tmp_path / "x.pvd")], check=False)
    assert p.returncode == 3 and p.stderr.count("\n") == 1 and "no converged node" in p.stderr
    assert not os.path.exists(tmp_path / "x.pvd")
