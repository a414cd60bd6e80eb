#!/usr/bin/env bash
# The test command: installs the Debian packages, builds the release preset and runs the whole
# CTest suite and the install's test (scripts/test-package.sh), then builds the asan preset
# (AddressSanitizer + UBSan) and runs the suite again, then fuzzes every reader for a minute
# (scripts/fuzz.sh --ci).
# Works from any current directory. Exit status: non-zero when anything fails.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
# Each step's heading says how long the run has taken so far, so that a slow step shows.
step() { echo "== $* (at $((SECONDS / 60))m$((SECONDS % 60))s)"; }

bash scripts/install-deps.sh

step "repository check (no references outside it, Markdown links resolve)"
bash scripts/check-repo.sh

step "format check (clang-format --dry-run -Werror)"
git ls-files -- '*.cpp' '*.h' | xargs clang-format --dry-run -Werror

# The report page's script (validate/report/): its syntax (node --check) and its format
# (clang-format, the repository's style); the page test's Python: its syntax.
step "page lint (node --check, clang-format on report.js)"
git ls-files -- 'validate/report/*.js' | xargs -n1 node --check
git ls-files -- 'validate/report/*.js' | xargs clang-format --dry-run -Werror
git ls-files -- '*.py' | xargs -n1 python3 -c 'import ast, sys; ast.parse(open(sys.argv[1]).read(), sys.argv[1])'

# The fuzzers' build (the readers alone, with clang) runs in the background from here on, at
# the lowest priority: it takes the CPU time that the builds and test suites below leave idle
# and so hardly slows them; the fuzzers run after the suites (scripts/fuzz.sh --ci).
mkdir -p build
nice -n 19 bash scripts/fuzz.sh --build-only >build/fuzz-build.log 2>&1 &
fuzz_build=$!
trap 'kill "$fuzz_build" 2>/dev/null || true' EXIT

for preset in release asan; do
    step "$preset: build"
    bash scripts/build.sh "$preset"
    step "$preset: tests"
    ctest --preset "$preset" -j "$(nproc)"
    if [ "$preset" = release ]; then
        # Installed to a temporary prefix, used from tests/package, a project of its own.
        step "release: install and the consumer project (scripts/test-package.sh)"
        bash scripts/test-package.sh build/release
        # An engine apart from raster/ through export, headless Chromium and validate --test.
        step "example engine: export, render in Chromium, validate --test"
        bash scripts/engine-example.sh build/release build/engine-example
    fi
done
# The fuzzers, briefly: every target for 60 s from the repository's corpus, all at once
# (docs/limits.md, "Fuzzing").
step "fuzz: build (started in the background before the release build)"
wait "$fuzz_build" || {
    cat build/fuzz-build.log
    exit 1
}
step "fuzz: every target for 60 s (scripts/fuzz.sh --ci)"
bash scripts/fuzz.sh --ci
step "all tests passed (release and asan) and the fuzzers found nothing"
