"""scripts/figures.py on small tables the tests make: every figure is a valid file of the
documented size, and the CSV beside it holds the table's data."""
import csv
import math
import os
import struct
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

from conftest import PAPER_CSV, SOURCE, TABLE5_CSV, run

SCRIPT = os.path.join(SOURCE, "scripts", "figures.py")
PYTHON = "/usr/bin/python3"
# docs/figures.md: 6.5 in wide at 150 dpi; heights in inches.
HEIGHTS_IN = {"fig4_lever_arms": 2.8, "fig6_forces": 6.0, "fig7_max_force_angle": 2.8, "fig8_moments": 2.8,
              "fig9_contact_share": 2.8, "fig10_fibre_stretch_change": 4.2, "fig12_series": 4.5,
              "effective_lever_arms": 2.8}


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    assert head[12:16] == b"IHDR"
    return struct.unpack(">II", head[16:24])


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def load(path):
    with h5py.File(path, "r") as f:
        t = {"theta": f["grid/theta_deg"][()], "la_theta": f["lever_arms/theta_deg"][()]}
        for m in ("biceps", "triceps"):
            t[m] = {k: f[m][k][()] for k in f[m].keys()}
            t[m + "_lever"] = f["lever_arms"][m + "_mm"][()]
    return t


@pytest.fixture(scope="module")
def png_out(elbow, field_table, tmp_path_factory):
    out = str(tmp_path_factory.mktemp("png"))
    p = run([PYTHON, SCRIPT, "--table", field_table, "--paper", PAPER_CSV, "--out", out, "--format", "png",
             "--elbow", elbow, "--series", TABLE5_CSV])
    assert "skipped" not in p.stderr
    return out


def test_every_figure_is_a_png_of_the_documented_size(png_out):
    for name, h in HEIGHTS_IN.items():
        w_px, h_px = png_size(os.path.join(png_out, name + ".png"))
        assert (w_px, h_px) == (round(6.5 * 150), round(h * 150)), name
        assert os.path.getsize(os.path.join(png_out, name + ".csv")) > 0


def test_svg_and_pdf_output_have_the_page_width(elbow, paper_table, tmp_path):
    run([PYTHON, SCRIPT, "--table", paper_table, "--out", str(tmp_path), "--format", "svg", "--elbow", elbow])
    root = ET.parse(tmp_path / "fig6_forces.svg").getroot()
    assert root.tag == "{http://www.w3.org/2000/svg}svg"
    assert root.get("width") == "468pt" and root.get("height") == "432pt"  # 6.5 x 6.0 in at 72 pt/in
    run([PYTHON, SCRIPT, "--table", paper_table, "--out", str(tmp_path), "--format", "pdf", "--elbow", elbow])
    pdf = (tmp_path / "fig8_moments.pdf").read_bytes()
    assert pdf.startswith(b"%PDF-") and b"/MediaBox [ 0 0 468 201.6 ]" in pdf  # 6.5 x 2.8 in


def test_fig6_data_is_the_table_and_errors_follow_model_md(png_out, field_table):
    t = load(field_table)
    rows = read_csv(os.path.join(png_out, "fig6_forces.csv"))
    assert len(rows) == sum(t["theta"].size * t[m]["alpha"].size for m in ("biceps", "triceps"))
    for r in rows[::37]:
        m = t[r["muscle"]]
        i = int(np.flatnonzero(t["theta"] == float(r["theta_deg"]))[0])
        j = int(np.flatnonzero(m["alpha"] == float(r["alpha"]))[0])
        assert float(r["force_N"]) == pytest.approx(m["force_N"][i, j], rel=1e-12)
        # the table is the paper's own: every column error is zero
        assert float(r["column_error"]) == pytest.approx(0.0, abs=1e-12)


def test_fig7_is_the_argmax_per_column(png_out, field_table):
    t = load(field_table)
    for r in read_csv(os.path.join(png_out, "fig7_max_force_angle.csv")):
        if r["source"] != "table":
            continue
        m = t[r["muscle"]]
        j = int(np.flatnonzero(m["alpha"] == float(r["alpha"]))[0])
        assert float(r["theta_max_deg"]) == t["theta"][np.argmax(m["force_N"][:, j])]


def test_fig8_moments_are_force_times_lever_arm(png_out, field_table):
    t = load(field_table)
    for r in read_csv(os.path.join(png_out, "fig8_moments.csv"))[::53]:
        m = r["muscle"]
        th = float(r["theta_deg"])
        i = int(np.flatnonzero(t["theta"] == th)[0])
        j = int(np.flatnonzero(t[m]["alpha"] == float(r["alpha"]))[0])
        lever = np.interp(th, t["la_theta"], t[m + "_lever"])
        assert float(r["moment_Nm"]) == pytest.approx(t[m]["force_N"][i, j] * lever / 1000, rel=1e-12)


def node_of(t, r):
    """The table's muscle, θ and α indices, and force at one CSV row of a figure."""
    m = t[r["muscle"]]
    i = int(np.flatnonzero(t["theta"] == float(r["theta_deg"]))[0])
    j = int(np.flatnonzero(m["alpha"] == float(r["alpha"]))[0])
    return m, i, j, m["force_N"][i, j]


def test_effective_lever_arm_is_hinge_moment_over_force(png_out, field_table):
    t = load(field_table)
    rows = read_csv(os.path.join(png_out, "effective_lever_arms.csv"))
    assert len(rows) == 2 * len(t["theta"]) * len(t["biceps"]["alpha"])
    for r in rows[::37]:
        m, i, j, f = node_of(t, r)
        if f < 1.0:
            assert r["effective_lever_arm_mm"] == "nan"
        else:
            assert float(r["effective_lever_arm_mm"]) == pytest.approx(m["hinge_moment_Nmm"][i, j] / f, rel=1e-12)


def test_fig9_share_is_contact_over_muscle_force(png_out, field_table):
    t = load(field_table)
    for r in read_csv(os.path.join(png_out, "fig9_contact_share.csv"))[::41]:
        m, i, j, f = node_of(t, r)
        if f < 1.0:
            assert r["contact_share_percent"] == "nan"
        else:
            assert float(r["contact_share_percent"]) == pytest.approx(100 * m["contact_force_N"][i, j] / f, rel=1e-12)


def test_fig10_histograms_count_every_gauss_point_of_the_four_states(png_out, field_table):
    t = load(field_table)
    rows = read_csv(os.path.join(png_out, "fig10_fibre_stretch_change.csv"))
    for m in ("biceps", "triceps"):
        d = t[m]
        n_th, n_al = t["theta"].size, d["alpha"].size
        for i, j, state in ((0, 0, "extended"), (0, n_al - 1, "extended"), (n_th - 1, 0, "flexed"),
                            (n_th - 1, n_al - 1, "flexed")):
            mine = [r for r in rows if r["muscle"] == m and r["state"] == state and float(r["alpha"]) == d["alpha"][j]]
            edges = [float(r["bin_lo_percent"]) for r in mine] + [float(mine[-1]["bin_hi_percent"])]
            a, b = d["fibre_stretch"][i, j].astype(float), d["fibre_stretch_no_contact"][i, j].astype(float)
            expected, _ = np.histogram(100 * (a - b) / b, bins=np.array(edges))
            assert [int(r["count"]) for r in mine] == list(expected)
            assert sum(expected) == a.size


def vtu_cells(path):
    piece = ET.parse(path).getroot().find("UnstructuredGrid/Piece")
    arrays = {a.get("Name"): np.array(a.text.split(), dtype=float) for a in piece.iter("DataArray") if a.get("Name")}
    return int(piece.get("NumberOfCells")), int(piece.get("NumberOfPoints")), arrays


def test_fig10_vtu_carries_the_contact_change_per_cell(png_out, field_table):
    t = load(field_table)
    d = t["triceps"]
    j = d["alpha"].size - 1
    pvd = ET.parse(os.path.join(png_out, f"fig10_triceps_flexed_a{d['alpha'][j]:g}.pvd")).getroot()
    (ds,) = pvd.find("Collection").findall("DataSet")
    assert float(ds.get("timestep")) == t["theta"][-1]
    n_cells, n_points, arrays = vtu_cells(os.path.join(png_out, ds.get("file")))
    a, b = d["fibre_stretch"][-1, j].astype(float), d["fibre_stretch_no_contact"][-1, j].astype(float)
    assert n_cells == a.shape[0]
    assert arrays["connectivity"].size == 27 * n_cells and arrays["connectivity"].max() == n_points - 1
    assert np.all(arrays["types"] == 29)
    np.testing.assert_allclose(arrays["fibre_stretch_change_percent_mean"], (100 * (a - b) / b).mean(axis=1), rtol=1e-5)
    np.testing.assert_allclose(arrays["fibre_stretch_mean"], a.mean(axis=1), rtol=1e-6)


def test_fig12_series_is_the_papers_table5(png_out):
    rows = read_csv(os.path.join(png_out, "fig12_series.csv"))
    # docs/model.md §8, Table 5 on the paper's own tables; 0.02 deg is what interpolating them gives
    # (tests/equilibrium/test_engine_paper.cpp, Table5SeriesAngles).
    assert [float(r["theta_deg"]) for r in rows] == pytest.approx([57.469, 38.273, 50.097], abs=0.02)
    for r in rows:  # moment balance with the paper polynomials (the imported table's lever arms)
        th = float(r["theta_deg"])
        l_b = -1.482e-3 * th**2 + 0.1776 * th + 35.02
        l_t = 9.399e-4 * th**2 - 0.1126 * th - 22.21
        m = float(r["biceps_force_N"]) * l_b + float(r["triceps_force_N"]) * l_t \
            - float(r["force_N"]) * 282.5 * math.sin(math.radians(th))
        assert abs(m) < 1e-2


def test_table_without_contact_or_fields_skips_those_figures(elbow, paper_table, tmp_path):
    p = run([PYTHON, SCRIPT, "--table", paper_table, "--out", str(tmp_path), "--elbow", elbow])
    assert "skipped fig9_contact_share" in p.stderr and "skipped fig10_fibre_stretch_change" in p.stderr
    assert "skipped effective_lever_arms" in p.stderr
    assert (tmp_path / "fig6_forces.png").exists() and not (tmp_path / "fig9_contact_share.png").exists()


@pytest.mark.parametrize("args", [["--table", "/nonexistent/t.h5"], ["--table", PAPER_CSV]])
def test_bad_table_is_one_line_and_exit_2(elbow, tmp_path, args):
    p = run([PYTHON, SCRIPT, *args, "--out", str(tmp_path), "--elbow", elbow], check=False)
    assert p.returncode == 2
    assert p.stderr.count("\n") == 1 and p.stderr.startswith("figures: error: ")


def test_fig4_data_is_the_tables_lever_arms_beside_the_polynomials(png_out, field_table):
    t = load(field_table)
    rows = read_csv(os.path.join(png_out, "fig4_lever_arms.csv"))
    table_rows = [r for r in rows if r["table_biceps_mm"]]
    assert [float(r["theta_deg"]) for r in table_rows] == list(t["la_theta"])
    for r in table_rows[::17]:
        th = float(r["theta_deg"])
        assert float(r["paper_biceps_mm"]) == pytest.approx(-1.482e-3 * th**2 + 0.1776 * th + 35.02, rel=1e-12)
        assert float(r["paper_triceps_mm"]) == pytest.approx(9.399e-4 * th**2 - 0.1126 * th - 22.21, rel=1e-12)
        i = int(np.flatnonzero(t["la_theta"] == th)[0])
        assert float(r["table_triceps_mm"]) == pytest.approx(t["triceps_lever"][i], rel=1e-12)
    model_rows = [r for r in rows if r["model_biceps_mm"]]  # the table has a model: its own lever arms too
    assert model_rows and all(float(r["model_biceps_mm"]) > 0 > float(r["model_triceps_mm"]) for r in model_rows)
