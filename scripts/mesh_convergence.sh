#!/usr/bin/env bash
# Mesh-convergence study: muscle forces at five reference states on the model's default mesh
# and on one refinement of it, and their change.
#   REFINE=section (default): the cross-section is split in both directions, cells [a, b, c] ->
#                             [2a, 2b, c], the elements along the muscle stay as they are;
#   REFINE=uniform:           every hexahedron is split into eight, [a, b, c] -> [2a, 2b, 2c],
#                             and every cells_along_zones count is doubled with it.
# A refinement leaves the tissue where it was only with `tissue_zones = "gauss-points"`
# (docs/upper_limb.md); a model whose zones follow the element centres is refused, since its
# refined mesh would be a different body.
# Usage: scripts/mesh_convergence.sh [MODEL.toml]   (needs a built elbow; minutes per refined state)
#        A state whose cold solve fails is solved by the tabulator instead; its wall time is then
#        that of the 2 x 2 table (marked "(tabulated)").
#        STATES="biceps:70:0.8858 triceps:150:1" scripts/mesh_convergence.sh   (a subset)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
elbow="$root/build/apps/elbow"
model="${1:-$root/data/upper_limb.toml}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
refine="${REFINE:-section}"
[[ "$refine" == section || "$refine" == uniform ]] || { echo "mesh_convergence.sh: REFINE must be section or uniform" >&2; exit 2; }
python3 - "$model" "$work/refined.toml" "$refine" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
uniform = sys.argv[3] == "uniform"
def double(m):
    a, b, c = (int(v) for v in m.group(1).split(","))
    return "cells = [%d, %d, %d]" % (2 * a, 2 * b, 2 * c if uniform else c)
def double_counts(m):
    return "cells_along_zones = [%s]" % ", ".join(str(2 * int(v)) for v in m.group(1).split(","))
n_cells = len(re.findall(r"^cells = ", text, re.M))
if len(re.findall(r'^tissue_zones = "gauss-points"', text, re.M)) != n_cells:
    sys.exit("mesh_convergence.sh: every muscle needs tissue_zones = \"gauss-points\" for a refinement")
text = re.sub(r"^cells = \[([0-9, ]+)\]", double, text, flags=re.M)
if uniform:
    text = re.sub(r"^cells_along_zones = \[([0-9, ]+)\]", double_counts, text, flags=re.M)
open(sys.argv[2], "w").write(text)
PY
# The paper's reference state (both muscles) and the corners where contact matters.
states="${STATES:-biceps:70:0.8858 triceps:70:0.29 biceps:10:1 triceps:150:1 triceps:118:0}"
printf "%-8s %6s %7s %14s %14s %9s %10s %10s\n" muscle theta alpha default_N refined_N change_% default_s refined_s
for s in $states; do
  IFS=: read -r muscle theta alpha <<<"$s"
  row=()
  for m in "$model" "$work/refined.toml"; do
    # A state that does not converge exits 3 with its JSON (converged = false).
    json="$("$elbow" muscle-force --muscle "$muscle" --theta "$theta" --alpha "$alpha" --model "$m" --json || true)"
    result="$(python3 -c 'import json,sys
try:
    d = json.loads(sys.argv[1]); print(d["force_N"] if d["converged"] else "nan", d["wall_s"])
except ValueError:
    print("nan nan")' "$json")"
    # Refined meshes can fail the cold continuation from the reference (line search or step
    # cut) where the tabulator's chains get through: solve the state as a 2 x 2 table then
    # (needs Debian's python3-h5py to read it; a state neither path reaches stays nan).
    if [[ "$result" == nan* ]]; then
      # The state and a neighbour on each axis, in increasing order; i, j index the state.
      read -r thetas i <<<"$(python3 -c 'import sys; t=float(sys.argv[1]); print("%g,%g 0" % (t, t+1) if t+1<=150 else "%g,%g 1" % (t-1, t))' "$theta")"
      read -r alphas j <<<"$(python3 -c 'import sys; a=float(sys.argv[1]); print("%.10g,%.10g 0" % (a, a+0.1) if a+0.1<=1 else "%.10g,%.10g 1" % (a-0.1, a))' "$alpha")"
      start=$(date +%s.%N)
      if "$elbow" tabulate --model "$m" --muscles "$muscle" --theta "$thetas" --alpha "$alphas" \
           --out "$work/state.h5" --threads 1 --quiet; then
        wall="$(python3 -c 'import sys; print(float(sys.argv[2])-float(sys.argv[1]))' "$start" "$(date +%s.%N)")"
        result="$(/usr/bin/python3 -c 'import sys, h5py
h = h5py.File(sys.argv[1], "r"); g = h[sys.argv[2]]; i, j = int(sys.argv[4]), int(sys.argv[5])
print(g["force_N"][i, j] if g["converged"][i, j] == 1 else "nan", sys.argv[3] + "(tabulated)")' \
          "$work/state.h5" "$muscle" "$wall" "$i" "$j" || echo "nan nan")"
      fi
      rm -f "$work/state.h5" "$work/state.h5.ckpt"
    fi
    row+=("$result")
  done
  read -r f0 t0 <<<"${row[0]}"
  read -r f1 t1 <<<"${row[1]}"
  python3 -c 'import sys
def wall(w):
    s, tab = (w[:-len("(tabulated)")], " tab") if w.endswith("(tabulated)") else (w, "")
    return ("%.1f" % float(s)) + tab
m,th,a,f0,f1,t0,t1=sys.argv[1:]; f0=float(f0); f1=float(f1)
print("%-8s %6s %7s %14.3f %14.3f %9.3f %10s %10s" % (m, th, a, f0, f1, 100*(f1-f0)/f0, wall(t0), wall(t1)))' \
    "$muscle" "$theta" "$alpha" "$f0" "$f1" "$t0" "$t1"
done
