#!/usr/bin/env bash
# The example WebGL 2 engine (examples/webgl/) through the loop a user's engine goes through:
# export every bundled scene as glTF, render each with the engine in headless Chromium (every
# variant the scene's expect blocks name), and judge the renders with `stencilref validate
# --test` twice: the PNG screenshots alone, and the EXRs that carry the engine's own AOVs
# (docs/engines.md, section 6). One render gives both.
#
#   scripts/engine-example.sh [BUILD_DIR [OUT_DIR]]     (defaults: build/release, out/engine-example)
#
# Exit status: the worse of the two validates' (0 every row as expected, 1 a row not, 2
# trouble). The reports are OUT_DIR/report (from PNG) and OUT_DIR/report-exr (from EXR), each
# with index.html, summary.md and junit.xml.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
build=${1:-build/release}
out=${2:-out/engine-example}
stencilref="$build/cli/stencilref"
[ -x "$stencilref" ] || { echo "engine-example: $stencilref is not built (scripts/build.sh release)" >&2; exit 2; }
step() { echo "== engine-example: $* (at $((SECONDS / 60))m$((SECONDS % 60))s)"; }

rm -rf "$out/exports" "$out/screenshots" "$out/exr"
mkdir -p "$out/exports" "$out/screenshots" "$out/exr"
step "export the bundled scenes"
for scene in scenes/*.json; do
    "$stencilref" export "$scene" -o "$out/exports/$(basename "$scene" .json).glb" >/dev/null
done
step "render them in headless Chromium (PNG screenshots, EXRs with AOVs)"
# Debian's python3 has python3-selenium; a python3 earlier on PATH may not.
/usr/bin/python3 examples/webgl/render.py --exports "$out/exports" --scenes scenes \
    --out "$out/screenshots" --exr-out "$out/exr"
status=0
step "validate the PNG screenshots"
"$stencilref" validate scenes --test "$out/screenshots" --out "$out/report" -q || status=$?
step "validate the EXRs"
exr_status=0
"$stencilref" validate scenes --test "$out/exr" --out "$out/report-exr" -q || exr_status=$?
[ "$exr_status" -gt "$status" ] && status=$exr_status
for report in report report-exr; do
    echo "engine-example: $report: $(grep -m1 -o '[0-9]* rows: .*' "$out/$report/summary.md" || true)"
done
step "done, exit $status (reports: $out/report/summary.md, $out/report-exr/summary.md)"
exit "$status"
