#pragma once
/// The float image shared by every module: R, G, B, A plus named extra channels (the AOVs of
/// docs/aov.md) and string metadata. Pixel (x, y) has row 0 at the top of the image, as in every
/// image file stencilref writes. Colour is linear RGB; PNG output is encoded to sRGB 8-bit.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/atomic_file.h"

namespace stencilref {

/// A planar float image. Channel 0..3 are always R, G, B, A; more channels follow by name.
/// Every plane starts on a 64-byte boundary (a cache line), so that a renderer can write whole
/// lines of it with streaming stores.
class Image {
public:
    /// Byte alignment of every plane's first pixel.
    static constexpr std::size_t kPlaneAlignment = 64;

    /// The names of the four colour channels, in order.
    static constexpr const char* kColourChannels[4] = {"R", "G", "B", "A"};

    Image() = default;
    /// A width × height image with R, G, B = 0 and A = 1.
    Image(int width, int height);
    /// A width × height image with R, G, B = `rgb` (linear) and A = 1.
    Image(int width, int height, const std::array<float, 3>& rgb);

    int width() const { return m_width; }
    int height() const { return m_height; }
    std::size_t pixelCount() const { return std::size_t(m_width) * std::size_t(m_height); }

    /// Channel names in storage order: R, G, B, A, then the extra channels as added.
    const std::vector<std::string>& channelNames() const { return m_names; }
    /// The index of channel `name`, or nullopt.
    std::optional<std::size_t> findChannel(const std::string& name) const;
    bool hasChannel(const std::string& name) const { return findChannel(name).has_value(); }
    /// Adds channel `name` filled with `fill` (or returns the existing one) and gives its index.
    std::size_t addChannel(const std::string& name, float fill = 0.0f);

    /// The plane of channel `index`: pixelCount() floats, row 0 at the top.
    std::span<float> channel(std::size_t index);
    std::span<const float> channel(std::size_t index) const;
    /// The plane of channel `name`; throws stencilref::Error when it does not exist.
    std::span<float> channel(const std::string& name);
    std::span<const float> channel(const std::string& name) const;

    /// The value of channel `c` at pixel (x, y), row 0 at the top.
    float& at(std::size_t c, int x, int y) { return m_planes[c][index(x, y)]; }
    float at(std::size_t c, int x, int y) const { return m_planes[c][index(x, y)]; }

    /// String metadata, written to EXR headers (as `stencilref:<key>`) and read back. A key with
    /// an empty value is not stored (OpenImageIO would drop it on reading anyway).
    std::map<std::string, std::string>& metadata() { return m_metadata; }
    const std::map<std::string, std::string>& metadata() const { return m_metadata; }

private:
    std::size_t index(int x, int y) const { return std::size_t(y) * std::size_t(m_width) + x; }

    int m_width = 0;
    int m_height = 0;
    std::vector<std::string> m_names;
    /// Plane memory aligned to kPlaneAlignment. Planes of 1 MiB or more are mapped from the
    /// system and unmapped when freed: glibc kept freed aligned heap blocks of that size, so
    /// rendering image after image grew the peak RSS by over 100 MiB (bench trace).
    static void* allocatePlane(std::size_t bytes);
    static void freePlane(void* plane, std::size_t bytes);
    template <class T>
    struct PlaneAllocator {
        using value_type = T;
        PlaneAllocator() = default;
        template <class U>
        PlaneAllocator(const PlaneAllocator<U>&) {}
        T* allocate(std::size_t n) { return static_cast<T*>(allocatePlane(n * sizeof(T))); }
        void deallocate(T* p, std::size_t n) { freePlane(p, n * sizeof(T)); }
        friend bool operator==(const PlaneAllocator&, const PlaneAllocator&) { return true; }
    };
    std::vector<std::vector<float, PlaneAllocator<float>>> m_planes;
    std::map<std::string, std::string> m_metadata;
};

/// An 8-bit sRGB picture, R, G, B interleaved, row 0 at the top: what a PNG stores. For images
/// made to be looked at rather than measured (compare's maps), whose colours are chosen as 8-bit
/// levels in the first place: built here, they are written as they are, with no float planes
/// to fill and encode.
class DisplayImage {
public:
    using Colour = std::array<std::uint8_t, 3>;

    DisplayImage() = default;
    /// A width × height image, black.
    DisplayImage(int width, int height);

    int width() const { return m_width; }
    int height() const { return m_height; }
    std::size_t pixelCount() const { return std::size_t(m_width) * std::size_t(m_height); }

    /// Pixel `i` (row-major, row 0 at the top).
    void set(std::size_t i, const Colour& rgb) {
        std::copy(rgb.begin(), rgb.end(), m_bytes.begin() + std::ptrdiff_t(3 * i));
    }
    Colour at(int x, int y) const {
        const std::uint8_t* p = &m_bytes[3 * (std::size_t(y) * std::size_t(m_width) + x)];
        return {p[0], p[1], p[2]};
    }
    /// The pixels: pixelCount() × R, G, B.
    const std::uint8_t* data() const { return m_bytes.data(); }

private:
    int m_width = 0;
    int m_height = 0;
    std::vector<std::uint8_t> m_bytes;
};

/// Writes `image` to `path`, choosing the format from the extension: `.exr` keeps every channel
/// as 32-bit float and the metadata; `.png` keeps R, G, B encoded to sRGB 8-bit. The file is
/// written under a temporary name beside `path` and renamed into place, so a failure never
/// leaves a half-written file. Throws stencilref::Error.
void writeImage(const Image& image, const std::filesystem::path& path);

/// Checks that `path` names an image format writeImage writes (`.exr` or `.png`, any case);
/// throws stencilref::Error naming it otherwise. For checking outputs before any work.
void checkImageOutput(const std::filesystem::path& path);

/// Writes `image` as writeImage does, into the temporary file of `path` in `outputs` (added
/// there already): it reaches `path` when the set commits, with the run's other outputs.
void stageImage(OutputSet& outputs, const Image& image, const std::filesystem::path& path);

/// Writes a DisplayImage as a PNG (the one format for it; any other extension is refused),
/// atomically as writeImage does.
void writeImage(const DisplayImage& image, const std::filesystem::path& path);
/// Stages a DisplayImage's PNG in `outputs`, as stageImage does for an Image.
void stageImage(OutputSet& outputs, const DisplayImage& image, const std::filesystem::path& path);

/// The first four bytes of every OpenEXR file (the OpenEXR file-format document).
inline constexpr std::array<unsigned char, 4> kExrMagic = {0x76, 0x2f, 0x31, 0x01};

/// The size of an image file, read from its header without decoding its pixels.
struct ImageHeader {
    int width = 0;
    int height = 0;
    int channels = 0;
};

/// Reads the header of the image file `path`. Throws stencilref::Error ("cannot read <what>").
ImageHeader readImageHeader(const std::filesystem::path& path, const char* what = "image");

/// Reads an EXR (every channel, as float, and the `stencilref:` metadata) or a PNG/other 8-bit
/// file (decoded from sRGB to linear). Channels come back as R, G, B, A (A = 1 when the file has
/// none; a grey file's Y fills R, G and B), then the others sorted byte-wise by name, the order
/// OpenEXR stores them in, whatever order they were written in. A file wider or taller than
/// `maxSide` pixels is refused before its pixels are read. Throws stencilref::Error, whose
/// messages start with "cannot read <what>" (`what` names the file's role: "image", "texture").
Image readImage(const std::filesystem::path& path, int maxSide = std::numeric_limits<int>::max(),
                const char* what = "image");

/// An image file read a band of rows at a time, with readImage's conventions (the channel order,
/// sRGB decoding of 8-bit files, the metadata, the size limit and the error messages), so that a
/// large image need not be held whole. readImage reads through it. Rows are read top to bottom.
class ImageReader {
public:
    /// Opens `path` and reads its header. Throws stencilref::Error ("cannot read <what>: ...").
    explicit ImageReader(const std::filesystem::path& path,
                         int maxSide = std::numeric_limits<int>::max(), const char* what = "image");
    ~ImageReader();
    ImageReader(const ImageReader&) = delete;
    ImageReader& operator=(const ImageReader&) = delete;

    int width() const;
    int height() const;
    /// The channels in Image order: R, G, B, A, then the file's others sorted byte-wise.
    const std::vector<std::string>& channelNames() const;
    /// The `stencilref:` metadata, prefix removed.
    const std::map<std::string, std::string>& metadata() const;
    /// Reads only R, G, B, A and the other channels that `keep` accepts: channelNames(),
    /// makeBand and readRows leave the others out, and no memory is spent on them (a file of
    /// 300 channels costs what its kept ones cost). Before the first makeBand.
    void keepChannels(const std::function<bool(const std::string&)>& keep);
    /// An image of width() × `rows` (at most height()) with channelNames(), to read bands into.
    Image makeBand(int rows) const;
    /// Reads rows y, y + 1, ... into the top rows of `band` (from makeBand) until the band or the
    /// file ends, and gives how many were read. Throws stencilref::Error.
    int readRows(int y, Image& band);

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

/// sRGB transfer function (IEC 61966-2-1), component-wise on [0, 1].
float linearToSrgb(float linear);
/// Inverse of linearToSrgb.
float srgbToLinear(float srgb);
/// The 8-bit sRGB level of a linear value as PNG files store it: clamped to [0, 1] (NaN as 0),
/// encoded, rounded to nearest; exactly lround(linearToSrgb(v) · 255), by a table of the 255
/// values where the level steps up.
unsigned char linearToSrgb8(float linear);

}  // namespace stencilref
