#!/usr/bin/env bash
# The project's own rasterizer as an engine of GL's minimum precision: every bundled scene, in
# every variant its expect blocks name, rendered with `stencilref raster --subpixel-bits 4`
# and judged by `stencilref validate --test` twice, from the PNGs alone and from the EXRs with
# the rasterizer's AOVs (and its subpixelBits metadata). The CTest SubpixelSuite checks the PNG
# half for the stencil variants; this gives the figures for every row.
#
#   scripts/subpixel-figures.sh [BUILD_DIR [OUT_DIR [BITS]]]   (build/release, out/subpixel, 4)
#
# Exit status: the worse of the two validates'. Reports: OUT_DIR/report-png, OUT_DIR/report-exr.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
build=${1:-build/release}
out=${2:-out/subpixel}
bits=${3:-4}
stencilref="$build/cli/stencilref"
[ -x "$stencilref" ] || { echo "subpixel-figures: $stencilref is not built" >&2; exit 2; }

rm -rf "$out/png" "$out/exr"
mkdir -p "$out/png" "$out/exr"
for scene in scenes/*.json; do
    stem=$(basename "$scene" .json)
    # The variants the expect blocks name, one a line.
    variants=$(python3 -c '
import json, sys
s = json.load(open(sys.argv[1]))
named = set(s.get("expect", {})) | {"stencil"}
for e in s.get("expectations", []):
    named |= set(e.get("expect", {}))
print("\n".join(sorted(named)))' "$scene")
    for variant in $variants; do
        flags=()
        case "$variant" in
            stencil) name=$stem ;;
            naive) name=$stem.naive; flags=(--variant naive) ;;
            *) name=$stem.$variant; IFS=, read -ra toggles <<<"$variant"
               for t in "${toggles[@]}"; do flags+=("--$t"); done ;;
        esac
        "$stencilref" raster "$scene" --subpixel-bits "$bits" "${flags[@]}" \
            -o "$out/exr/$name.exr" --png "$out/png/$name.png" >/dev/null
    done
done
status=0
for kind in png exr; do
    s=0
    "$stencilref" validate scenes --test "$out/$kind" --out "$out/report-$kind" -q || s=$?
    [ "$s" -gt "$status" ] && status=$s
    echo "subpixel-figures: $kind: $(grep -m1 -o '[0-9]* rows: .*' "$out/report-$kind/summary.md" || true)"
done
exit "$status"
