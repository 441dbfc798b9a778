#!/usr/bin/env bash
# Sets up, builds and runs the main job on the embedded default. The README's first command.
#  1. `elbow demo`: the paper's Fig. 1 stress curves from the 3D law and one FE block solve.
#  2. The paper's Table 5 time series (F = 44 N, α_T = 0.29, α_B = 0.8858 → 0.32 → 0.65)
#     and its reference state, solved on the paper's own force tables (tests/data).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
elbow="$root/build/apps/elbow"
"$elbow" demo
table="$root/build/paper_force_table.h5"
echo
"$elbow" import-table --csv "$root/tests/data/paper_force_tables.csv" --out "$table"
echo
echo "Reference state (paper §3.3: theta = 70 deg, alpha_B = 0.8858, alpha_T = 0.29; paper: F = 22.0 N):"
"$elbow" solve state --table "$table" --theta 70 --alpha-b 0.8858 --alpha-t 0.29
echo
echo "Table 5 time series by the paper's secant scheme (paper: 57.469, 38.273, 50.097 deg after 4, 6, 7 iterations):"
"$elbow" solve series --table "$table" --method secant --theta0 60 --input "$root/data/table5_series.csv"
