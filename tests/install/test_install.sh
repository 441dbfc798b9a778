#!/usr/bin/env bash
# The installed program finds its shipped data next to itself, also after the whole prefix is
# moved, and ELBOW_DATA_DIR overrides the search (common/data_files.hpp).
# Usage: test_install.sh BUILD_DIR
set -euo pipefail
build="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "test_install: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$work/prefix" --component runtime >/dev/null
for f in upper_limb.toml elbow_table.h5 paper_force_tables.csv table5_series.csv; do
  [[ -f "$work/prefix/share/elbow/$f" && ! -L "$work/prefix/share/elbow/$f" ]] || fail "share/elbow/$f not installed as a file"
done
mv "$work/prefix" "$work/moved"
bin="$work/moved/bin/elbow"
state=(solve state --theta 70 --alpha-b 0.8858 --alpha-t 0.29 --no-live-fallback --json)

# Run from an unrelated folder, so that nothing is found relative to the working directory.
cd "$work"
out="$(env -u ELBOW_DATA_DIR "$bin" "${state[@]}")" || fail "the moved install did not answer the reference state"
grep -q '"biceps_force_N"' <<<"$out" || fail "no biceps_force_N in: $out"
"$bin" tabulate --help | grep -q "$work/moved/share/elbow/upper_limb.toml" || fail "--help does not name the installed model"

# ELBOW_DATA_DIR wins: a copy of the data elsewhere answers the same, a missing folder is refused.
cp -r "$work/moved/share/elbow" "$work/data"
again="$(ELBOW_DATA_DIR="$work/data" "$bin" "${state[@]}")" || fail "ELBOW_DATA_DIR=$work/data did not answer"
[[ "$(grep -o '"biceps_force_N": *[0-9.e+-]*' <<<"$out")" == "$(grep -o '"biceps_force_N": *[0-9.e+-]*' <<<"$again")" ]] ||
  fail "the data copy answered differently"
set +e
err="$(ELBOW_DATA_DIR="$work/nowhere" "$bin" "${state[@]}" 2>&1 >/dev/null)"
code=$?
set -e
[[ $code -eq 2 ]] || fail "a missing ELBOW_DATA_DIR exited $code, not 2"
[[ "$(wc -l <<<"$err")" -eq 1 && "$err" == *ELBOW_DATA_DIR* ]] || fail "a missing ELBOW_DATA_DIR gave: $err"
echo "test_install: ok"
