#pragma once
/// The stencil rasterizer: the lecture's planar mirrors and planar shadows drawn with the stencil
/// buffer on OSMesa (llvmpipe, or softpipe with GALLIUM_DRIVER=softpipe), OpenGL 3.3 core. Each
/// protection of the technique can be turned off, to show the artifact it prevents
/// (docs/technique.md explains the passes and the protections).
///
/// Conventions (docs/architecture.md, "What both renderers implement"): linear RGB, row 0 of
/// every returned image is the TOP row, pixel (x, y) samples the image point (x + ox, y + oy) for
/// the offsets of scenes::sampleOffsets(spp). The scene's meshes are world space, so W = I and
/// the lecture's World * Reflect * View * Projection is P * V * R here (column vectors).
///
/// The 8 stencil bits (one table, see kStencil* below):
///   bits 0..2  mirror id      1..7  the mirror whose reflection this pixel shows (0: none)
///   bits 3..6  receiver id    1..15 the receiver drawn at this pixel (direct or reflected)
///   bit  7     accept-once    1 once a shadow has darkened this pixel
/// A scene with more than 7 mirrors or 15 receivers is refused with a stencilref::Error.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/aov.h"
#include "core/deadline.h"
#include "core/image.h"
#include "scenes/limits.h"
#include "scenes/scenes.h"

namespace stencilref::raster {

// The stencil bits are the `stencil` AOV's contract, kept in core/aov.h.
using aov::kStencilAcceptOnceBit;
using aov::kStencilMirrorMask;
using aov::kStencilReceiverMask;
using aov::kStencilReceiverShift;
/// The most mirrors the stencil table holds (3 bits of ids).
inline constexpr int kMaxMirrors = aov::kStencilMaxMirrors;
/// The most shadow receivers the stencil table holds (4 bits of ids).
inline constexpr int kMaxReceivers = aov::kStencilMaxReceivers;
/// The most lights the shader takes (its light arrays are this long).
inline constexpr int kMaxLights = 16;

/// One switch per protection of the technique (docs/technique.md, "The protections"); true = the
/// protection is on. The default is the technique complete, the `stencil` variant.
struct Protections {
    bool mirrorStencil = true;    ///< off: the reflection is painted outside the mirror
    bool clipPlane = true;        ///< off: what is behind the mirror appears in it
    bool cullFlip = true;         ///< off: the reflected objects are drawn inside out
    bool depthReset = true;       ///< off: the reflection is hidden behind the mirror's depth
    bool shadowStencil = true;    ///< off: overlapping shadow polygons blend twice (darker)
    bool receiverStencil = true;  ///< off: shadows hang off the receiver's edge
    bool casterClip = true;       ///< off: caster parts below the receiver plane cast false shadows

    /// The `naive` variant: the three stencil protections (mirror mask, accept-once shadow
    /// stencil, receiver confinement) off, everything else on.
    static Protections naive();
    /// The toggles of the protections that are off ("no-mirror-stencil", ...), in table order.
    std::vector<std::string> disabledNames() const;

    /// Equal when every switch is.
    bool operator==(const Protections&) const = default;
};

/// One row of the protection table: the toggle that turns the protection off, what the user
/// sees without it, and its switch in Protections. The CLI's flags, the naive variant and the
/// metadata all come from here.
struct ProtectionInfo {
    const char* toggle;       ///< "no-mirror-stencil", ...
    const char* withoutIt;    ///< the artifact, a sentence for --help
    bool Protections::*flag;  ///< &Protections::mirrorStencil, ...
    bool offInNaive;          ///< one of the three stencil protections the naive variant lacks
};

/// How many protections protectionTable() holds.
inline constexpr std::size_t kProtectionCount = 7;
/// The kProtectionCount protections, in the order of docs/technique.md's table.
std::span<const ProtectionInfo> protectionTable();

/// The name of the variant with every protection on, the technique complete.
inline constexpr const char* kStencilVariant = "stencil";
/// The name of the variant of Protections::naive().
inline constexpr const char* kNaiveVariant = "naive";

/// The name of the variant `protections` make: kStencilVariant when none is off, kNaiveVariant when
/// exactly the three of Protections::naive() are off, else the toggles of those off joined by
/// commas
/// ("no-clip-plane", "no-mirror-stencil,no-cull-flip").
std::string variantName(const Protections& protections);
/// The protections of a variant name, the inverse of variantName: "stencil", "naive", or toggles
/// joined by commas ("no-clip-plane,no-cull-flip"). nullopt for a name that is none of these.
std::optional<Protections> protectionsFromName(std::string_view name);

/// The most sub-pixel bits RasterConfig::subpixelBits emulates: llvmpipe's own precision, so
/// more would change nothing.
inline constexpr int kMaxSubpixelBits = 8;

/// How to rasterize a frame.
struct RasterConfig {
    /// Which protections are on; the variant's name is derived from them (variantName).
    Protections protections;
    int spp = 1;  ///< samples per pixel (scenes::sampleOffsets), 1..scenes::kMaxSpp
    /// Emulates a rasterizer with this many sub-pixel bits (GL_SUBPIXEL_BITS; GL requires at
    /// least 4): the vertex shader rounds every vertex's window position to the nearest
    /// 1/2^bits pixel. 0 (the default) keeps llvmpipe's own 8 bits; 1..kMaxSubpixelBits.
    int subpixelBits = 0;
    /// llvmpipe threads (LP_NUM_THREADS), 0 = Mesa's default (one per core); used by rasterize().
    /// Mesa reads it once per process, when the first context is created: later values have no
    /// effect.
    int threads = 0;
    /// When not empty: colour and stencil PNGs after every pass, for debugging the technique.
    std::filesystem::path dumpPassesDir;
    /// Checked before and after every pass and every sample: once it has passed, render throws
    /// OverTimeError naming the scene file.
    Deadline deadline;
};

/// What the GL context reports about itself.
struct GlInfo {
    std::string renderer;     ///< GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
    std::string version;      ///< GL_VERSION, e.g. "4.5 (Core Profile) Mesa 22.3.6"
    std::string mesaVersion;  ///< parsed from GL_VERSION, e.g. "22.3.6"
    std::string llvmVersion;  ///< parsed from GL_RENDERER, empty for softpipe
};

namespace detail {
class FrameRenderer;
}  // namespace detail

/// A GL context with a scene uploaded, reusable for many frames. The scene must outlive the
/// Rasterizer. Not thread-safe; one Rasterizer per thread at a time (OSMesa's current context is
/// per thread). Throws stencilref::Error when the scene is invalid (scenes::validateScene) or
/// does not fit the stencil table or the shader, when the context cannot be created, or when GL
/// reports an error.
class Rasterizer {
public:
    /// Validates the scene, checks that the frame's buffers fit `memoryLimit`, creates the
    /// OSMesa context (setting LP_NUM_THREADS first when threads > 0) and uploads the meshes
    /// and textures.
    explicit Rasterizer(const scenes::Scene& scene, int threads = 0,
                        std::uint64_t memoryLimit = scenes::defaultMemoryLimit());
    ~Rasterizer();
    Rasterizer(const Rasterizer&) = delete;
    Rasterizer& operator=(const Rasterizer&) = delete;

    /// Renders one frame: colour (linear, A = 1), the AOV channels of core/aov.h and the EXR
    /// metadata of docs/aov.md. Row 0 is the top. Throws stencilref::Error for a config out of
    /// scenes::checkRenderLimits' ranges.
    Image render(const RasterConfig& config);

    /// The context's renderer and version strings.
    const GlInfo& glInfo() const;

private:
    std::unique_ptr<detail::FrameRenderer> m_renderer;
};

/// Renders `scene` once with a fresh Rasterizer of config.threads threads.
Image rasterize(const scenes::Scene& scene, const RasterConfig& config);

}  // namespace stencilref::raster
