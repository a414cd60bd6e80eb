#!/usr/bin/env bash
# The main job: installs the Debian packages, builds the release preset and runs the validation
# suite over every bundled scene (scenes/*.json): the ray-traced reference of each, the stencil
# rasterizer and every variant its "expect" block names, each compared and checked; the fresh
# references are checked against the goldens. The report goes to out/report/ (index.html,
# report.json, junit.xml, summary.md and the images). Works from any current directory. Exit
# status: validate's (0 every scene as expected, 1 one was not, 2 one could not be run).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

bash scripts/install-deps.sh
bash scripts/build.sh release
exec "$root/build/release/cli/stencilref" validate scenes --out "$root/out/report" --check-goldens "$@"
