// libFuzzer harness: bytes → scenes::parseScene. The text is parsed as a scene file in the
// repository's scenes/ folder, so that relative mesh and texture paths in the seeds (meshes/,
// textures/) resolve and the OBJ loader and texture reader run too. stencilref::Error is the
// parser's way of refusing input; any other exception, a crash, a sanitizer report, a leak or a
// timeout is a finding.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/error.h"
#include "scenes/scenes.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    stencilref::scenes::LoadOptions options;
    options.memoryLimit = 256ull << 20;  // meshes and textures larger than this are refused
    try {
        const auto scene =
            stencilref::scenes::parseScene(text, STENCILREF_FUZZ_SCENES_DIR "/fuzz.json", options);
        (void)scene.triangleCount();
    } catch (const stencilref::Error&) {
    }
    return 0;
}
