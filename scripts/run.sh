#!/usr/bin/env bash
# The main job: installs the Debian packages, builds the release preset and runs stencilref over
# every bundled scene. For now: the summary of each scene (stencilref info). Works from any
# current directory; outputs go to out/ in the project root.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

bash scripts/install-deps.sh
bash scripts/build.sh release
bin="$root/build/release/cli/stencilref"
mkdir -p out

for scene in scenes/*.json; do
    name=$(basename "$scene" .json)
    echo "== $scene"
    "$bin" info "$scene" --json "out/$name.info.json"
done
echo "run: scene descriptions written to $root/out/"
