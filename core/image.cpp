#include "core/image.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <istream>
#include <limits>
#include <memory>
#include <mutex>
#include <new>
#include <string_view>
#include <system_error>
#include <utility>

#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sys/mman.h>
#include <unistd.h>

#include "core/atomic_file.h"
#include "core/error.h"

namespace stencilref {

namespace {

/// The level of a clamped linear value, the slow way: what the table reproduces.
unsigned char srgbLevel(float clamped) {
    return static_cast<unsigned char>(std::lround(linearToSrgb(clamped) * 255.0f));
}

/// steps[k]: the smallest float in [0, 1] whose level is above k, found by bisection over the
/// floats' bit patterns (which order non-negative floats as their values).
std::array<float, 255> levelSteps() {
    std::array<float, 255> steps{};
    for (int k = 0; k < 255; ++k) {
        std::uint32_t lo = 0, hi = std::bit_cast<std::uint32_t>(1.0f);  // level(hi) = 255 > k
        while (lo < hi) {
            const std::uint32_t mid = lo + (hi - lo) / 2;
            if (srgbLevel(std::bit_cast<float>(mid)) > k)
                hi = mid;
            else
                lo = mid + 1;
        }
        steps[std::size_t(k)] = std::bit_cast<float>(lo);
    }
    return steps;
}

}  // namespace

unsigned char linearToSrgb8(float linear) {
    static const std::array<float, 255> steps = levelSteps();
    const float v = std::isnan(linear) ? 0.0f : std::clamp(linear, 0.0f, 1.0f);
    return static_cast<unsigned char>(std::upper_bound(steps.begin(), steps.end(), v) -
                                      steps.begin());
}

// ---------------------------------------------------------------------------------------------
// Image

namespace {
constexpr std::size_t kMappedPlaneBytes = std::size_t(1) << 20;
}

void* Image::allocatePlane(std::size_t bytes) {
    if (bytes < kMappedPlaneBytes) return ::operator new(bytes, std::align_val_t(kPlaneAlignment));
    void* plane = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (plane == MAP_FAILED) throw std::bad_alloc();
    // Every page of a plane is written (filled, then read into or rendered to), so 2 MiB pages
    // cost no memory and save 511 of every 512 page faults. Advice only: failure is harmless.
    madvise(plane, bytes, MADV_HUGEPAGE);
    return plane;  // page-aligned
}

void Image::freePlane(void* plane, std::size_t bytes) {
    if (bytes < kMappedPlaneBytes)
        ::operator delete(plane, std::align_val_t(kPlaneAlignment));
    else
        munmap(plane, bytes);
}

Image::Image(int width, int height) : Image(width, height, {0.0f, 0.0f, 0.0f}) {}

Image::Image(int width, int height, const std::array<float, 3>& rgb)
    : m_width(width), m_height(height) {
    STENCILREF_CHECK_LE(0, width);
    STENCILREF_CHECK_LE(0, height);
    for (std::size_t c = 0; c < 4; ++c) {
        m_names.emplace_back(kColourChannels[c]);
        m_planes.emplace_back(pixelCount(), c < 3 ? rgb[c] : 1.0f);  // opaque
    }
}

std::optional<std::size_t> Image::findChannel(const std::string& name) const {
    const auto it = std::find(m_names.begin(), m_names.end(), name);
    if (it == m_names.end()) return std::nullopt;
    return std::size_t(it - m_names.begin());
}

std::size_t Image::addChannel(const std::string& name, float fill) {
    if (const auto existing = findChannel(name)) return *existing;
    STENCILREF_CHECK(!name.empty());
    m_names.push_back(name);
    m_planes.emplace_back(pixelCount(), fill);
    return m_names.size() - 1;
}

std::span<float> Image::channel(std::size_t index) {
    STENCILREF_CHECK_LT(index, m_planes.size());
    return m_planes[index];
}

std::span<const float> Image::channel(std::size_t index) const {
    STENCILREF_CHECK_LT(index, m_planes.size());
    return m_planes[index];
}

namespace {

[[noreturn]] void throwNoChannel(const std::string& name, const std::vector<std::string>& names) {
    throw Error(
        {}, fmt::format("the image has no channel '{}' (it has {})", name, fmt::join(names, ", ")));
}

}  // namespace

std::span<float> Image::channel(const std::string& name) {
    const auto index = findChannel(name);
    if (!index) throwNoChannel(name, m_names);
    return m_planes[*index];
}

std::span<const float> Image::channel(const std::string& name) const {
    const auto index = findChannel(name);
    if (!index) throwNoChannel(name, m_names);
    return m_planes[*index];
}

// ---------------------------------------------------------------------------------------------
// sRGB

float linearToSrgb(float linear) {
    // IEC 61966-2-1. Outside [0, 1] the linear segment continues below 0 and the power segment
    // above 1, so differences in over-bright colour stay visible; encoders clamp first.
    if (linear <= 0.0031308f) return 12.92f * linear;
    return 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
}

float srgbToLinear(float srgb) {
    if (srgb <= 0.04045f) return srgb / 12.92f;
    return std::pow((srgb + 0.055f) / 1.055f, 2.4f);
}

// ---------------------------------------------------------------------------------------------
// Files

namespace {

constexpr std::string_view kMetadataPrefix = "stencilref:";
/// Rows converted per call to OpenImageIO, so the interleaved copy of a 16384² image with many
/// AOVs never costs as much memory as the image itself.
constexpr std::size_t kStripBytes = std::size_t(64) << 20;
/// Reading uses smaller strips: OpenEXR decodes straight into a strip that stays in cache, and
/// the reader's peak memory stays near the image's own. A 3840×2160 RGBA float EXR read in 64 MiB
/// strips took 4.9 s and peaked at 389 MB; in 4 MiB strips 3.4 s and 268 MB (the image is 126 MB;
/// shared 2-core machine).
constexpr std::size_t kReadStripBytes = std::size_t(4) << 20;

enum class Format { Exr, Png };

std::string lowerExtension(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

Format formatFor(const std::filesystem::path& path) {
    const std::string ext = lowerExtension(path);
    if (ext == ".exr") return Format::Exr;
    if (ext == ".png") return Format::Png;
    if (ext.empty())
        throw Error(path.string(),
                    "no file extension to tell the image format by (supported: "
                    ".exr, .png)");
    throw Error(path.string(),
                fmt::format("unsupported image format '{}' (supported: .exr, .png)", ext));
}

std::size_t rowsPerStrip(const Image& image, std::size_t bytesPerPixel,
                         std::size_t stripBytes = kStripBytes) {
    const std::size_t rowBytes =
        std::max<std::size_t>(1, std::size_t(image.width()) * bytesPerPixel);
    return std::clamp<std::size_t>(stripBytes / rowBytes, 1, std::size_t(image.height()));
}

/// OpenImageIO's text for the last failure of `io` (or the global one), never empty, on one
/// line: OpenImageIO gathers one line per report ("PNG read error: IDAT: CRC error", then "PNG
/// library error"); they are joined with "; ", leaving out a line another one already holds.
template <typename IO>
std::string oiioError(IO* io) {
    std::string text = io ? io->geterror() : std::string();
    if (text.empty()) text = OIIO::geterror();
    std::vector<std::string> lines;
    for (std::size_t start = 0; start <= text.size();) {
        const std::size_t end = std::min(text.find('\n', start), text.size());
        std::string line = text.substr(start, end - start);
        while (!line.empty() && (line.back() == ' ' || line.back() == '\r')) line.pop_back();
        if (!line.empty()) lines.push_back(std::move(line));
        start = end + 1;
    }
    std::string joined;
    for (std::size_t i = 0; i < lines.size(); ++i) {
        bool heldElsewhere = false;
        for (std::size_t k = 0; k < lines.size() && !heldElsewhere; ++k)
            heldElsewhere = k != i && (lines[k].find(lines[i]) != std::string::npos &&
                                       (lines[k] != lines[i] || k < i));
        if (heldElsewhere) continue;
        if (!joined.empty()) joined += "; ";
        joined += lines[i];
    }
    return joined.empty() ? std::string("unknown OpenImageIO error") : joined;
}

/// Whether `path` starts with PNG's signature. Only then does libpng run: OpenImageIO's PNG
/// reader compares the signature before it creates libpng's state, whatever the file's name.
bool hasPngSignature(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    char bytes[8] = {};
    in.read(bytes, sizeof bytes);
    return in.gcount() == sizeof bytes && std::memcmp(bytes, "\x89PNG\r\n\x1a\n", 8) == 0;
}

/// While one exists (and `active`), stderr (file descriptor 2) goes to /dev/null.
///
/// libpng prints `libpng error: ...` on stderr for every fatal error of a PNG it reads or
/// writes: OpenImageIO's PNG plugin installs an error handler that records the message and
/// returns, and whenever a handler returns libpng prints through its default handler before it
/// gives up. Nothing in OpenImageIO's options or libpng's API reaches that print, and the
/// message it holds comes back through OpenImageIO's geterror() into our one error line anyway
/// (its warnings go to a handler that drops them). So, as the last resort, calls into
/// OpenImageIO on a PNG run with stderr pointed elsewhere. A count under a mutex lets calls on
/// several threads (validate's jobs) overlap: the first one in redirects, the last one out
/// restores. Only PNG calls do it; nothing of ours prints to stderr inside them.
class QuietStderr {
public:
    explicit QuietStderr(bool active) : m_active(active) {
        if (!m_active) return;
        const std::lock_guard lock(state().mutex);
        if (state().depth++ > 0) return;
        std::fflush(stderr);
        state().saved = ::fcntl(STDERR_FILENO, F_DUPFD_CLOEXEC, 0);
        const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
        if (state().saved >= 0 && null >= 0) ::dup2(null, STDERR_FILENO);
        if (null >= 0) ::close(null);
    }
    ~QuietStderr() {
        if (!m_active) return;
        const std::lock_guard lock(state().mutex);
        if (--state().depth > 0) return;
        std::fflush(stderr);
        if (state().saved >= 0) {
            ::dup2(state().saved, STDERR_FILENO);
            ::close(state().saved);
        }
        state().saved = -1;
    }
    QuietStderr(const QuietStderr&) = delete;
    QuietStderr& operator=(const QuietStderr&) = delete;

private:
    struct State {
        std::mutex mutex;
        int depth = 0;   ///< QuietStderr objects alive
        int saved = -1;  ///< the real stderr while depth > 0
    };
    static State& state() {
        static State s;
        return s;
    }
    bool m_active;
};

/// Writes every channel as 32-bit float, zip-compressed (lossless and deterministic), with the
/// metadata as string attributes "stencilref:<key>". `name` is the file OpenImageIO opens (the
/// temporary one); errors name `file`, the one the caller asked for.
void writeExr(const Image& image, OIIO::ImageOutput& out, const std::string& name,
              const std::string& file) {
    const std::vector<std::string>& names = image.channelNames();
    const std::size_t channels = names.size();
    OIIO::ImageSpec spec(image.width(), image.height(), int(channels), OIIO::TypeDesc::FLOAT);
    spec.channelnames = names;
    spec.alpha_channel = 3;
    spec.z_channel = -1;
    spec.attribute("compression", "zip");
    // OpenImageIO stamps the EXR with the current time (capDate) unless DateTime is given; an
    // empty one keeps the same image writing the same bytes.
    spec.attribute("DateTime", "");
    for (const auto& [key, value] : image.metadata()) {
        // OpenImageIO drops empty string attributes when it reads a file, so an empty value
        // is not written either: what is in the file is exactly what reads back.
        if (!value.empty()) spec.attribute(std::string(kMetadataPrefix) + key, value);
    }
    if (!out.open(name, spec)) throw Error(file, "cannot write EXR: " + oiioError(&out));

    const std::size_t width = std::size_t(image.width());
    const std::size_t strip = rowsPerStrip(image, channels * sizeof(float));
    std::vector<float> interleaved(strip * width * channels);
    for (std::size_t y0 = 0; y0 < std::size_t(image.height()); y0 += strip) {
        const std::size_t y1 = std::min(y0 + strip, std::size_t(image.height()));
        for (std::size_t c = 0; c < channels; ++c) {
            const std::span<const float> plane = image.channel(c);
            for (std::size_t i = y0 * width, j = c; i < y1 * width; ++i, j += channels)
                interleaved[j] = plane[i];
        }
        if (!out.write_scanlines(int(y0), int(y1), 0, OIIO::TypeDesc::FLOAT, interleaved.data()))
            throw Error(file, "cannot write EXR: " + oiioError(&out));
    }
}

/// Opens `out` for an 8-bit sRGB PNG of R, G, B.
void openPng(OIIO::ImageOutput& out, int width, int height, const std::string& name,
             const std::string& file) {
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    if (!out.open(name, spec)) throw Error(file, "cannot write PNG: " + oiioError(&out));
}

/// Writes R, G, B as sRGB 8-bit: clamped to [0, 1] (NaN as 0), encoded, rounded to nearest.
void writePng(const Image& image, OIIO::ImageOutput& out, const std::string& name,
              const std::string& file) {
    openPng(out, image.width(), image.height(), name, file);
    const std::size_t width = std::size_t(image.width());
    const std::size_t strip = rowsPerStrip(image, 3);
    std::vector<unsigned char> bytes(strip * width * 3);
    for (std::size_t y0 = 0; y0 < std::size_t(image.height()); y0 += strip) {
        const std::size_t y1 = std::min(y0 + strip, std::size_t(image.height()));
        for (std::size_t c = 0; c < 3; ++c) {
            const std::span<const float> plane = image.channel(c);
            for (std::size_t i = y0 * width, j = c; i < y1 * width; ++i, j += 3)
                bytes[j] = linearToSrgb8(plane[i]);
        }
        if (!out.write_scanlines(int(y0), int(y1), 0, OIIO::TypeDesc::UINT8, bytes.data()))
            throw Error(file, "cannot write PNG: " + oiioError(&out));
    }
}

void writePng(const DisplayImage& image, OIIO::ImageOutput& out, const std::string& name,
              const std::string& file) {
    openPng(out, image.width(), image.height(), name, file);
    if (!out.write_scanlines(0, image.height(), 0, OIIO::TypeDesc::UINT8, image.data()))
        throw Error(file, "cannot write PNG: " + oiioError(&out));
}

/// Stages a width × height image at `path`: `write(out, name)` opens `out` on the temporary file
/// `name` and writes the pixels; `png` says whether libpng will be speaking (QuietStderr).
template <class Write>
void stagePixels(OutputSet& outputs, const std::filesystem::path& path, int width, int height,
                 bool png, const Write& write) {
    const std::string file = path.string();
    if (width <= 0 || height <= 0)
        throw Error(file, fmt::format("cannot write an empty {}×{} image", width, height));

    outputs.stage(path, [&](const std::filesystem::path& temporary) {
        const QuietStderr quiet(png);  // declared first: ends after close()
        // Closed (end of scope) before the rename: the file is complete only after close().
        std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(temporary.string());
        if (!out)
            throw Error(file,
                        "cannot create an image writer: " + oiioError<OIIO::ImageOutput>(nullptr));
        write(*out, temporary.string());
        if (!out->close()) throw Error(file, "cannot finish writing: " + oiioError(out.get()));
    });
}

/// A DisplayImage is written as PNG only.
void checkDisplayOutput(const std::filesystem::path& path) {
    if (formatFor(path) != Format::Png)
        throw Error(path.string(), "an 8-bit picture is written as PNG only (.png)");
}

}  // namespace

void checkImageOutput(const std::filesystem::path& path) { (void)formatFor(path); }

DisplayImage::DisplayImage(int width, int height)
    : m_width(width), m_height(height), m_bytes(3 * pixelCount()) {
    STENCILREF_CHECK_LE(0, width);
    STENCILREF_CHECK_LE(0, height);
}

void stageImage(OutputSet& outputs, const Image& image, const std::filesystem::path& path) {
    const Format format = formatFor(path);
    stagePixels(outputs, path, image.width(), image.height(), format == Format::Png,
                [&](OIIO::ImageOutput& out, const std::string& name) {
                    if (format == Format::Exr)
                        writeExr(image, out, name, path.string());
                    else
                        writePng(image, out, name, path.string());
                });
}

void stageImage(OutputSet& outputs, const DisplayImage& image, const std::filesystem::path& path) {
    checkDisplayOutput(path);
    stagePixels(outputs, path, image.width(), image.height(), true,
                [&](OIIO::ImageOutput& out, const std::string& name) {
                    writePng(image, out, name, path.string());
                });
}

namespace {

/// writeImage: one output, all or nothing, its format checked (`check`) before anything else.
template <class AnyImage>
void writeOne(const AnyImage& image, const std::filesystem::path& path,
              void (*check)(const std::filesystem::path&)) {
    check(path);
    OutputSet outputs;
    outputs.add(path);
    stageImage(outputs, image, path);
    outputs.commit();
}

}  // namespace

void writeImage(const DisplayImage& image, const std::filesystem::path& path) {
    writeOne(image, path, checkDisplayOutput);
}

void writeImage(const Image& image, const std::filesystem::path& path) {
    writeOne(image, path, checkImageOutput);
}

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

/// Checks the attribute sizes of an OpenEXR file's headers against the file's size, before
/// OpenEXR reads them: it allocates the size an attribute declares before reading its value, so
/// a 10 KB file declaring a 1.3 GB attribute cost an allocation of 1.3 GB per open (ten seconds
/// under AddressSanitizer; found by fuzzing). The layout is the OpenEXR file format's: magic
/// number, version and flags (bit 12: multi-part), then per header `name\0 type\0 int32 size
/// value` until an empty name, multi-part headers ending with one more empty name. Each value
/// must take exactly the size it declares when read as OpenEXR reads it (exrValueBytes), or
/// OpenEXR would read the rest of the header out of step with this walk. Files of another
/// format, and headers this cannot follow, are left to OpenImageIO to judge.
void checkExrAttributeSizes(const std::filesystem::path& path, const std::string& file,
                            const char* what) {
    std::ifstream in(path, std::ios::binary);
    unsigned char start[8] = {};
    constexpr unsigned char kMagic[4] = {0x76, 0x2f, 0x31, 0x01};
    if (!in.read(reinterpret_cast<char*>(start), 8) || std::memcmp(start, kMagic, 4) != 0) return;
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

/// Opens a regular image file for reading; throws stencilref::Error naming it and `what`.
std::unique_ptr<OIIO::ImageInput> openImageFile(const std::filesystem::path& path,
                                                const char* what) {
    const std::string file = path.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw Error(file, fmt::format("cannot read {}: {}", what,
                                      std::filesystem::exists(path, ec) ? "not a regular file"
                                                                        : "no such file"));
    checkExrAttributeSizes(path, file, what);
    const QuietStderr quiet(hasPngSignature(path));
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(file);
    if (!in)
        throw Error(file,
                    fmt::format("cannot read {}: {}", what, oiioError<OIIO::ImageInput>(nullptr)));
    return in;
}

}  // namespace

ImageHeader readImageHeader(const std::filesystem::path& path, const char* what) {
    std::unique_ptr<OIIO::ImageInput> in = openImageFile(path, what);
    const OIIO::ImageSpec& spec = in->spec();
    const ImageHeader header{spec.width, spec.height, spec.nchannels};
    const QuietStderr quiet(in->format_name() == std::string("png"));
    in.reset();
    return header;
}

struct ImageReader::Impl {
    std::string file;
    const char* what = "image";
    std::unique_ptr<OIIO::ImageInput> in;
    OIIO::ImageSpec spec;
    std::vector<std::string> channels;              ///< in Image order
    std::vector<std::vector<std::size_t>> targets;  ///< file channel → Image channels
    std::map<std::string, std::string> metadata;
    bool decodeSrgb = false;
    /// OpenEXR files are decoded by OpenEXR itself straight into the planes, through a frame
    /// buffer of one slice per channel: its threads decode and write whole chunks at once.
    /// Through OpenImageIO's interleaved strips (which ended inside OpenEXR's 16-row chunks,
    /// decoding those twice), then copied into planes on one thread, the bench reference
    /// (3840×2160, 14 float channels, zip) took 1.6 to 1.9 s to read; this way 1.0 to 1.2 s.
    std::unique_ptr<Imf::InputFile> exr;
    bool png = false;  ///< read through libpng (QuietStderr around every call)
    /// Other formats are read through OpenImageIO in strips of interleaved channels, which are
    /// copied into the planes.
    std::vector<float> interleaved;  ///< one strip of the file's channels
    /// The same strip in the file's own type, for files of one channel type other than float
    /// (8- and 16-bit PNGs), converted to float here.
    std::vector<unsigned char> native;

    ~Impl() {
        const QuietStderr quiet(png);
        in.reset();
    }

    [[noreturn]] void fail(const std::string& why) const {
        throw Error(file, fmt::format("cannot read {}: {}", what, why));
    }

    /// Rows y .. y + rows − 1 of an OpenEXR file into the first `rows` rows of `band`.
    void readExr(int y, int rows, Image& band) {
        const int fileY = spec.y + y;
        const Imath::V2i origin(spec.x, fileY);
        Imf::FrameBuffer frame;
        for (std::size_t c = 0; c < targets.size(); ++c)
            frame.insert(
                spec.channel_name(int(c)),
                Imf::Slice::Make(Imf::FLOAT, band.channel(targets[c][0]).data(), origin, spec.width,
                                 rows, sizeof(float), std::size_t(spec.width) * sizeof(float)));
        try {
            exr->setFrameBuffer(frame);
            exr->readPixels(fileY, fileY + rows - 1);
        } catch (const std::exception& e) {  // Iex's exceptions and std::bad_alloc
            fail(e.what());
        }
        const std::size_t count = std::size_t(rows) * std::size_t(spec.width);
        for (std::size_t c = 0; c < targets.size(); ++c)  // a grey file's Y: R, then G and B
            for (std::size_t k = 1; k < targets[c].size(); ++k)
                std::copy_n(band.channel(targets[c][0]).begin(), count,
                            band.channel(targets[c][k]).begin());
    }
};

ImageReader::ImageReader(const std::filesystem::path& path, int maxSide, const char* what)
    : m_impl(std::make_unique<Impl>()) {
    Impl& r = *m_impl;
    r.file = path.string();
    r.what = what;
    r.in = openImageFile(path, what);
    r.png = r.in->format_name() == std::string("png");
    r.spec = r.in->spec();
    const OIIO::ImageSpec& spec = r.spec;
    if (spec.depth > 1 || spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
        r.fail(fmt::format("unsupported size {}×{}×{} with {} channels", spec.width, spec.height,
                           spec.depth, spec.nchannels));
    if (spec.width > maxSide || spec.height > maxSide)
        r.fail(fmt::format("{}×{} pixels, at most {} a side", spec.width, spec.height, maxSide));
    // The rows are read by their file coordinates, y + row: the data window must not overflow.
    if (spec.y > std::numeric_limits<int>::max() - spec.height)
        r.fail(
            fmt::format("data window starts at row {}, past the last row a file can have", spec.y));

    // Where each channel of the file goes: R, G, B, A keep slots 0..3; a grey file ("Y")
    // fills R, G and B; every other channel follows in byte-wise name order, which is the order
    // OpenEXR stores channels in and so does not depend on how OpenImageIO sorts them.
    const std::size_t fileChannels = std::size_t(spec.nchannels);
    std::vector<std::string> names(fileChannels);
    for (std::size_t c = 0; c < fileChannels; ++c) names[c] = spec.channel_name(int(c));
    const bool hasRgb = std::find(names.begin(), names.end(), "R") != names.end();
    std::vector<std::string> extras;
    for (const std::string& name : names) {
        const bool colour = name == "R" || name == "G" || name == "B" || name == "A";
        if (!colour && !(name == "Y" && !hasRgb)) extras.push_back(name);
    }
    std::sort(extras.begin(), extras.end());
    if (std::adjacent_find(extras.begin(), extras.end()) != extras.end())
        r.fail("two channels have the same name");
    r.channels.assign(std::begin(Image::kColourChannels), std::end(Image::kColourChannels));
    r.channels.insert(r.channels.end(), extras.begin(), extras.end());
    r.targets.resize(fileChannels);
    for (std::size_t c = 0; c < fileChannels; ++c) {
        if (names[c] == "Y" && !hasRgb)
            r.targets[c] = {0, 1, 2};
        else
            r.targets[c] = {std::size_t(std::find(r.channels.begin(), r.channels.end(), names[c]) -
                                        r.channels.begin())};
    }

    // 8- and 16-bit files (PNG textures) hold sRGB colour; float files (EXR) hold linear values.
    const bool exr = r.in->format_name() == std::string("openexr");
    r.decodeSrgb = !spec.format.is_floating_point() && !exr;

    for (const OIIO::ParamValue& attribute : spec.extra_attribs) {
        const std::string name = attribute.name().string();
        if (name.size() > kMetadataPrefix.size() && name.starts_with(kMetadataPrefix) &&
            attribute.type() == OIIO::TypeString)
            r.metadata[name.substr(kMetadataPrefix.size())] = attribute.get_string();
    }

    if (exr) {
        // OpenImageIO has given the header; OpenEXR reads the pixels. One open file is enough.
        r.in.reset();
        try {
            r.exr = std::make_unique<Imf::InputFile>(r.file.c_str());
        } catch (const std::exception& e) {
            r.fail(e.what());
        }
    }
}

ImageReader::~ImageReader() = default;

int ImageReader::width() const { return m_impl->spec.width; }
int ImageReader::height() const { return m_impl->spec.height; }
const std::vector<std::string>& ImageReader::channelNames() const { return m_impl->channels; }
const std::map<std::string, std::string>& ImageReader::metadata() const { return m_impl->metadata; }

Image ImageReader::makeBand(int rows) const {
    Image band(width(), std::clamp(rows, 1, height()));
    for (std::size_t c = 4; c < m_impl->channels.size(); ++c) band.addChannel(m_impl->channels[c]);
    return band;
}

int ImageReader::readRows(int y, Image& band) {
    Impl& r = *m_impl;
    const OIIO::ImageSpec& spec = r.spec;
    STENCILREF_CHECK_EQ(band.width(), spec.width);
    STENCILREF_CHECK_EQ(band.channelNames().size(), r.channels.size());
    STENCILREF_CHECK(y >= 0 && y < spec.height);
    const int rows = std::min(band.height(), spec.height - y);
    if (r.exr) {
        r.readExr(y, rows, band);
        return rows;
    }
    const std::size_t fileChannels = std::size_t(spec.nchannels);
    const std::size_t width = std::size_t(spec.width);
    const std::size_t strip = rowsPerStrip(band, fileChannels * sizeof(float), kReadStripBytes);
    r.interleaved.resize(strip * width * fileChannels);
    // A file whose channels share one type other than float (8- and 16-bit PNGs) is
    // read in that type too and converted here: asked for float, OpenImageIO's read_scanlines
    // converts through 64 MB of scratch allocated on every call, whatever the rows asked for
    // (under AddressSanitizer reading a 16×12 PNG took a second). Files of mixed channel types
    // are converted by OpenImageIO.
    const bool uniform = spec.channelformats.empty();
    const bool convert = uniform && spec.format != OIIO::TypeDesc::FLOAT;
    if (convert) r.native.resize(r.interleaved.size() * spec.format.size());
    for (std::size_t s0 = 0; s0 < std::size_t(rows); s0 += strip) {
        const std::size_t s1 = std::min(s0 + strip, std::size_t(rows));
        const int fileY = spec.y + y + int(s0);
        const int fileEnd = fileY + int(s1 - s0);
        void* const into = convert ? static_cast<void*>(r.native.data()) : r.interleaved.data();
        bool read = false;
        {
            const QuietStderr quiet(r.png);
            read = r.in->read_scanlines(0, 0, fileY, fileEnd, 0, 0, spec.nchannels,
                                        convert ? OIIO::TypeDesc::UNKNOWN : OIIO::TypeDesc::FLOAT,
                                        into) &&
                   (!convert || OIIO::convert_pixel_values(
                                    spec.format, r.native.data(), OIIO::TypeDesc::FLOAT,
                                    r.interleaved.data(), int((s1 - s0) * width * fileChannels)));
        }
        if (!read) r.fail(oiioError(r.in.get()));
        for (std::size_t c = 0; c < fileChannels; ++c) {
            for (const std::size_t target : r.targets[c]) {
                const std::span<float> plane = band.channel(target);
                const bool srgb = r.decodeSrgb && target < 3;
                for (std::size_t i = s0 * width, j = c; i < s1 * width; ++i, j += fileChannels)
                    plane[i] = srgb ? srgbToLinear(r.interleaved[j]) : r.interleaved[j];
            }
        }
    }
    return rows;
}

Image readImage(const std::filesystem::path& path, int maxSide, const char* what) {
    ImageReader reader(path, maxSide, what);
    Image image = reader.makeBand(reader.height());
    reader.readRows(0, image);
    image.metadata() = reader.metadata();
    return image;
}

}  // namespace stencilref
