#!/usr/bin/env bash
# The example WebGL 2 engine (examples/webgl/) through the loop a user's engine goes through:
# export every bundled scene as glTF, render each with the engine in headless Chromium (the
# variants the scene expects among stencil, naive, no-mirror-stencil, no-shadow-stencil and
# no-receiver-stencil), and judge the PNG screenshots with `stencilref validate --test`.
#
#   scripts/engine-example.sh [BUILD_DIR [OUT_DIR]]     (defaults: build/release, out/engine-example)
#
# Exit status: validate's (0 every row as expected, 1 a row not, 2 trouble). The report is
# OUT_DIR/report (index.html, summary.md, junit.xml).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
build=${1:-build/release}
out=${2:-out/engine-example}
stencilref="$build/cli/stencilref"
[ -x "$stencilref" ] || { echo "engine-example: $stencilref is not built (scripts/build.sh release)" >&2; exit 2; }
step() { echo "== engine-example: $* (at $((SECONDS / 60))m$((SECONDS % 60))s)"; }

rm -rf "$out/exports" "$out/screenshots"
mkdir -p "$out/exports" "$out/screenshots"
step "export the bundled scenes"
for scene in scenes/*.json; do
    "$stencilref" export "$scene" -o "$out/exports/$(basename "$scene" .json).glb" >/dev/null
done
step "render them in headless Chromium"
# Debian's python3 has python3-selenium; a python3 earlier on PATH may not.
/usr/bin/python3 examples/webgl/render.py --exports "$out/exports" --scenes scenes \
    --out "$out/screenshots"
step "validate the screenshots"
status=0
"$stencilref" validate scenes --test "$out/screenshots" --out "$out/report" -q || status=$?
step "done, exit $status (report: $out/report/summary.md)"
exit "$status"
