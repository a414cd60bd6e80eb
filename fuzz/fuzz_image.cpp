// libFuzzer harness: bytes → an image file → readImageHeader and readImage (through
// OpenImageIO). Bytes that start with OpenEXR's magic number go to an .exr file, all others to a
// .png file (OpenImageIO tries its other readers on a file its PNG reader refuses, as it does
// for a texture of the wrong extension). Images wider or taller than 512 pixels are refused.
// stencilref::Error is the reader's way of refusing input; anything else is a finding.

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "core/error.h"
#include "core/image.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    constexpr std::uint8_t kExrMagic[4] = {0x76, 0x2f, 0x31, 0x01};
    const bool exr = size >= 4 && std::memcmp(data, kExrMagic, 4) == 0;
    const auto path = stencilref::fuzz::writeScratch(exr ? "image.exr" : "image.png", data, size);
    try {
        (void)stencilref::readImageHeader(path, "texture");
    } catch (const stencilref::Error&) {
    }
    try {
        const auto image = stencilref::readImage(path, 512, "texture");
        (void)image.pixelCount();
    } catch (const stencilref::Error&) {
    }
    return 0;
}
