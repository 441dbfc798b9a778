#!/usr/bin/env bash
# The tabulation speed figure of docs/performance.md: seconds per node of the 132-node triceps
# segment with contact on one thread, over the time of a dense 1000 x 1000 LU on one thread
# measured in the same run (the mean of its medians before and after the tabulation), so that
# the machine's speed cancels. Wall and CPU time are both reported: on a
# shared machine the CPU ratio is the steadier one. Not a test; nothing in CI runs it.
# Usage: scripts/bench_tabulate.sh [elbow binary] [extra tabulate args]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
elbow="${1:-$root/build/apps/elbow}"
shift || true
export OPENBLAS_NUM_THREADS=1
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
unit() { /usr/bin/python3 "$root/tests/bench/dense_lu_unit.py"; }
echo "load: $(uptime | sed 's/.*load average/load average/')"
read -r lu_wall_1 lu_cpu_1 < <(unit)
/usr/bin/time -f "%e %U %S" -o "$work/time" "$elbow" tabulate --muscles triceps --theta 100:111:1 --alpha 0:1:0.1 \
  --threads 1 --quiet --out "$work/table.h5" "$@"
read -r lu_wall_2 lu_cpu_2 < <(unit)
read -r wall user sys < "$work/time"
echo "load: $(uptime | sed 's/.*load average/load average/')"
awk -v w="$wall" -v u="$user" -v s="$sys" -v lw1="$lu_wall_1" -v lw2="$lu_wall_2" -v lc1="$lu_cpu_1" -v lc2="$lu_cpu_2" 'BEGIN {
  n = 132; lw = (lw1 + lw2) / 2; lc = (lc1 + lc2) / 2
  printf "dense LU unit: wall %.4f s (%.4f, %.4f), cpu %.4f s (%.4f, %.4f)\n", lw, lw1, lw2, lc, lc1, lc2
  printf "tabulation: %d nodes, wall %.2f s = %.4f s/node, cpu %.2f s = %.4f s/node\n", n, w, w / n, u + s, (u + s) / n
  printf "ratio (s per node / dense LU unit): wall %.2f, cpu %.2f\n", w / n / lw, (u + s) / n / lc
}'
if [ -n "${ELBOW_BENCH_KEEP:-}" ]; then cp "$work/table.h5" "$ELBOW_BENCH_KEEP"; fi
