#pragma once
/// PNG files through libpng directly (core/png_file.cpp): the writer of every PNG stencilref
/// writes, and a reader of the PNGs it can read exactly as OpenImageIO reads them. Any other PNG,
/// and any PNG libpng fails on, is read through OpenImageIO (core/detail/oiio_plugin.h), which
/// keeps its values, metadata and error messages.

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

namespace stencilref::detail {

/// The 8 bytes that start every PNG file (the PNG specification, 5.2).
inline constexpr std::array<unsigned char, 8> kPngSignature = {0x89, 'P',  'N',  'G',
                                                               '\r', '\n', 0x1a, '\n'};

/// Whether the 8 bytes `start` are PNG's signature.
inline bool isPngSignature(const unsigned char* start) {
    return std::memcmp(start, kPngSignature.data(), kPngSignature.size()) == 0;
}

/// An 8- or 16-bit grey or RGB PNG, not interlaced, with no transparency chunk, no offset other
/// than in pixels, and no "stencilref:" text: for these OpenImageIO's reading is the plain
/// decoding (no palette, no alpha to associate, no metadata), so decoding it here gives the
/// same floats.
class PngReader {
public:
    /// Opens `file` and reads its header; null when the file is not one of the above or libpng
    /// fails on it.
    static std::unique_ptr<PngReader> open(const std::string& file);
    ~PngReader();
    PngReader(const PngReader&) = delete;
    PngReader& operator=(const PngReader&) = delete;

    int x() const { return m_x; }  ///< the oFFs origin, as OpenImageIO gives it
    int y() const { return m_y; }
    int width() const { return m_width; }
    int height() const { return m_height; }
    int channels() const { return m_channels; }  ///< 1 (grey, "Y") or 3 (R, G, B)
    /// The next row read counts from 0 (the top).
    int nextRow() const { return m_nextRow; }
    /// Reads the next `rows` rows into `into`, channels interleaved, as float in [0, 1] (the
    /// level over 255 or 65535, as OpenImageIO converts); false when libpng fails.
    bool readRows(int rows, float* into);

private:
    PngReader() = default;
    struct State;
    std::unique_ptr<State> m_state;
    int m_x = 0, m_y = 0, m_width = 0, m_height = 0, m_channels = 0, m_bitDepth = 8;
    int m_nextRow = 0;
};

/// Writes a width × height 8-bit sRGB RGB PNG to `temporary`, byte for byte as OpenImageIO wrote
/// them (zlib level 6 with the default strategy, libpng's adaptive filters, the sRGB chunks,
/// a zero pixel offset and its "oiio:ColorSpace" text). `fill(y, row)` gives row y's
/// 3 × width bytes. Every libpng and stdio failure throws stencilref::Error naming `file`, the
/// path the user asked for ("cannot write PNG: No space left on device").
void writePng(const std::filesystem::path& temporary, const std::string& file, int width,
              int height, const std::function<void(int y, std::uint8_t* row)>& fill);

}  // namespace stencilref::detail
