// The entry point of every libFuzzer target: fuzz_<target> is this file with
// STENCILREF_FUZZ_HARNESS naming the target's harness (fuzz/harness.h, fuzz/CMakeLists.txt).

#include <cstddef>
#include <cstdint>

#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    STENCILREF_FUZZ_HARNESS(stencilref::fuzz::Input(data, size));
    return 0;
}
