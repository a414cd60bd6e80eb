// libFuzzer harness: bytes → an .obj file → scenes::loadObj (our first pass of checks, then
// tinyobjloader's parser and triangulation, then our mesh building). stencilref::Error is the
// loader's way of refusing input; anything else is a finding.

#include <cstddef>
#include <cstdint>

#include "core/error.h"
#include "fuzz/fuzz_util.h"
#include "scenes/meshes.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto path = stencilref::fuzz::writeScratch("mesh.obj", data, size);
    try {
        const auto mesh = stencilref::scenes::loadObj(path, "fuzz.json", "/objects/0/mesh");
        (void)mesh.triangleCount();
    } catch (const stencilref::Error&) {
    }
    return 0;
}
