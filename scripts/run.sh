#!/usr/bin/env bash
# The main job: installs the Debian packages, builds the release preset and renders every bundled
# scene both ways into out/ (the project root's): the ray-traced ground truth (and its one-level
# reference, what a correct one-level stencil rasterizer should draw), and the rasterizer's
# stencil and naive variants, each as an EXR with AOVs and an sRGB PNG. Works from any current
# directory.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

bash scripts/install-deps.sh
bash scripts/build.sh release
bin="$root/build/release/cli/stencilref"
out="$root/out"
mkdir -p "$out"

for scene in scenes/*.json; do
    name=$(basename "$scene" .json)
    echo "== $scene"
    "$bin" info "$scene" --json "$out/$name.info.json" | sed -n '1,/^objects/p'
    "$bin" trace "$scene" --layers -o "$out/$name.trace.exr" --png "$out/$name.trace.png"
    "$bin" trace "$scene" --layers --max-depth 1 -o "$out/$name.trace-depth1.exr" \
        --png "$out/$name.trace-depth1.png"
    for variant in stencil naive; do
        "$bin" raster "$scene" --variant "$variant" -o "$out/$name.raster-$variant.exr" \
            --png "$out/$name.raster-$variant.png"
    done
done
echo "run: images written to $out/ (<scene>.trace*.exr/png, <scene>.raster-{stencil,naive}.exr/png)"
