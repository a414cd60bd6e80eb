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

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDoubleAttribute.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sys/mman.h>

#include "core/aov.h"
#include "core/atomic_file.h"
#include "core/detail/exr_attributes.h"
#include "core/detail/exr_file.h"
#include "core/detail/oiio_plugin.h"
#include "core/detail/png_file.h"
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
//
// EXR and PNG are written through OpenEXR and libpng directly (core/detail/exr_file.h,
// png_file.h), and read through them when they can give what OpenImageIO gave; every other file,
// and every file they fail on, is read through OpenImageIO in its plugin
// (core/detail/oiio_plugin.h), which keeps its values, metadata and messages.

namespace {

/// Rows converted per strip when a PNG is encoded, so the copy of a 16384² image never costs as
/// much memory as the image itself.
constexpr std::size_t kStripBytes = std::size_t(64) << 20;
/// Reading uses smaller strips: the strip stays in cache, and the reader's peak memory stays
/// near the image's own. A 3840×2160 RGBA float EXR read in 64 MiB strips took 4.9 s and peaked
/// at 389 MB; in 4 MiB strips 3.4 s and 268 MB (the image is 126 MB; shared 2-core machine).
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

/// Writes R, G, B as sRGB 8-bit: clamped to [0, 1] (NaN as 0), encoded, rounded to nearest.
void writePng(const Image& image, const std::filesystem::path& temporary, const std::string& file) {
    const std::size_t width = std::size_t(image.width());
    const std::span<const float> planes[3] = {image.channel(0), image.channel(1), image.channel(2)};
    detail::writePng(temporary, file, image.width(), image.height(), [&](int y, std::uint8_t* row) {
        const std::size_t start = std::size_t(y) * width;
        for (std::size_t x = 0; x < width; ++x)
            for (std::size_t c = 0; c < 3; ++c)
                row[3 * x + c] = linearToSrgb8(planes[c][start + x]);
    });
}

void writePng(const DisplayImage& image, const std::filesystem::path& temporary,
              const std::string& file) {
    const std::size_t rowBytes = 3 * std::size_t(image.width());
    detail::writePng(temporary, file, image.width(), image.height(), [&](int y, std::uint8_t* row) {
        std::copy_n(image.data() + std::size_t(y) * rowBytes, rowBytes, row);
    });
}

/// Stages a width × height image at `path`: `write(temporary)` writes the file.
template <class Write>
void stagePixels(OutputSet& outputs, const std::filesystem::path& path, int width, int height,
                 const Write& write) {
    const std::string file = path.string();
    if (width <= 0 || height <= 0)
        throw Error(file, fmt::format("cannot write an empty {}×{} image", width, height));
    outputs.stage(path, [&](const std::filesystem::path& temporary) { write(temporary); });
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
    stagePixels(outputs, path, image.width(), image.height(),
                [&](const std::filesystem::path& temporary) {
                    if (format == Format::Exr)
                        detail::writeExr(image, temporary, path.string());
                    else
                        writePng(image, temporary, path.string());
                });
}

void stageImage(OutputSet& outputs, const DisplayImage& image, const std::filesystem::path& path) {
    checkDisplayOutput(path);
    stagePixels(
        outputs, path, image.width(), image.height(),
        [&](const std::filesystem::path& temporary) { writePng(image, temporary, path.string()); });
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

// ---------------------------------------------------------------------------------------------
// Reading

namespace {

/// The header of a file being read, whichever library opened it.
struct FileHeader {
    int x = 0, y = 0, width = 0, height = 0, depth = 1;
    std::vector<std::string> channels;  ///< in the file's order
    bool floatingPoint = false;
    bool exr = false;
    std::map<std::string, std::string> strings;  ///< string attributes, by name
    /// Scalar int, float and double attributes as text (the shortest that reads back), by name.
    std::map<std::string, std::string> numbers;
    /// The type of every other attribute, by name.
    std::map<std::string, std::string> otherTypes;
};

/// The first 8 bytes of `path` (zeros where it is shorter).
std::array<unsigned char, 8> fileStart(const std::filesystem::path& path) {
    std::array<unsigned char, 8> start{};
    std::ifstream in(path, std::ios::binary);
    in.read(reinterpret_cast<char*>(start.data()), std::streamsize(start.size()));
    return start;
}

/// The header of an OpenEXR file opened by OpenEXR. Its "string" attributes are what
/// OpenImageIO gives as string attributes.
FileHeader exrHeader(const Imf::InputFile& in) {
    const Imf::Header& h = in.header();
    FileHeader header;
    const Imath::Box2i& window = h.dataWindow();
    header.x = window.min.x;
    header.y = window.min.y;
    header.width = window.max.x - window.min.x + 1;
    header.height = window.max.y - window.min.y + 1;
    for (auto c = h.channels().begin(); c != h.channels().end(); ++c)
        header.channels.emplace_back(c.name());
    header.floatingPoint = true;
    header.exr = true;
    for (auto a = h.begin(); a != h.end(); ++a) {
        const Imf::Attribute& attribute = a.attribute();
        if (const auto* text = dynamic_cast<const Imf::StringAttribute*>(&attribute))
            header.strings[a.name()] = text->value();
        else if (const auto* i = dynamic_cast<const Imf::IntAttribute*>(&attribute))
            header.numbers[a.name()] = std::to_string(i->value());
        else if (const auto* f = dynamic_cast<const Imf::FloatAttribute*>(&attribute))
            header.numbers[a.name()] = formatNumber(f->value());
        else if (const auto* d = dynamic_cast<const Imf::DoubleAttribute*>(&attribute))
            header.numbers[a.name()] = formatNumber(d->value());
        else
            header.otherTypes[a.name()] = attribute.typeName();
    }
    return header;
}

FileHeader oiioHeader(const detail::OiioInput& in) {
    FileHeader header;
    header.x = in.x;
    header.y = in.y;
    header.width = in.width;
    header.height = in.height;
    header.depth = in.depth;
    header.channels = in.channelNames;
    header.floatingPoint = in.floatingPoint;
    header.exr = in.formatName == "openexr";
    header.strings = in.strings;
    header.numbers = in.numbers;
    header.otherTypes = in.otherTypes;
    return header;
}

FileHeader pngHeader(const detail::PngReader& in) {
    FileHeader header;
    header.x = in.x();
    header.y = in.y();
    header.width = in.width();
    header.height = in.height();
    if (in.channels() == 1)
        header.channels = {"Y"};
    else
        header.channels = {"R", "G", "B"};
    return header;
}

/// An open image file: through OpenEXR or libpng when they read it as OpenImageIO would,
/// through OpenImageIO otherwise.
struct OpenFile {
    std::string file;
    const char* what = "image";
    FileHeader header;
    std::unique_ptr<Imf::InputFile> exr;
    std::unique_ptr<detail::PngReader> png;
    std::unique_ptr<detail::OiioInput> oiio;

    [[noreturn]] void fail(const std::string& why) const {
        throw Error(file, fmt::format("cannot read {}: {}", what, why));
    }

    /// Opens the file through OpenImageIO (which reads its header); throws its error.
    void openWithOiio() {
        std::string error;
        oiio = detail::oiioPlugin().open(file, error);
        if (!oiio) fail(error);
        header = oiioHeader(*oiio);
    }
};

/// Opens a regular image file for reading; throws stencilref::Error naming it and `what`.
void openImageFile(OpenFile& f, const std::filesystem::path& path, const char* what) {
    f.file = path.string();
    f.what = what;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        f.fail(std::filesystem::exists(path, ec) ? "not a regular file" : "no such file");
    detail::checkExrAttributeSizes(path, f.file, what);
    const std::array<unsigned char, 8> start = fileStart(path);
    if (std::memcmp(start.data(), kExrMagic.data(), kExrMagic.size()) == 0) {
        detail::useEveryCoreForExr();
        try {
            f.exr = std::make_unique<Imf::InputFile>(f.file.c_str());
            f.header = exrHeader(*f.exr);
            return;
        } catch (const std::exception&) {  // OpenImageIO's judgement and message, below
            f.exr.reset();
        }
    } else if (detail::isPngSignature(start.data())) {
        f.png = detail::PngReader::open(f.file);
        if (f.png) {
            f.header = pngHeader(*f.png);
            return;
        }
    }
    f.openWithOiio();
}

}  // namespace

ImageHeader readImageHeader(const std::filesystem::path& path, const char* what) {
    OpenFile f;
    openImageFile(f, path, what);
    return ImageHeader{f.header.width, f.header.height, int(f.header.channels.size())};
}

struct ImageReader::Impl {
    OpenFile f;
    std::vector<std::string> channels;              ///< in Image order
    std::vector<std::vector<std::size_t>> targets;  ///< file channel → Image channels
    std::map<std::string, std::string> metadata;
    bool decodeSrgb = false;
    /// Other formats (PNG included) are read in strips of interleaved channels, which are copied
    /// into the planes.
    std::vector<float> interleaved;  ///< one strip of the file's channels

    [[noreturn]] void fail(const std::string& why) const { f.fail(why); }

    /// Where each channel of the file goes: R, G, B, A keep slots 0..3; a grey file ("Y")
    /// fills R, G and B; every other channel that `keep` accepts (all without one) follows in
    /// byte-wise name order, which is the order OpenEXR stores channels in and so does not
    /// depend on how a library sorts them. A channel left out has no target.
    void placeChannels(const std::function<bool(const std::string&)>& keep) {
        const std::vector<std::string>& names = f.header.channels;
        const bool hasRgb = std::find(names.begin(), names.end(), "R") != names.end();
        std::vector<std::string> extras;
        for (const std::string& name : names) {
            const bool colour = name == "R" || name == "G" || name == "B" || name == "A";
            if (!colour && !(name == "Y" && !hasRgb)) extras.push_back(name);
        }
        std::sort(extras.begin(), extras.end());
        if (std::adjacent_find(extras.begin(), extras.end()) != extras.end())
            fail("two channels have the same name");
        if (keep) std::erase_if(extras, [&](const std::string& name) { return !keep(name); });
        channels.assign(std::begin(Image::kColourChannels), std::end(Image::kColourChannels));
        channels.insert(channels.end(), extras.begin(), extras.end());
        targets.assign(names.size(), {});
        for (std::size_t c = 0; c < names.size(); ++c) {
            if (names[c] == "Y" && !hasRgb) {
                targets[c] = {0, 1, 2};
                continue;
            }
            const auto at = std::find(channels.begin(), channels.end(), names[c]);
            if (at != channels.end()) targets[c] = {std::size_t(at - channels.begin())};
        }
    }

    /// OpenEXR files are decoded by OpenEXR itself straight into the planes, through a frame
    /// buffer of one slice per channel: its threads decode and write whole chunks at once.
    /// Through OpenImageIO's interleaved strips (which ended inside OpenEXR's 16-row chunks,
    /// decoding those twice), then copied into planes on one thread, the bench reference
    /// (3840×2160, 14 float channels, zip) took 1.6 to 1.9 s to read; this way 1.0 to 1.2 s.
    /// Rows y .. y + rows − 1 of an OpenEXR file into the first `rows` rows of `band`.
    void readExr(int y, int rows, Image& band) {
        const FileHeader& h = f.header;
        const int fileY = h.y + y;
        const Imath::V2i origin(h.x, fileY);
        Imf::FrameBuffer frame;
        for (std::size_t c = 0; c < targets.size(); ++c)
            if (!targets[c].empty())
                frame.insert(h.channels[c],
                             Imf::Slice::Make(Imf::FLOAT, band.channel(targets[c][0]).data(),
                                              origin, h.width, rows, sizeof(float),
                                              std::size_t(h.width) * sizeof(float)));
        try {
            f.exr->setFrameBuffer(frame);
            f.exr->readPixels(fileY, fileY + rows - 1);
        } catch (const std::exception& e) {  // Iex's exceptions and std::bad_alloc
            fail(e.what());
        }
        const std::size_t count = std::size_t(rows) * std::size_t(h.width);
        for (std::size_t c = 0; c < targets.size(); ++c)  // a grey file's Y: R, then G and B
            for (std::size_t k = 1; k < targets[c].size(); ++k)
                std::copy_n(band.channel(targets[c][0]).begin(), count,
                            band.channel(targets[c][k]).begin());
    }

    /// File rows y0 .. y1 − 1 (file coordinates), interleaved, into `into`.
    void readInterleaved(int y0, int y1, float* into) {
        if (f.png) {
            if (f.png->nextRow() == y0 - f.header.y && f.png->readRows(y1 - y0, into)) return;
            // libpng failed (or the rows are not the next ones): OpenImageIO reads the file,
            // and says what is wrong with it if it finds the same.
            f.png.reset();
            f.openWithOiio();
        }
        std::string error;
        if (!f.oiio->readRows(y0, y1, into, error)) fail(error);
    }
};

ImageReader::ImageReader(const std::filesystem::path& path, int maxSide, const char* what)
    : m_impl(std::make_unique<Impl>()) {
    Impl& r = *m_impl;
    openImageFile(r.f, path, what);
    const FileHeader& h = r.f.header;
    if (h.depth > 1 || h.width <= 0 || h.height <= 0 || h.channels.empty())
        r.fail(fmt::format("unsupported size {}×{}×{} with {} channels", h.width, h.height, h.depth,
                           h.channels.size()));
    if (h.width > maxSide || h.height > maxSide)
        r.fail(fmt::format("{}×{} pixels, at most {} a side", h.width, h.height, maxSide));
    // The rows are read by their file coordinates, y + row: the data window must not overflow.
    if (h.y > std::numeric_limits<int>::max() - h.height)
        r.fail(fmt::format("data window starts at row {}, past the last row a file can have", h.y));

    r.placeChannels({});

    // 8- and 16-bit files (PNG textures) hold sRGB colour; float files (EXR) hold linear values.
    r.decodeSrgb = !h.floatingPoint && !h.exr;

    // The metadata: non-empty string attributes named "stencilref:<key>" (OpenImageIO leaves
    // empty strings out, and so does every path here).
    // A key stored as a number (`oiiotool --attrib stencilref:maxDepth 3` stores an int) is
    // read as its text: compared as if absent, a differing sceneHash or shadowAlpha would pass.
    // A key of any other type cannot be read as text: the file is refused.
    const std::string_view prefix = aov::kMetadataPrefix;
    const auto ours = [&](const std::string& name) {
        return name.size() > prefix.size() && name.starts_with(prefix);
    };
    for (const auto* attributes : {&h.strings, &h.numbers})
        for (const auto& [name, value] : *attributes)
            if (ours(name) && !value.empty()) r.metadata[name.substr(prefix.size())] = value;
    for (const auto& [name, type] : h.otherTypes)
        if (ours(name))
            r.fail(
                fmt::format("its metadata attribute '{}' is of type {}, neither text nor a "
                            "number",
                            name, type));

    if (h.exr && !r.f.exr) {
        // OpenImageIO has given the header; OpenEXR reads the pixels. One open file is enough.
        r.f.oiio.reset();
        detail::useEveryCoreForExr();
        try {
            r.f.exr = std::make_unique<Imf::InputFile>(r.f.file.c_str());
        } catch (const std::exception& e) {
            r.fail(e.what());
        }
    }
    if (r.f.exr) {
        // The image is the display window. A data window elsewhere (a crop, an overscan) would
        // need pixels made up for what it leaves out, and could shift every pixel against the
        // other image: refused. Equal windows at any origin are the whole image.
        const Imath::Box2i& data = r.f.exr->header().dataWindow();
        const Imath::Box2i& display = r.f.exr->header().displayWindow();
        if (data != display) {
            const auto box = [](const Imath::Box2i& b) {
                return fmt::format("({}, {})..({}, {})", b.min.x, b.min.y, b.max.x, b.max.y);
            };
            r.fail(
                fmt::format("its data window {} is not its display window {}: only files whose "
                            "pixels cover the display window exactly are read",
                            box(data), box(display)));
        }
    }
}

ImageReader::~ImageReader() = default;

int ImageReader::width() const { return m_impl->f.header.width; }
int ImageReader::height() const { return m_impl->f.header.height; }
const std::vector<std::string>& ImageReader::channelNames() const { return m_impl->channels; }
const std::map<std::string, std::string>& ImageReader::metadata() const { return m_impl->metadata; }

void ImageReader::keepChannels(const std::function<bool(const std::string&)>& keep) {
    m_impl->placeChannels(keep);
}

Image ImageReader::makeBand(int rows) const {
    Image band(width(), std::clamp(rows, 1, height()));
    for (std::size_t c = 4; c < m_impl->channels.size(); ++c) band.addChannel(m_impl->channels[c]);
    return band;
}

int ImageReader::readRows(int y, Image& band) {
    Impl& r = *m_impl;
    const FileHeader& h = r.f.header;
    STENCILREF_CHECK_EQ(band.width(), h.width);
    STENCILREF_CHECK_EQ(band.channelNames().size(), r.channels.size());
    STENCILREF_CHECK(y >= 0 && y < h.height);
    const int rows = std::min(band.height(), h.height - y);
    if (r.f.exr) {
        r.readExr(y, rows, band);
        return rows;
    }
    const std::size_t fileChannels = h.channels.size();
    const std::size_t width = std::size_t(h.width);
    const std::size_t strip = rowsPerStrip(band, fileChannels * sizeof(float), kReadStripBytes);
    r.interleaved.resize(strip * width * fileChannels);
    for (std::size_t s0 = 0; s0 < std::size_t(rows); s0 += strip) {
        const std::size_t s1 = std::min(s0 + strip, std::size_t(rows));
        const int fileY = h.y + y + int(s0);
        r.readInterleaved(fileY, fileY + int(s1 - s0), r.interleaved.data());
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
