#!/usr/bin/env bash
# Sets up, builds and runs the main job on the embedded default. The README's first command.
# On the shipped default table (data/elbow_table.h5, made by `elbow tabulate` from
# data/upper_limb.toml):
#  1. the paper's reference state (theta = 70 deg, alpha_B = 0.8858, alpha_T = 0.29 -> F),
#  2. the paper's Table 5 time series (F = 44 N, alpha_T = 0.29, alpha_B = 0.8858 -> 0.32 -> 0.65),
#  3. `elbow compare`: every paper scenario on the table and on live FE, beside the paper.
# Then the same reference state and Table 5 on the paper's own force tables, for scale.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
elbow="$root/build/apps/elbow"
echo
echo "== Reference state on the default table (paper: B = 451.9 N, T = 483.3 N, F = 22.0 N):"
"$elbow" solve state --theta 70 --alpha-b 0.8858 --alpha-t 0.29
echo
echo "== Table 5 time series on the default table, paper's secant scheme (paper: 57.469, 38.273, 50.097 deg):"
"$elbow" solve series --method secant --theta0 60 --input "$root/data/table5_series.csv"
echo
echo "== The paper's scenarios on the default table and on live FE (elbow compare):"
"$elbow" compare
echo
echo "== For scale, the same on the paper's own force tables (tests/data/paper_force_tables.csv):"
table="$root/build/paper_force_table.h5"
"$elbow" import-table --csv "$root/tests/data/paper_force_tables.csv" --out "$table" >/dev/null
"$elbow" solve state --table "$table" --theta 70 --alpha-b 0.8858 --alpha-t 0.29
"$elbow" solve series --table "$table" --method secant --theta0 60 --input "$root/data/table5_series.csv"
