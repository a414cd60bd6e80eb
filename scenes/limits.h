#pragma once
/// Every limit of the scene model and of the render settings, named once (docs/limits.md lists
/// them for users). The parser, both renderers and the CLI check against these constants.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace stencilref::scenes {

/// The most pixels on a side of an image or a texture.
inline constexpr int kMaxImageSide = 16384;
/// The most samples per pixel (scenes::sampleOffsets, both renderers).
inline constexpr int kMaxSpp = 4096;
/// The most mirror reflections per path of the ray tracer (the rasterizer draws one).
inline constexpr int kMaxMirrorDepth = 64;
/// The largest magnitude of a coordinate, a size or a scale in a scene file.
inline constexpr double kMaxCoordinate = 1e6;
/// The largest linear colour component (albedo, light colour, ambient, background).
inline constexpr double kMaxColour = 1e4;
/// The most divisions on a side of a grid, and segments of a sphere.
inline constexpr int kMaxDivisions = 4096;

/// The largest far / near ratio of a camera. The rasterizer's depth buffer is DEPTH24_STENCIL8,
/// 24-bit fixed point (GL 3.3 core has no glClipControl, so no reversed-Z float buffer): at view
/// depth z it tells apart surfaces about 2^-24 * z^2 / near apart, at the far plane 2^-24 *
/// far / near of the depth. docs/limits.md gives the measurement behind the bound.
inline constexpr double kMaxFarNearRatio = 3e4;
/// Why a camera with these clip depths is refused (far / near beyond kMaxFarNearRatio, allowing
/// for their rounding to float), with the accepted range; nullopt when it is accepted.
std::optional<std::string> farNearRatioProblem(double nearClip, double farClip);

/// The smallest angle one pixel of the camera may span, in radians (2 tan(fov_y / 2) / height).
/// Below it the renderers' float ray directions and vertex transforms, whose rounding is about
/// 1e-7 radians, move a pixel's content by a sizeable part of a pixel, each differently
/// (docs/limits.md gives the measurement).
inline constexpr double kMinPixelAngle = 1e-5;
/// Why a camera of this vertical field of view (degrees) and height (pixels) is refused (a pixel
/// spans less than kMinPixelAngle), with the accepted range; nullopt when it is accepted.
std::optional<std::string> pixelAngleProblem(double fovYDeg, int height);

/// The most worker threads any option (`--threads`, `--jobs`) asks for; 0 there means every
/// core.
inline constexpr int kMaxThreads = 256;

/// The largest scene file read (meshes live in their own files).
inline constexpr unsigned long long kMaxSceneFileBytes = 16ull << 20;

/// The largest OBJ file read.
inline constexpr unsigned long long kMaxObjFileBytes = 1ull << 30;
/// The largest glTF file (.gltf or .glb) a scene's glTF mesh is read from (buffers in other
/// files are read by tinygltf as the glTF names them), and the largest texture file an export
/// embeds.
inline constexpr unsigned long long kMaxGltfFileBytes = 1ull << 30;
/// The most corners of one OBJ face (polygons are triangulated in quadratic time).
inline constexpr std::size_t kMaxFaceCorners = 1024;

/// The memory of one mesh vertex (position, normal, uv) and one triangle (three indices).
inline constexpr std::uint64_t kBytesPerVertex = 32;
inline constexpr std::uint64_t kBytesPerTriangle = 12;

/// The default memory limit of a scene and its renders: three quarters of the machine's
/// physical memory (so that what the machine can hold is admitted, and what it cannot is
/// refused before it is allocated rather than after minutes of swapping).
std::uint64_t defaultMemoryLimit();

/// The memory a scene may take while it is read and rendered, and what was reserved so far.
/// Sizes are estimated before anything is allocated.
class MemoryBudget {
public:
    explicit MemoryBudget(std::uint64_t limit = defaultMemoryLimit()) : m_limit(limit) {}
    /// Reserves `bytes` for `what`, or throws stencilref::Error at `file` / `pointer` giving the
    /// estimate, what was reserved before and the limit.
    void reserve(std::uint64_t bytes, const std::string& file, const std::string& pointer,
                 const std::string& what);
    std::uint64_t limit() const { return m_limit; }
    std::uint64_t reserved() const { return m_reserved; }

private:
    std::uint64_t m_limit;
    std::uint64_t m_reserved = 0;
};

/// "1.5 GiB", "12.0 MiB", "2.5 KiB", "640 bytes": an estimated size for messages.
std::string formatBytes(std::uint64_t bytes);

/// A limit for messages, exactly: "8 GiB", "40 KiB" where a binary unit divides it (as
/// `--memory-limit 8G` wrote it), else "1132863 bytes (1.1 MiB)". Never rounded, so that a
/// message does not show a limit other than the one given.
std::string formatLimitBytes(std::uint64_t bytes);

/// Throws stencilref::Error when a frame of width × height pixels, whose planes and buffers
/// take `bytesPerPixel`, would exceed `memoryLimit`; the message gives `what`, the estimate
/// and the limit. Renderers call it before they allocate a frame.
void checkFrameMemory(int width, int height, std::uint64_t bytesPerPixel, std::uint64_t memoryLimit,
                      const std::string& what);

/// The settings both renderers take, checked alike.
struct RenderLimits {
    int spp = 1;       ///< samples per pixel, 1..kMaxSpp
    int maxDepth = 1;  ///< mirror reflections, 0..kMaxMirrorDepth
    int threads = 0;   ///< worker threads, 0..kMaxThreads (0 = one per core)
};

/// Throws stencilref::Error naming the setting ("samples per pixel", "mirror depth", "threads")
/// and its range when one is out of range. Libraries name settings, not CLI flags.
void checkRenderLimits(const RenderLimits& limits);

}  // namespace stencilref::scenes
