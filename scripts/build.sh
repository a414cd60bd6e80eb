#!/usr/bin/env bash
# Configures and builds one CMake preset (default: release). Used by run.sh and test.sh.
#   scripts/build.sh [release|debug|asan]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
preset=${1:-release}
cd "$root"
echo "build: configuring preset '$preset' in build/$preset"
cmake --preset "$preset" >/dev/null
echo "build: compiling ($(nproc) jobs)"
cmake --build --preset "$preset" -j "$(nproc)"
