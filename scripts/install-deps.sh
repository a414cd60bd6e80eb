#!/usr/bin/env bash
# Installs every Debian 12 package stencilref builds, tests and benchmarks with.
# Idempotent: packages already present are reported and skipped; apt-get runs only when needed.
set -euo pipefail

packages=(
    build-essential cmake ninja-build pkg-config clang-format
    libembree-dev libglm-dev libopenimageio-dev libopenexr-dev libpng-dev zlib1g-dev
    libosmesa6-dev libtbb-dev
    nlohmann-json3-dev libcli11-dev libfmt-dev libtinyobjloader-dev libtinygltf-dev libgtest-dev
    # junit.xml's schema test (tests/validate/junit_schema_test.cpp) parses it with pugixml.
    libpugixml-dev
    openimageio-tools chromium
    # The report page's lint (node --check); its browser test and the example WebGL engine
    # (scripts/engine-example.sh): Selenium driving headless Chromium through chromedriver.
    nodejs chromium-driver python3-selenium
    # The fuzzers (scripts/fuzz.sh): clang, its libFuzzer runtime and ASan's symbolizer.
    clang libclang-rt-14-dev llvm-14
)

missing=()
for p in "${packages[@]}"; do
    if dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q '^install ok installed$'; then
        :
    else
        missing+=("$p")
    fi
done

if [ ${#missing[@]} -eq 0 ]; then
    echo "install-deps: all ${#packages[@]} packages already installed"
    exit 0
fi

echo "install-deps: installing ${#missing[@]} missing packages: ${missing[*]}"
sudo=()
if [ "$(id -u)" -ne 0 ]; then
    sudo=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -q
"${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "install-deps: done"
