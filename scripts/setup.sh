#!/usr/bin/env bash
# Installs exactly what elbow's build and tests need, from Debian 12's archive. Idempotent.
# libopenblas0-pthread replaces the reference BLAS under UMFPACK (about 2.5x faster
# factorisations). The pthread flavour is safe for concurrent callers (the serial one is not);
# the program pins it to one thread per caller (fe_core/sparse_solver.cpp).
# The Python module (python/) builds against Debian's python3 with pybind11; it, its tests and
# scripts/figures.py use NumPy, pytest, Matplotlib and h5py from Debian's archive too (always
# run with /usr/bin/python3).
# The lookup service's page is tested in Debian's chromium, driven by playwright-core from the
# npm registry (tests/browser/package-lock.json); node and npm come from Debian unless present.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
packages=(
  build-essential cmake pkg-config
  libopenblas0-pthread libeigen3-dev libsuitesparse-dev libnlopt-dev libhdf5-dev
  libcli11-dev nlohmann-json3-dev libtomlplusplus-dev libssl-dev
  libopenmpi-dev openmpi-bin
  libgtest-dev libbenchmark-dev
  python3-dev pybind11-dev python3-numpy python3-pytest python3-matplotlib python3-pil python3-h5py
  libcpp-httplib-dev chromium
)
command -v npm >/dev/null 2>&1 || packages+=(nodejs npm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo_cmd=""; [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# playwright-core for the browser test, exactly as locked; again only when the lock is newer.
browser="$root/tests/browser"
if [ ! -f "$browser/node_modules/.package-lock.json" ] || [ "$browser/package-lock.json" -nt "$browser/node_modules/.package-lock.json" ]; then
  npm ci --prefix "$browser" --no-audit --no-fund --loglevel=error
fi
