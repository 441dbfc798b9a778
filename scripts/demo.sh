#!/usr/bin/env bash
# Sets up, builds and runs the main job on the embedded default. The README's first command.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
"$root/build/apps/elbow" demo
