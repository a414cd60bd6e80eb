// The OpenEXR header walk that checks attribute sizes (core/detail/exr_attributes.h).

#include "core/detail/exr_attributes.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <istream>
#include <limits>
#include <string_view>
#include <system_error>

#include <fmt/format.h>

#include "core/error.h"
#include "core/image.h"

namespace stencilref::detail {

namespace {

/// How many bytes OpenEXR reads for the value of an attribute of `type` that declares `declared`
/// bytes, the stream `in` at its first byte: OpenEXR reads the values of its fixed-layout types
/// and channel lists by their structure, whatever size they declare, and the value of any other
/// type by its declared size. -1 when the structure runs past the declared size (a channel
/// list, a vector of strings). Leaves `in` anywhere within the value or at its end.
std::int64_t exrValueBytes(std::istream& in, const std::string& type, std::int64_t declared) {
    struct Fixed {
        std::string_view type;
        std::int64_t bytes;
    };
    // The layouts' sizes, as a table.
    // clang-format off
    static constexpr Fixed kFixed[] = {
        {"box2f", 16}, {"box2i", 16}, {"chromaticities", 32}, {"compression", 1},
        {"deepImageState", 1}, {"double", 8}, {"envmap", 1}, {"float", 4}, {"int", 4},
        {"keycode", 28}, {"lineOrder", 1}, {"m33d", 72}, {"m33f", 36}, {"m44d", 128},
        {"m44f", 64}, {"rational", 8}, {"tiledesc", 9}, {"timecode", 8}, {"v2d", 16},
        {"v2f", 8}, {"v2i", 8}, {"v3d", 24}, {"v3f", 12}, {"v3i", 12}};
    // clang-format on
    for (const Fixed& fixed : kFixed)
        if (fixed.type == type) return fixed.bytes;
    const auto int32At = [&in](std::int64_t& value) {
        unsigned char b[4];
        if (!in.read(reinterpret_cast<char*>(b), 4)) return false;
        value = std::int32_t(std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 |
                             std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24);
        return true;
    };
    if (type == "chlist") {
        // Channels until an empty name: the name (at most 255 characters), then pixel type,
        // pLinear and 3 reserved bytes, x and y sampling (16 bytes).
        for (std::int64_t taken = 0;;) {
            std::int64_t length = 0;
            bool ended = false;
            for (char c; !ended && taken + length < declared && in.get(c);) {
                if (c == '\0')
                    ended = true;
                else
                    ++length;
            }
            if (!ended || length > 255) return -1;
            taken += length + 1;
            if (length == 0) return taken;
            taken += 16;
            if (taken > declared) return -1;
            in.seekg(16, std::ios::cur);
        }
    }
    if (type == "stringvector") {
        // Strings, each its int32 length then its bytes, until the declared size is taken:
        // OpenEXR allocates each length before it reads the string.
        for (std::int64_t taken = 0; taken < declared;) {
            std::int64_t length = 0;
            if (taken + 4 > declared || !int32At(length) || length < 0 ||
                taken + 4 + length > declared)
                return -1;
            taken += 4 + length;
            in.seekg(std::streamoff(length), std::ios::cur);
        }
        return declared;
    }
    if (type == "preview") {
        // Width and height (unsigned), then 4 bytes a pixel, allocated before they are read.
        std::int64_t width = 0, height = 0;
        if (declared < 8 || !int32At(width) || !int32At(height)) return -1;
        const std::uint64_t w = std::uint32_t(width), h = std::uint32_t(height);
        if (w != 0 && h > std::uint64_t(std::numeric_limits<std::int64_t>::max() / 8) / w)
            return std::numeric_limits<std::int64_t>::max();
        return std::int64_t(8 + 4 * w * h);
    }
    return declared;
}

}  // namespace

void checkExrAttributeSizes(const std::filesystem::path& path, const std::string& file,
                            const char* what) {
    std::ifstream in(path, std::ios::binary);
    unsigned char start[8] = {};
    if (!in.read(reinterpret_cast<char*>(start), 8) ||
        std::memcmp(start, kExrMagic.data(), kExrMagic.size()) != 0)
        return;
    const bool multiPart = (start[5] & 0x10) != 0;
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec) return;
    // A name or type of at most 255 characters and its terminating zero.
    const auto readName = [&in](std::string& name) {
        name.clear();
        for (char c; in.get(c);) {
            if (c == '\0') return true;
            if (name.size() == 255) return false;
            name += c;
        }
        return false;
    };
    std::string name, type;
    for (bool header = true; header;) {
        for (;;) {
            if (!readName(name)) return;
            if (name.empty()) break;  // the end of this header
            unsigned char bytes[4];
            if (!readName(type) || !in.read(reinterpret_cast<char*>(bytes), 4)) return;
            const std::int64_t declared =
                std::int32_t(std::uint32_t(bytes[0]) | std::uint32_t(bytes[1]) << 8 |
                             std::uint32_t(bytes[2]) << 16 | std::uint32_t(bytes[3]) << 24);
            const std::streamoff at = in.tellg();
            if (declared < 0 || at < 0 || std::uintmax_t(at) + std::uintmax_t(declared) > size)
                throw Error(file, fmt::format("cannot read {}: its OpenEXR header attribute '{}' "
                                              "declares {} bytes, past the end of the file",
                                              what, name, declared));
            const std::int64_t held = exrValueBytes(in, type, declared);
            if (held < 0)
                throw Error(file, fmt::format("cannot read {}: its OpenEXR header attribute '{}' "
                                              "({}) runs past the {} bytes it declares",
                                              what, name, type, declared));
            if (held != declared)
                throw Error(file, fmt::format("cannot read {}: its OpenEXR header attribute '{}' "
                                              "({}) declares {} bytes, but its value takes {}",
                                              what, name, type, declared, held));
            in.clear();
            in.seekg(at + std::streamoff(declared));
        }
        // A multi-part file's headers end with an empty header (one more zero byte).
        header = multiPart && in.peek() != 0 && in.peek() != std::ifstream::traits_type::eof();
    }
}

}  // namespace stencilref::detail
