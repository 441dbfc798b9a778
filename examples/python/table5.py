"""The paper's Table 5 from Python: a time series of activations at F = 44 N, solved by the
secant method from 60 deg, and the moment M(theta) of each step plotted into a PNG.

    build/apps/elbow import-table --csv tests/data/paper_force_tables.csv --out /tmp/paper.h5
    PYTHONPATH=build/python /usr/bin/python3 examples/python/table5.py --table /tmp/paper.h5

Without --table it runs on the shipped table (data/elbow_table.h5, the project's own model),
whose equilibria differ from the paper's by that model's error.
"""

import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")  # a file, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import elbow  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
SERIES_CSV = os.path.join(HERE, "..", "..", "data", "table5_series.csv")
PAPER_THETA_DEG = [57.469, 38.273, 50.097]  # the paper's Table 5, final iterates
PAPER_ITERATIONS = [4, 6, 7]


def moment_curve(engine, theta_deg, alpha_b, alpha_t, force_N):
    """M(theta) by docs/model.md §1: M = B l_B + T l_T + F l_F = l_F (F - F*), F* the force in
    equilibrium at theta (Engine.state, paper eq. 35)."""
    states = [engine.state(th, alpha_b, alpha_t) for th in theta_deg]
    return np.array([s.lever_arms_mm["force"] * (force_N - s.force_N) for s in states])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--table", help="force table (HDF5); default: the shipped table")
    parser.add_argument("--out", default="table5_moment.png", help="PNG to write")
    args = parser.parse_args()

    table = elbow.Table.open(args.table) if args.table else elbow.Table.default()
    engine = elbow.Engine(table)
    with open(SERIES_CSV) as f:
        rows = [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
    steps = engine.series(rows, method="secant", history=True)

    print(f"{'t':>3} {'alpha_B':>8} {'alpha_T':>8} {'F_N':>6} {'theta_deg':>10} {'iter':>5} "
          f"{'paper_theta':>12} {'paper_iter':>10}")
    for step, paper_theta, paper_it in zip(steps, PAPER_THETA_DEG, PAPER_ITERATIONS):
        print(f"{step.t:3.0f} {step.alpha_b:8.4f} {step.alpha_t:8.4f} {step.force_N:6.1f} {step.theta_deg:10.3f} "
              f"{step.iterations:5d} {paper_theta:12.3f} {paper_it:10d}")

    theta = np.linspace(table.theta_deg[0], table.theta_deg[-1], 141)
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for step in steps:
        M = moment_curve(engine, theta, step.alpha_b, step.alpha_t, step.force_N)
        line, = ax.plot(theta, M / 1e3, label=f"t = {step.t:g}: alpha_B = {step.alpha_b:g}, alpha_T = {step.alpha_t:g}")
        ax.plot([step.theta_deg], [0.0], "o", color=line.get_color())
    ax.axhline(0.0, color="0.5", linewidth=0.8)
    ax.set_xlabel("elbow angle theta (deg)")
    ax.set_ylabel("moment M (N m), flexion positive")
    ax.set_title(f"Table 5, F = {steps[0].force_N:g} N: M(theta) and the equilibria")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
