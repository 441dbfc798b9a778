#!/usr/bin/env bash
# Mesh-convergence study (issue 3): muscle forces at five reference states on the model's
# default mesh and on one refinement, and their change. Along the length the cell count is
# doubled; across, n becomes 2n - 1 (3 -> 5), because the fat between the heads and the
# aponeurosis need an odd count (a plain doubling is refused by the configuration check).
# Usage: scripts/mesh_convergence.sh [MODEL.toml]   (needs a built elbow; minutes per refined state)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
elbow="$root/build/apps/elbow"
model="${1:-$root/data/upper_limb.toml}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# Refine every `cells = [a, b, c]` line.
python3 - "$model" "$work/refined.toml" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
def double(m):
    a, b, c = (int(v) for v in m.group(1).split(","))
    return "cells = [%d, %d, %d]" % (2 * a - 1, 2 * b - 1, 2 * c)
open(sys.argv[2], "w").write(re.sub(r"cells = \[([0-9, ]+)\]", double, text))
PY
# The paper's reference state (both muscles) and the corners where contact matters.
states="biceps:70:0.8858 triceps:70:0.29 biceps:10:1 triceps:150:1 triceps:118:0"
printf "%-8s %6s %7s %14s %14s %9s %10s %10s\n" muscle theta alpha default_N refined_N change_% default_s refined_s
for s in $states; do
  IFS=: read -r muscle theta alpha <<<"$s"
  row=()
  for m in "$model" "$work/refined.toml"; do
    # A state that does not converge exits 3 with its JSON (converged = false): reported as nan.
    json="$("$elbow" muscle-force --muscle "$muscle" --theta "$theta" --alpha "$alpha" --model "$m" --json || true)"
    row+=("$(python3 -c 'import json,sys
try:
    d = json.loads(sys.argv[1]); print(d["force_N"] if d["converged"] else "nan", d["wall_s"])
except ValueError:
    print("nan nan")' "$json")")
  done
  read -r f0 t0 <<<"${row[0]}"
  read -r f1 t1 <<<"${row[1]}"
  python3 -c 'import sys; m,th,a,f0,f1,t0,t1=sys.argv[1:]; f0=float(f0); f1=float(f1); print("%-8s %6s %7s %14.3f %14.3f %9.3f %10.1f %10.1f" % (m, th, a, f0, f1, 100*(f1-f0)/f0, float(t0), float(t1)))' \
    "$muscle" "$theta" "$alpha" "$f0" "$f1" "$t0" "$t1"
done
