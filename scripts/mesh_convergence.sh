#!/usr/bin/env bash
# Mesh-convergence study (issue 3): muscle forces at five reference states on the model's
# default mesh and on one uniform refinement (every hexahedron split into eight: cells
# [a, b, c] -> [2a, 2b, 2c]), and their change. A uniform refinement leaves the tissue where it
# was only with `tissue_zones = "gauss-points"` (docs/calibration.md, session 8); a model whose
# zones follow the element centres and that has fat or an aponeurosis is refused, since its
# refined mesh would be a different body.
# Usage: scripts/mesh_convergence.sh [MODEL.toml]   (needs a built elbow; minutes per refined state)
#        STATES="biceps:70:0.8858 triceps:150:1" scripts/mesh_convergence.sh   (a subset)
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
    return "cells = [%d, %d, %d]" % (2 * a, 2 * b, 2 * c)
n_cells = len(re.findall(r"^cells = ", text, re.M))
if len(re.findall(r'^tissue_zones = "gauss-points"', text, re.M)) != n_cells:
    sys.exit("mesh_convergence.sh: every muscle needs tissue_zones = \"gauss-points\" for a uniform refinement")
open(sys.argv[2], "w").write(re.sub(r"^cells = \[([0-9, ]+)\]", double, text, flags=re.M))
PY
# The paper's reference state (both muscles) and the corners where contact matters.
states="${STATES:-biceps:70:0.8858 triceps:70:0.29 biceps:10:1 triceps:150:1 triceps:118:0}"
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
