#pragma once
/// OpenEXR files through OpenEXR directly (core/exr_file.cpp).

#include <filesystem>
#include <string>

namespace stencilref {
class Image;
}

namespace stencilref::detail {

/// Gives OpenEXR's global thread pool one thread per usable core (usableThreads(0)), once; every
/// EXR read and write calls it first, so that their chunks are compressed and decompressed on
/// every core.
void useEveryCoreForExr();

/// Writes every channel of `image` as 32-bit float, zip-compressed (lossless, deterministic),
/// with the metadata as string attributes aov::kMetadataPrefix + key (empty values left out), to
/// `temporary`: byte for byte the file OpenImageIO wrote (its empty capDate included). Throws
/// stencilref::Error naming `file`, the path the user asked for.
void writeExr(const Image& image, const std::filesystem::path& temporary, const std::string& file);

}  // namespace stencilref::detail
