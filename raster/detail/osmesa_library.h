#pragma once
/// libOSMesa, loaded the first time the rasterizer calls into it, so that the commands that never
/// rasterize (info, trace, compare) do not pay for loading it and LLVM (docs/architecture.md).
/// raster/gl_forwarders.cpp defines every OSMesa and GL function the project calls; each resolves
/// its target here once.

namespace stencilref::raster::detail {

/// The library's soname, and the Debian package that installs it, for the one error line.
inline constexpr const char* kOsmesaLibrary = "libOSMesa.so.8";
inline constexpr const char* kOsmesaPackage = "libosmesa6";

/// The address of the function `name` in libOSMesa, which is loaded on the first call. Throws
/// stencilref::Error naming the library and its package when either cannot be found.
void* osmesaAddress(const char* name);

/// osmesaAddress as the function type `Function` (a pointer to function).
template <class Function>
Function osmesaSymbol(const char* name) {
    return reinterpret_cast<Function>(osmesaAddress(name));
}

}  // namespace stencilref::raster::detail
