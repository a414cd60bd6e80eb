// PNG files through libpng (core/detail/png_file.h). libpng reports errors by longjmp: every
// call into it is made from a function that holds no object with a destructor, and the
// functions that call setjmp do nothing but the libpng calls.

#include "core/detail/png_file.h"

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <vector>

#include <png.h>
#include <zlib.h>

#include "core/aov.h"
#include "core/error.h"

namespace stencilref::detail {

namespace {

/// libpng's state, the file, and what failed.
struct Png {
    png_structp png = nullptr;
    png_infop info = nullptr;
    std::FILE* file = nullptr;
    char message[256] = {};  ///< libpng's error message
    int savedErrno = 0;      ///< errno of a failed write
};

void onError(png_structp png, png_const_charp message) {
    Png* p = static_cast<Png*>(png_get_error_ptr(png));
    std::snprintf(p->message, sizeof p->message, "%s", message);
    png_longjmp(png, 1);
}

void onWarning(png_structp, png_const_charp) {}  // libpng's warnings change nothing read

void writeData(png_structp png, png_bytep data, png_size_t length) {
    Png* p = static_cast<Png*>(png_get_io_ptr(png));
    errno = 0;
    if (std::fwrite(data, 1, length, p->file) != length) {
        p->savedErrno = errno != 0 ? errno : EIO;
        png_error(png, "write failed");
    }
}

void flushData(png_structp png) {
    Png* p = static_cast<Png*>(png_get_io_ptr(png));
    errno = 0;
    if (std::fflush(p->file) != 0) {
        p->savedErrno = errno != 0 ? errno : EIO;
        png_error(png, "write failed");
    }
}

// What OpenImageIO wrote into every PNG: its colour space as text.
char kColourSpaceKey[] = "oiio:ColorSpace";
char kColourSpaceValue[] = "sRGB";

bool writeHeader(Png& p, int width, int height) {
    if (setjmp(png_jmpbuf(p.png))) return false;
    png_set_write_fn(p.png, &p, writeData, flushData);
    png_set_IHDR(p.png, p.info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(p.png, 6);
    // libpng's own default with filters on is Z_FILTERED; OpenImageIO asked for the default.
    png_set_compression_strategy(p.png, Z_DEFAULT_STRATEGY);
    png_set_sRGB_gAMA_and_cHRM(p.png, p.info, PNG_sRGB_INTENT_ABSOLUTE);
    png_set_oFFs(p.png, p.info, 0, 0, PNG_OFFSET_PIXEL);
    png_text text{};
    text.compression = PNG_TEXT_COMPRESSION_NONE;
    text.key = kColourSpaceKey;
    text.text = kColourSpaceValue;
    text.text_length = std::strlen(kColourSpaceValue);
    png_set_text(p.png, p.info, &text, 1);
    png_write_info(p.png, p.info);
    return true;
}

bool writeRow(Png& p, png_bytep row) {
    if (setjmp(png_jmpbuf(p.png))) return false;
    png_write_row(p.png, row);
    return true;
}

bool writeEnd(Png& p) {
    if (setjmp(png_jmpbuf(p.png))) return false;
    png_write_end(p.png, p.info);
    return true;
}

[[noreturn]] void throwWriteError(const Png& p, const std::string& file) {
    throw Error(file, std::string("cannot write PNG: ") +
                          (p.savedErrno != 0 ? std::strerror(p.savedErrno) : p.message));
}

}  // namespace

void writePng(const std::filesystem::path& temporary, const std::string& file, int width,
              int height, const std::function<void(int y, std::uint8_t* row)>& fill) {
    Png p;
    p.file = std::fopen(temporary.c_str(), "wb");
    if (!p.file) throw Error(file, std::string("cannot write PNG: ") + std::strerror(errno));
    p.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &p, onError, onWarning);
    if (p.png) p.info = png_create_info_struct(p.png);
    struct Close {
        Png& p;
        ~Close() {
            png_destroy_write_struct(p.png ? &p.png : nullptr, p.info ? &p.info : nullptr);
            if (p.file) std::fclose(p.file);
        }
    } close{p};
    if (!p.info) throw Error(file, "cannot write PNG: out of memory");
    if (!writeHeader(p, width, height)) throwWriteError(p, file);
    std::vector<std::uint8_t> row(std::size_t(width) * 3);
    for (int y = 0; y < height; ++y) {
        fill(y, row.data());
        if (!writeRow(p, row.data())) throwWriteError(p, file);
    }
    if (!writeEnd(p)) throwWriteError(p, file);
    // The file is complete only once its buffer reached the disk and it closed without error.
    std::FILE* f = p.file;
    p.file = nullptr;
    errno = 0;
    const bool flushed = std::fflush(f) == 0;
    const int flushErrno = errno;
    errno = 0;
    const bool closed = std::fclose(f) == 0;
    if (!flushed || !closed) {
        p.savedErrno = !flushed ? flushErrno : errno;
        if (p.savedErrno == 0) p.savedErrno = EIO;
        throwWriteError(p, file);
    }
}

// ---------------------------------------------------------------------------------------------
// Reading

struct PngReader::State {
    Png p;
    std::vector<png_byte> row;
    ~State() {
        png_destroy_read_struct(p.png ? &p.png : nullptr, p.info ? &p.info : nullptr, nullptr);
        if (p.file) std::fclose(p.file);
    }
};

namespace {

/// The header, and whether the file is one PngReader reads (see its comment).
struct Header {
    png_uint_32 width = 0, height = 0;
    int bitDepth = 0, colourType = 0, interlace = 0;
    png_int_32 x = 0, y = 0;
    bool plain = false;
};

bool readHeader(Png& p, Header& h) {
    if (setjmp(png_jmpbuf(p.png))) return false;
    png_init_io(p.png, p.file);
    png_read_info(p.png, p.info);
    int compression = 0, filter = 0;
    png_get_IHDR(p.png, p.info, &h.width, &h.height, &h.bitDepth, &h.colourType, &h.interlace,
                 &compression, &filter);
    h.plain = (h.colourType == PNG_COLOR_TYPE_GRAY || h.colourType == PNG_COLOR_TYPE_RGB) &&
              (h.bitDepth == 8 || h.bitDepth == 16) && h.interlace == PNG_INTERLACE_NONE &&
              !png_get_valid(p.png, p.info, PNG_INFO_tRNS);
    if (png_get_valid(p.png, p.info, PNG_INFO_oFFs)) {
        int unit = 0;
        png_get_oFFs(p.png, p.info, &h.x, &h.y, &unit);
        if (unit != PNG_OFFSET_PIXEL) h.plain = false;
    }
    png_textp text = nullptr;
    int count = 0;
    png_get_text(p.png, p.info, &text, &count);
    for (int i = 0; i < count; ++i)
        if (std::string_view(text[i].key).starts_with(aov::kMetadataPrefix)) h.plain = false;
    return true;
}

bool readRow(Png& p, png_bytep row) {
    if (setjmp(png_jmpbuf(p.png))) return false;
    png_read_row(p.png, row, nullptr);
    return true;
}

}  // namespace

std::unique_ptr<PngReader> PngReader::open(const std::string& file) {
    std::unique_ptr<PngReader> reader(new PngReader);
    reader->m_state = std::make_unique<State>();
    Png& p = reader->m_state->p;
    p.file = std::fopen(file.c_str(), "rb");
    if (!p.file) return nullptr;
    p.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &p, onError, onWarning);
    if (p.png) p.info = png_create_info_struct(p.png);
    if (!p.info) return nullptr;
    Header h;
    if (!readHeader(p, h) || !h.plain) return nullptr;
    if (h.width == 0 || h.height == 0 || h.width > 0x7fffffffu || h.height > 0x7fffffffu)
        return nullptr;
    reader->m_x = h.x;
    reader->m_y = h.y;
    reader->m_width = int(h.width);
    reader->m_height = int(h.height);
    reader->m_channels = h.colourType == PNG_COLOR_TYPE_GRAY ? 1 : 3;
    reader->m_bitDepth = h.bitDepth;
    reader->m_state->row.resize(png_get_rowbytes(p.png, p.info));
    return reader;
}

PngReader::~PngReader() = default;

bool PngReader::readRows(int rows, float* into) {
    State& s = *m_state;
    const std::size_t values = std::size_t(m_width) * std::size_t(m_channels);
    for (int r = 0; r < rows; ++r, ++m_nextRow) {
        if (m_nextRow >= m_height || !readRow(s.p, s.row.data())) return false;
        float* out = into + std::size_t(r) * values;
        const png_byte* in = s.row.data();
        // OpenImageIO converts n-bit levels to float as level × (1 / (2^n − 1)).
        if (m_bitDepth == 8) {
            for (std::size_t i = 0; i < values; ++i) out[i] = float(in[i]) * (1.0f / 255.0f);
        } else {
            for (std::size_t i = 0; i < values; ++i)
                out[i] = float(unsigned(in[2 * i]) << 8 | in[2 * i + 1]) * (1.0f / 65535.0f);
        }
    }
    return true;
}

}  // namespace stencilref::detail
