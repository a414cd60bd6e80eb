#pragma once
/// A walk over an OpenEXR file's header attributes that checks their sizes before OpenEXR reads
/// them (core/exr_attributes.cpp).

#include <filesystem>
#include <string>

namespace stencilref::detail {

/// Checks the attribute sizes of an OpenEXR file's headers against the file's size, before
/// OpenEXR reads them: it allocates the size an attribute declares before reading its value, so
/// a 10 KB file declaring a 1.3 GB attribute cost an allocation of 1.3 GB per open (ten seconds
/// under AddressSanitizer; found by fuzzing). The layout is the OpenEXR file format's: magic
/// number, version and flags (bit 12: multi-part), then per header `name\0 type\0 int32 size
/// value` until an empty name, multi-part headers ending with one more empty name. Each value
/// must take exactly the size it declares when read as OpenEXR reads it (exrValueBytes), or
/// OpenEXR would read the rest of the header out of step with this walk. Files of another
/// format, and headers this cannot follow, are left to OpenImageIO to judge.
/// Throws stencilref::Error naming `file` and `what` ("cannot read <what>: its OpenEXR header
/// attribute ...").
void checkExrAttributeSizes(const std::filesystem::path& path, const std::string& file,
                            const char* what);

}  // namespace stencilref::detail
