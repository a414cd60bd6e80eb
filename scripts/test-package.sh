#!/usr/bin/env bash
# The install's test (docs/install.md): installs a build (default build/release) stripped to a
# temporary prefix, checks that nothing installed names the source or build tree, runs the
# installed `stencilref validate --bundled` on one scene, configures tests/package (a project of
# its own) against the prefix with CMAKE_PREFIX_PATH, builds it and runs its tests, then builds
# the Debian packages (cpack -G DEB) into the temporary folder and prints their Depends.
# Works from any current directory. Exit status: non-zero when anything fails.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$(cd "${1:-$root/build/release}" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"

cmake --install "$build" --prefix "$prefix" --strip >"$work/install.log"
# Absolute paths only: core/error.h's checks keep __FILE__, relative to the build folder
# ("../../core/image.cpp"; "../../<root>/core/image.cpp" for a build folder outside the tree).
if grep -rlP "(?<!\.\.)(\Q$root\E|\Q$build\E)" "$prefix"; then
    echo "test-package: the files above name the source or build tree" >&2
    exit 1
fi
"$prefix/bin/stencilref" validate --bundled --only mirror-and-shadow --check-goldens -q \
    --out "$work/report"

cmake -S "$root/tests/package" -B "$work/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" \
    >"$work/configure.log" || {
    cat "$work/configure.log"
    exit 1
}
grep -F -- "-- stencilref " "$work/configure.log"  # the version and where it was found
cmake --build "$work/consumer"
ctest --test-dir "$work/consumer" --output-on-failure

(cd "$build" && cpack -G DEB -B "$work/deb" >"$work/cpack.log") || {
    cat "$work/cpack.log"
    exit 1
}
for deb in "$work"/deb/*.deb; do
    echo "$(basename "$deb"): $(stat -c %s "$deb") bytes, $(dpkg-deb -f "$deb" Depends)"
done
