#!/usr/bin/python3
"""The paper's figures (Röhrle et al. 2017, Figs. 4, 6-10, 12) from any elbow force table.

    python3 scripts/figures.py --table T.h5 [--paper CSV] [--out DIR] [--format png|svg|pdf]

Reads the HDF5 table directly (schema: docs/model.md §9) and solves the time series of Fig. 12 with
the `elbow` binary (`elbow solve series --json`), so the numbers are the engine's own. Each
figure is written as figN_<name>.<format> with the data behind it as figN_<name>.csv beside it.
Figures whose data the table lacks (contact forces, fibre-stretch fields) are skipped with one
line on stderr. Exit codes: 0 done, 2 bad input, 3 the series did not converge (docs/figures.md).
Run with Debian's /usr/bin/python3 (python3-matplotlib, python3-h5py, python3-numpy).
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

plt.rcParams.update({"font.size": 7, "axes.titlesize": 7, "axes.labelsize": 7, "legend.fontsize": 5,
                     "xtick.labelsize": 6, "ytick.labelsize": 6, "lines.linewidth": 1.0})

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MUSCLES = ("biceps", "triceps")
SYMBOL = {"biceps": "B", "triceps": "T"}
PAGE_WIDTH_IN = 6.5  # a paper page's text width
DPI = 150
# Height (in) of each figure; the width is always PAGE_WIDTH_IN.
HEIGHT_IN = {"fig4_lever_arms": 2.8, "fig6_forces": 6.0, "fig7_max_force_angle": 2.8,
             "fig8_moments": 2.8, "fig9_contact_share": 2.8, "fig10_fibre_stretch_change": 4.2,
             "fig12_series": 4.5, "effective_lever_arms": 2.8}
PAPER_ALPHA_TOL = 0.005  # the paper's triceps column 0.198 is the column 0.2 (docs/model.md §8 file note)


class InputError(Exception):
    """Bad input: one line on stderr, exit 2."""


class NotConverged(Exception):
    """The engine did not converge: exit 3."""


# ---------------------------------------------------------------- reading

def read_table(path):
    """The table as plain arrays; forces are NaN where the FE solve did not converge."""
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise InputError(f"{path}: cannot open as HDF5 ({e})")
    with f:
        if _text(f.attrs.get("schema")) != "elbow-force-table":
            raise InputError(f"{path}: not an elbow force table (schema attribute)")
        try:
            return _read_groups(f, path)
        except KeyError as e:
            raise InputError(f"{path}: missing {e} (docs/model.md §9)")


def _read_groups(f, path):
    t = {"path": path, "theta_deg": f["grid/theta_deg"][()]}
    for k in ("model_sha256", "created_utc", "generator", "model_config"):
        t[k] = _text(f.attrs.get(k, ""))
    for m in MUSCLES:
        g = f[m]
        ok = g["converged"][()] == 1
        d = {"alpha": g["alpha"][()], "converged": ok, "force_N": np.where(ok, g["force_N"][()], np.nan)}
        if "contact_force_N" in g:
            d["contact_force_N"] = np.where(ok, g["contact_force_N"][()], np.nan)
        if "hinge_moment_Nmm" in g:
            d["hinge_moment_Nmm"] = np.where(ok, g["hinge_moment_Nmm"][()], np.nan)
        if "fibre_stretch" in g and "fibre_stretch_no_contact" in g:
            d["fibre_fields"] = tuple(np.asarray(g[k][()], dtype=np.float64)
                                      for k in ("fibre_stretch", "fibre_stretch_no_contact"))
            d["converged_no_contact"] = g["converged_no_contact"][()] == 1 if "converged_no_contact" in g else ok
        t[m] = d
    la = f["lever_arms"]
    t["lever_arms"] = {"theta_deg": la["theta_deg"][()], "biceps_mm": la["biceps_mm"][()],
                       "triceps_mm": la["triceps_mm"][()],
                       "forearm_length_mm": float(la.attrs.get("forearm_length_mm", 282.5)),
                       "source": _text(la.attrs.get("source", "paper-polynomial"))}
    return t


def _text(v):
    if v is None:
        return ""
    if isinstance(v, bytes):
        return v.decode("utf-8")
    if isinstance(v, np.ndarray):
        return _text(v.item()) if v.size == 1 else str(v)
    return str(v)


def read_paper_csv(path):
    """The paper's force tables (columns muscle, alpha, theta_deg, force_N; magnitudes) as
    {muscle: (theta_deg [n], alpha [m], force_N [n, m])}."""
    rows = {}
    try:
        with open(path, newline="") as f:
            lines = [ln for ln in f if not ln.startswith("#")]
    except OSError as e:
        raise InputError(f"{path}: cannot read ({e.strerror})")
    for r in csv.DictReader(lines):
        try:
            rows.setdefault(r["muscle"], []).append((float(r["alpha"]), float(r["theta_deg"]), abs(float(r["force_N"]))))
        except (KeyError, ValueError, TypeError):
            raise InputError(f"{path}: needs columns muscle, alpha, theta_deg, force_N with numbers")
    out = {}
    for m in MUSCLES:
        if m not in rows:
            raise InputError(f"{path}: no rows for {m}")
        a = np.array(rows[m])
        alpha, theta = np.unique(a[:, 0]), np.unique(a[:, 1])
        force = np.full((theta.size, alpha.size), np.nan)
        force[np.searchsorted(theta, a[:, 1]), np.searchsorted(alpha, a[:, 0])] = a[:, 2]
        if np.isnan(force).any():
            raise InputError(f"{path}: {m} is not a full theta x alpha grid")
        out[m] = (theta, alpha, force)
    return out


def paper_lever_arms_mm(theta_deg):
    """docs/model.md §2, paper eqs. 25-26 (θ in degrees)."""
    th = np.asarray(theta_deg, dtype=float)
    return (-1.482e-3 * th**2 + 0.1776 * th + 35.02, 9.399e-4 * th**2 - 0.1126 * th - 22.21)


# ---------------------------------------------------------------- docs/model.md §8 column errors

def column_errors(theta, alpha, force, paper_theta, paper_alpha, paper_force):
    """docs/model.md §8: e_j = RMS_θ(F_model − F_paper) / max_θ F_paper for each of the paper's
    activation columns α_j, over the paper's angles. The model column is the one within
    PAPER_ALPHA_TOL of α_j, linearly interpolated in θ over its converged nodes; paper angles
    outside them are left out. passive: the α = 0 column; active: the column F(1) − F(0),
    normalised by its own paper maximum. Returns {"columns": {α_j: e_j}, "mean_ge_0.5",
    "passive", "active"} (None where the columns are missing)."""
    def model_column(a):
        k = np.flatnonzero(np.abs(np.asarray(alpha) - a) <= PAPER_ALPHA_TOL)
        if k.size == 0:
            return None
        col = force[:, k[0]]
        ok = np.isfinite(col)
        if ok.sum() < 2:
            return None
        th = np.asarray(theta)[ok]
        inside = (paper_theta >= th[0]) & (paper_theta <= th[-1])
        return np.where(inside, np.interp(paper_theta, th, col[ok]), np.nan)

    def error(model, paper):
        ok = np.isfinite(model)
        return float(np.sqrt(np.mean((model[ok] - paper[ok]) ** 2)) / np.max(paper)) if ok.any() else None

    cols = {}
    for j, a in enumerate(paper_alpha):
        mc = model_column(a)
        cols[float(a)] = None if mc is None else error(mc, paper_force[:, j])
    high = [e for a, e in cols.items() if a >= 0.5 - 1e-12 and e is not None]
    out = {"columns": cols, "mean_ge_0.5": float(np.mean(high)) if high else None,
           "passive": cols.get(float(paper_alpha[0])) if abs(paper_alpha[0]) <= PAPER_ALPHA_TOL else None,
           "active": None}
    m0, m1 = model_column(0.0), model_column(1.0)
    j0, j1 = np.flatnonzero(np.abs(paper_alpha) <= PAPER_ALPHA_TOL), np.flatnonzero(np.abs(paper_alpha - 1) <= PAPER_ALPHA_TOL)
    if m0 is not None and m1 is not None and j0.size and j1.size:
        out["active"] = error(m1 - m0, paper_force[:, j1[0]] - paper_force[:, j0[0]])
    return out


# ---------------------------------------------------------------- figure helpers

def new_figure(name, rows=1, cols=1, **kw):
    fig, axes = plt.subplots(rows, cols, figsize=(PAGE_WIDTH_IN, HEIGHT_IN[name]), dpi=DPI, squeeze=False, **kw)
    return fig, axes


def footer(fig, table):
    fig.tight_layout(rect=(0, 0.035, 1, 1))
    sha = table["model_sha256"][:16] or "none"
    fig.text(0.01, 0.005, f"table {os.path.basename(table['path'])} - model_sha256 {sha} - created "
             f"{table['created_utc'] or 'unknown'}", fontsize=6, color="0.35", ha="left", va="bottom")


def alpha_colours(alpha):
    return plt.cm.viridis(np.asarray(alpha) / max(1.0, float(np.max(alpha))))


def write_atomic(path, write):
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".tmp-" + os.path.basename(path))
    os.close(fd)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 is for the temporary name only
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def savefig(fig, path, fmt):
    fig.savefig(path, format=fmt, dpi=DPI)
    if fmt == "png":  # a 256-colour palette: a third of the size, same pixels to the eye
        from PIL import Image
        with Image.open(path) as im:
            q = im.convert("RGB").quantize(256, method=Image.Quantize.MEDIANCUT)
        q.save(path, format="png", optimize=True)


def save(fig, name, header, rows, out, fmt):
    """The figure and its data (CSV) beside it, each written atomically."""
    write_atomic(os.path.join(out, f"{name}.{fmt}"), lambda p: savefig(fig, p, fmt))
    plt.close(fig)

    def write_csv(p):
        with open(p, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(header)
            w.writerows(rows)
    write_atomic(os.path.join(out, f"{name}.csv"), write_csv)
    return os.path.join(out, f"{name}.{fmt}")


def fmt_pct(e):
    return "n/a" if e is None else f"{100 * e:.1f} %"


# ---------------------------------------------------------------- the figures

def fig4_lever_arms(table, model_lever_arms, out, fmt):
    la = table["lever_arms"]
    pb, pt = paper_lever_arms_mm(la["theta_deg"])
    fig, ax = new_figure("fig4_lever_arms", 1, 2)
    for k, (m, pol) in enumerate((("biceps", pb), ("triceps", pt))):
        a = ax[0, k]
        a.plot(la["theta_deg"], la[f"{m}_mm"], color="C0", label=f"table ({la['source']})")
        if model_lever_arms is not None:
            a.plot(model_lever_arms["theta_deg"], model_lever_arms[m], "o", ms=2.5, color="C3",
                   label="model, tendon excursion")
        a.plot(la["theta_deg"], pol, "--", color="k", lw=1, label="paper eq. 25/26")
        a.set(xlabel="elbow angle θ (deg)", ylabel=f"l_{SYMBOL[m]} (mm)", title=m)
        a.legend()
    footer(fig, table)
    rows = [[th, b, t, p, q] for th, b, t, p, q in zip(la["theta_deg"], la["biceps_mm"], la["triceps_mm"], pb, pt)]
    if model_lever_arms is not None:
        rows += [[th, "", "", "", "", b, t] for th, b, t in
                 zip(model_lever_arms["theta_deg"], model_lever_arms["biceps"], model_lever_arms["triceps"])]
    return save(fig, "fig4_lever_arms", ["theta_deg", "table_biceps_mm", "table_triceps_mm", "paper_biceps_mm",
                                         "paper_triceps_mm", "model_biceps_mm", "model_triceps_mm"], rows, out, fmt)


def fig6_forces(table, paper, out, fmt):
    fig, ax = new_figure("fig6_forces", 2, 2, gridspec_kw={"height_ratios": [1.5, 1]})
    th = table["theta_deg"]
    rows = []
    for k, m in enumerate(MUSCLES):
        d = table[m]
        err = column_errors(th, d["alpha"], d["force_N"], *paper[m]) if paper else None
        a = ax[0, k]
        for j, (al, c) in enumerate(zip(d["alpha"], alpha_colours(d["alpha"]))):
            e = _nearest_error(err, al)
            a.plot(th, d["force_N"][:, j], color=c, lw=1, label=f"α={al:g}" + (f", e={fmt_pct(e)}" if err else ""))
        if paper:
            pth, pal, pf = paper[m]
            for j, (al, c) in enumerate(zip(pal, alpha_colours(pal))):
                a.plot(pth, pf[:, j], "--", color=c, lw=0.8)
            a.set_title(f"{m}; docs/model.md §8 errors: passive {fmt_pct(err['passive'])}, active "
                        f"{fmt_pct(err['active'])},\nmean over α ≥ 0.5 {fmt_pct(err['mean_ge_0.5'])}")
        else:
            a.set_title(m)
        a.set(xlabel="elbow angle θ (deg)", ylabel=f"{SYMBOL[m]}(θ, α) (N)")
        a.legend(ncol=2, title="dashed: paper, e: column error" if paper else None, title_fontsize=5,
                 framealpha=0.6)
        h = ax[1, k].pcolormesh(th, d["alpha"], d["force_N"].T, shading="nearest", cmap="magma")
        ax[1, k].set(xlabel="elbow angle θ (deg)", ylabel="activation α (-)")
        fig.colorbar(h, ax=ax[1, k], label=f"{SYMBOL[m]} (N)")
        for i, t in enumerate(th):
            for j, al in enumerate(d["alpha"]):
                rows.append([m, al, t, d["force_N"][i, j], _nearest_error(err, al) if err else ""])
    footer(fig, table)
    return save(fig, "fig6_forces", ["muscle", "alpha", "theta_deg", "force_N", "column_error"], rows, out, fmt)


def _nearest_error(err, al):
    if not err:
        return None
    for a, e in err["columns"].items():
        if abs(a - al) <= PAPER_ALPHA_TOL:
            return e
    return None


def max_force_angle(theta, force):
    """Per α column: the θ node of the largest converged force (NaN if none converged)."""
    out = np.full(force.shape[1], np.nan)
    for j in range(force.shape[1]):
        if np.isfinite(force[:, j]).any():
            out[j] = theta[np.nanargmax(force[:, j])]
    return out


def fig7_max_force_angle(table, paper, out, fmt):
    fig, ax = new_figure("fig7_max_force_angle")
    a = ax[0, 0]
    rows = []
    for m, c in zip(MUSCLES, ("C0", "C3")):
        d = table[m]
        best = max_force_angle(table["theta_deg"], d["force_N"])
        a.plot(d["alpha"], best, "o-", color=c, ms=3, label=m)
        rows += [[m, "table", al, b] for al, b in zip(d["alpha"], best)]
        if paper:
            pth, pal, pf = paper[m]
            pb = max_force_angle(pth, pf)
            a.plot(pal, pb, "--", color=c, lw=1, label=f"{m}, paper")
            rows += [[m, "paper", al, b] for al, b in zip(pal, pb)]
    a.set(xlabel="activation α (-)", ylabel="θ of maximal force (deg)")
    a.legend()
    footer(fig, table)
    return save(fig, "fig7_max_force_angle", ["muscle", "source", "alpha", "theta_max_deg"], rows, out, fmt)


def muscle_moments_Nm(table, m):
    """B·l_B or T·l_T (N·m) on the table's grid, the lever arms interpolated from /lever_arms."""
    la = table["lever_arms"]
    lever = np.interp(table["theta_deg"], la["theta_deg"], la[f"{m}_mm"])
    return table[m]["force_N"] * lever[:, None] / 1000.0


def fig8_moments(table, out, fmt):
    fig, ax = new_figure("fig8_moments", 1, 2)
    rows = []
    for k, m in enumerate(MUSCLES):
        plot_alpha_curves(ax[0, k], table, m, muscle_moments_Nm(table, m), rows)
        ax[0, k].set(xlabel="elbow angle θ (deg)", ylabel=f"{SYMBOL[m]}·l_{SYMBOL[m]} (N·m)", title=m)
        ax[0, k].legend(ncol=2)
    footer(fig, table)
    return save(fig, "fig8_moments", ["muscle", "alpha", "theta_deg", "moment_Nm"], rows, out, fmt)


def per_muscle_force(d, key, scale=1.0):
    """scale · d[key] / force_N per node; undefined (NaN) where the force is below 1 N."""
    f = d["force_N"]
    return np.where(f >= 1.0, scale * d[key] / np.where(f >= 1.0, f, 1.0), np.nan)


def plot_alpha_curves(ax, table, m, values, rows):
    """One curve over θ per α column of muscle m, each also appended to rows as CSV lines."""
    d = table[m]
    for j, (al, c) in enumerate(zip(d["alpha"], alpha_colours(d["alpha"]))):
        ax.plot(table["theta_deg"], values[:, j], color=c, lw=1, label=f"α={al:g}")
        rows += [[m, al, t, v] for t, v in zip(table["theta_deg"], values[:, j])]


def contact_share_percent(d):
    """Contact force as a share of muscle force (%); undefined (NaN) where the force is below 1 N."""
    return per_muscle_force(d, "contact_force_N", 100.0)


def fig9_contact_share(table, out, fmt):
    if any("contact_force_N" not in table[m] for m in MUSCLES):
        return skip("fig9_contact_share", "the table has no contact_force_N")
    fig, ax = new_figure("fig9_contact_share", 1, 2)
    rows = []
    for k, m in enumerate(MUSCLES):
        plot_alpha_curves(ax[0, k], table, m, contact_share_percent(table[m]), rows)
        ax[0, k].set(xlabel="elbow angle θ (deg)", ylabel="contact / muscle force (%)", title=m)
        ax[0, k].legend(ncol=2)
    footer(fig, table)
    return save(fig, "fig9_contact_share", ["muscle", "alpha", "theta_deg", "contact_share_percent"], rows, out, fmt)


def effective_lever_arm_mm(d):
    """The continuum moment's arm M/F (mm, docs/equilibrium.md); NaN where the force is below 1 N."""
    return per_muscle_force(d, "hinge_moment_Nmm")


def effective_lever_arms(table, out, fmt):
    """M/F from the stored hinge moments per α, beside the table's lever arms (dashed)."""
    if any("hinge_moment_Nmm" not in table[m] for m in MUSCLES):
        return skip("effective_lever_arms", "the table has no hinge_moment_Nmm")
    fig, ax = new_figure("effective_lever_arms", 1, 2)
    la = table["lever_arms"]
    rows = []
    for k, m in enumerate(MUSCLES):
        plot_alpha_curves(ax[0, k], table, m, effective_lever_arm_mm(table[m]), rows)
        ax[0, k].plot(la["theta_deg"], la[f"{m}_mm"], "k--", lw=1.2, label=f"table ({la['source']})")
        ax[0, k].set(xlabel="elbow angle θ (deg)", ylabel="M / F (mm)", title=m)
        ax[0, k].legend(ncol=2)
    footer(fig, table)
    return save(fig, "effective_lever_arms", ["muscle", "alpha", "theta_deg", "effective_lever_arm_mm"], rows, out,
                fmt)


def fig10_states(table, m):
    """The paper's Fig. 10 states of one muscle: fully extended and fully flexed (the first and
    last θ node), α = 0 and α = 1 (the first and last α node), as (label, i, j)."""
    n_th, n_al = table["theta_deg"].size, table[m]["alpha"].size
    return [("extended", 0, 0), ("extended", 0, n_al - 1), ("flexed", n_th - 1, 0), ("flexed", n_th - 1, n_al - 1)]


def stretch_change_percent(table, m, i, j):
    """100 (λ − λ_no-contact) / λ_no-contact at every Gauss point of node (i, j), or None
    where either solve did not converge."""
    d = table[m]
    if not (d["converged"][i, j] and d["converged_no_contact"][i, j]):
        return None
    with_c, without = d["fibre_fields"]
    return (100.0 * (with_c[i, j] - without[i, j]) / without[i, j]).ravel()


def fig10_fibre_stretch_change(table, elbow, out, fmt):
    if any("fibre_fields" not in table[m] for m in MUSCLES):
        return skip("fig10_fibre_stretch_change", "the table has no fibre_stretch / fibre_stretch_no_contact fields")
    fig, ax = new_figure("fig10_fibre_stretch_change", 2, 4)  # own x range per state: they differ tenfold
    rows = []
    for r, m in enumerate(MUSCLES):
        for c, (label, i, j) in enumerate(fig10_states(table, m)):
            th, al = table["theta_deg"][i], table[m]["alpha"][j]
            a = ax[r, c]
            a.set_title(f"{m}, θ={th:g}°, α={al:g}", fontsize=6)
            v = stretch_change_percent(table, m, i, j)
            if v is None:
                a.text(0.5, 0.5, "not converged", ha="center", transform=a.transAxes, fontsize=6)
                continue
            counts, edges = np.histogram(v, bins=30)
            a.stairs(counts, edges, fill=True, color="C0")
            a.tick_params(labelsize=6)
            rows += [[m, label, th, al, lo, hi, n] for lo, hi, n in zip(edges[:-1], edges[1:], counts)]
            export_fields_state(elbow, table["path"], m, th, al, os.path.join(out, f"fig10_{m}_{label}_a{al:g}.pvd"))
        ax[r, 0].set_ylabel("Gauss points")
    for a in ax[1]:
        a.set_xlabel("Δλ by contact (% of λ without)", fontsize=6)
    footer(fig, table)
    return save(fig, "fig10_fibre_stretch_change", ["muscle", "state", "theta_deg", "alpha", "bin_lo_percent",
                                                     "bin_hi_percent", "count"], rows, out, fmt)


def export_fields_state(elbow, table_path, m, theta, alpha, pvd):
    """The state's fields as VTU (cell field fibre_stretch_change_percent_mean) for ParaView."""
    run_elbow(elbow, ["export-fields", table_path, "--muscle", m, "--alpha", repr(float(alpha)),
                      "--theta", repr(float(theta)), "--pvd", pvd])


def solve_series(elbow, table_path, series_csv):
    """`elbow solve series --json` on the table only (no live FE): one answer per step."""
    out = run_elbow(elbow, ["solve", "series", "--table", table_path, "--input", series_csv, "--json",
                            "--no-live-fallback"])
    return [json.loads(line) for line in out.splitlines() if line.strip()]


def fig12_series(table, elbow, series_csv, out, fmt):
    answers = solve_series(elbow, table["path"], series_csv)
    t = [a["t"] for a in answers]
    fig, ax = new_figure("fig12_series", 3, 1, sharex=True)
    ax[0, 0].plot(t, [a["theta_deg"] for a in answers], "o-", ms=3)
    ax[0, 0].set_ylabel("θ (deg)")
    ax[1, 0].plot(t, [a["alpha_b"] for a in answers], "o-", ms=3, label="α_B")
    ax[1, 0].plot(t, [a["alpha_t"] for a in answers], "s-", ms=3, label="α_T")
    ax[1, 0].set_ylabel("activation (-)")
    ax[1, 0].legend()
    ax[2, 0].plot(t, [a["force_N"] for a in answers], "o-", ms=3, color="C2")
    ax[2, 0].set(xlabel="step t", ylabel="F (N)")
    footer(fig, table)
    keys = ["t", "alpha_b", "alpha_t", "force_N", "theta_deg", "iterations", "biceps_force_N", "triceps_force_N"]
    return save(fig, "fig12_series", keys, [[a[k] for k in keys] for a in answers], out, fmt)


# ---------------------------------------------------------------- running elbow

def run_elbow(elbow, args):
    try:
        p = subprocess.run([elbow] + args, capture_output=True, text=True, timeout=600)
    except OSError as e:
        raise InputError(f"cannot run elbow binary {elbow} ({e.strerror}); give --elbow")
    if p.returncode == 3:
        raise NotConverged(f"elbow {args[0]}: {p.stderr.strip()}")
    if p.returncode != 0:
        raise InputError(f"elbow {' '.join(args[:2])}: {p.stderr.strip() or 'exit ' + str(p.returncode)}")
    return p.stdout


def model_lever_arms(elbow, table):
    """The model's own tendon-excursion lever arms (`elbow lever-arms`) from the table's
    model_config, or None when the table carries no model (an imported table)."""
    if "[biceps" not in table["model_config"]:
        return None
    with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as f:
        f.write(table["model_config"])
    try:
        rows = json.loads(run_elbow(elbow, ["lever-arms", "--model", f.name, "--json"]))["rows"]
    finally:
        os.unlink(f.name)
    return {"theta_deg": np.array([r["theta_deg"] for r in rows]), "biceps": np.array([r["biceps_mm"] for r in rows]),
            "triceps": np.array([r["triceps_mm"] for r in rows])}


def skip(name, why):
    print(f"figures: skipped {name}: {why}", file=sys.stderr)
    return None


def default_elbow():
    return os.environ.get("ELBOW_BIN", os.path.join(REPO, "build", "apps", "elbow"))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--table", required=True, help="force table (HDF5, docs/model.md §9)")
    p.add_argument("--paper", help="the paper's force tables (CSV) to overlay, e.g. tests/data/paper_force_tables.csv")
    p.add_argument("--out", default="figures", help="output directory (created if missing)")
    p.add_argument("--format", default="png", choices=("png", "svg", "pdf"))
    p.add_argument("--series", default=os.path.join(REPO, "data", "table5_series.csv"),
                   help="time series CSV (t, alpha_b, alpha_t, force_N) for Fig. 12")
    p.add_argument("--elbow", default=default_elbow(), help="the elbow binary (default: $ELBOW_BIN or build/apps/elbow)")
    a = p.parse_args(argv)
    try:
        table = read_table(a.table)
        paper = read_paper_csv(a.paper) if a.paper else None
        os.makedirs(a.out, exist_ok=True)
        made = [fig4_lever_arms(table, model_lever_arms(a.elbow, table), a.out, a.format),
                fig6_forces(table, paper, a.out, a.format),
                fig7_max_force_angle(table, paper, a.out, a.format),
                fig8_moments(table, a.out, a.format),
                fig9_contact_share(table, a.out, a.format),
                effective_lever_arms(table, a.out, a.format),
                fig10_fibre_stretch_change(table, a.elbow, a.out, a.format),
                fig12_series(table, a.elbow, a.series, a.out, a.format)]
    except InputError as e:
        print(f"figures: error: {e}", file=sys.stderr)
        return 2
    except NotConverged as e:
        print(f"figures: not converged: {e}", file=sys.stderr)
        return 3
    for f in made:
        if f:
            print(f"wrote {f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
