#!/usr/bin/env bash
# Regenerates the shipped default table data/elbow_table.h5 from data/upper_limb.toml on the
# paper's grid (2 x 141 x 11, with contact, every point also solved without contact for the
# paper's Fig. 10 comparison, no fibre fields). After a material change:
#   scripts/make_default_table.sh            # everything (about 12 min on 2 idle cores)
#   scripts/make_default_table.sh --only-changed --from data/elbow_table.h5   # changed muscles only
# Extra arguments go to `elbow tabulate` (e.g. --threads N, --resume).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/build/apps/elbow" tabulate --no-contact --out "$root/build/elbow_table.h5" "$@"
mv "$root/build/elbow_table.h5" "$root/data/elbow_table.h5"
