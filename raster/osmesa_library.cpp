// Loading libOSMesa on demand (raster/detail/osmesa_library.h).

#include "raster/detail/osmesa_library.h"

#include <dlfcn.h>
#include <fmt/format.h>

#include "core/error.h"

namespace stencilref::raster::detail {

void* osmesaAddress(const char* name) {
    // Initialised once; a failed load throws, and the next call tries again.
    static void* const library = [] {
        void* handle = dlopen(kOsmesaLibrary, RTLD_NOW | RTLD_LOCAL);
        if (!handle)
            throw Error("raster", fmt::format("cannot load {} (Debian package {}): {}",
                                              kOsmesaLibrary, kOsmesaPackage, dlerror()));
        return handle;
    }();
    void* address = dlsym(library, name);
    if (!address)
        throw Error("raster", fmt::format("{} has no function {} (Debian package {} too old?)",
                                          kOsmesaLibrary, name, kOsmesaPackage));
    return address;
}

}  // namespace stencilref::raster::detail
