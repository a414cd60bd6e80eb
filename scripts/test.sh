#!/usr/bin/env bash
# The test command: installs the Debian packages, builds the release preset and runs the whole
# CTest suite, then builds the asan preset (AddressSanitizer + UBSan) and runs the suite again.
# Works from any current directory. Exit status: non-zero when anything fails.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

bash scripts/install-deps.sh

echo "== repository check (no references outside it, Markdown links resolve)"
bash scripts/check-repo.sh

echo "== format check (clang-format --dry-run -Werror)"
git ls-files -- '*.cpp' '*.h' | xargs clang-format --dry-run -Werror

for preset in release asan; do
    echo "== $preset: build"
    bash scripts/build.sh "$preset"
    echo "== $preset: tests"
    ctest --preset "$preset" -j "$(nproc)"
done
echo "== all tests passed (release and asan)"
