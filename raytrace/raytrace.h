#pragma once
/// The Embree ground-truth renderer: the contract of docs/architecture.md computed exactly.
/// Primary rays through the documented sample points, exact planar mirror reflections up to
/// `maxDepth`, shadow rays from receiver points towards the one shadow light, and the AOVs of
/// docs/aov.md. Conventions: world space as in scenes/ (right-handed, y up), colours linear RGB,
/// pixel (x, y) with row 0 at the top; the result is deterministic (the same bytes for any
/// thread count).
///
/// Decisions this renderer documents (docs/aov.md repeats them):
///  - `shadowLayers` is written only when TraceConfig::layers is on (metadata `layers` = "on");
///    without it the channel is absent, never a 0/1 stand-in, so nobody reads a count from it.
///    The count is the number of distinct caster surfaces along the shadow ray: every hit is
///    collected, de-duplicated per (object, triangle) and hits closer than epsilon() along the
///    ray are merged (a ray through an edge or a face diagonal counts once). Counts saturate at
///    kMaxShadowLayers.
///  - `virtual<id>.R/G/B` (TraceConfig::virtualImages): for every pixel, the camera ray traced
///    in the world reflected about mirror `id`'s plane as if the mirror were infinite (the ray
///    from the reflected eye along the reflected direction), restricted to the part of the
///    world in front of that plane and to [near, far] along the unfolded path — exactly what
///    a rasterizer draws with P·V·R and the clip plane but without the stencil mask. The
///    mirror itself is excluded, other mirrors show their shaded surface (one level), receivers
///    keep their shadows; background where nothing is hit. Averaged over the same samples as
///    the colour.
///  - The ray-origin epsilon is kEpsilonRelative × the diagonal of the scene's bounds (objects,
///    eye and point lights): shadow and reflection rays start at that distance along the ray.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "core/image.h"
#include "scenes/limits.h"
#include "scenes/scenes.h"

namespace stencilref::raytrace {

/// The ray-origin and hit-merging epsilon, relative to the scene's bounding diagonal.
inline constexpr float kEpsilonRelative = 1e-5f;
/// shadowLayers counts at most this many surfaces per shadow ray.
inline constexpr int kMaxShadowLayers = 32;

/// What to render and how.
struct TraceConfig {
    int spp = 1;  ///< samples per pixel, 1..scenes::kMaxSpp (scenes::sampleOffsets)
    /// Mirror reflections allowed, 0..scenes::kMaxMirrorDepth; spent: the mirror shows its surface.
    int maxDepth = 4;
    int threads = 0;      ///< worker threads; 0 = all cores
    bool layers = false;  ///< compute the `shadowLayers` channel (a full hit list per shadow ray)
    bool virtualImages = false;  ///< add `virtual<id>.R/G/B` for every mirror
    /// Refuse to render a frame whose planes would take more than this (scenes/limits.h).
    std::uint64_t memoryLimit = scenes::defaultMemoryLimit();
    /// Called with the finished fraction in [0, 1], never concurrently, non-decreasing, from
    /// whichever thread finished a tile; may be empty.
    std::function<void(float)> progress;
};

/// Rays traced, by kind.
struct RayCounts {
    std::uint64_t primary = 0;  ///< camera rays (every sample, plus the AOV centre sample if extra)
    std::uint64_t shadow = 0;   ///< receiver points towards the shadow light, at any depth
    std::uint64_t reflection = 0;   ///< rays leaving a mirror
    std::uint64_t virtualRays = 0;  ///< camera rays of the virtual<id> images

    std::uint64_t total() const { return primary + shadow + reflection + virtualRays; }
};

/// Figures of one render.
struct TraceStats {
    int width = 0;
    int height = 0;
    int threads = 0;  ///< worker threads used
    RayCounts rays;
    double buildSeconds = 0.0;    ///< building the Embree scene (the Tracer's, once)
    double renderSeconds = 0.0;   ///< wall-clock time of the render, build excluded
    std::size_t embreeBytes = 0;  ///< memory Embree holds (BVH and its vertex copies)

    /// Millions of rays per second over the whole render.
    double mraysPerSecond() const {
        return renderSeconds > 0.0 ? double(rays.total()) / renderSeconds * 1e-6 : 0.0;
    }
};

/// The Embree scene of one stencilref scene, built once and rendered as often as wanted.
/// The scene must outlive the Tracer (its meshes, materials and textures are read in place).
class Tracer;

namespace detail {
struct TracerState;
/// The state of `tracer` (raytrace/detail/embree.h), for the library's own render and bench loops.
const TracerState& tracerState(const Tracer& tracer);
}  // namespace detail

class Tracer {
public:
    /// Validates the scene (scenes::validateScene), then builds the Embree scene (one triangle
    /// geometry per object, geometry id = objectId - 1) with `threads` worker threads (0 = all
    /// cores). Throws stencilref::Error for an invalid scene or when Embree fails.
    explicit Tracer(const scenes::Scene& scene, int threads = 0);
    ~Tracer();
    Tracer(const Tracer&) = delete;
    Tracer& operator=(const Tracer&) = delete;

    /// Renders the colour (R, G, B, A = 1) and the AOVs with the renderer's metadata.
    /// Throws stencilref::Error for a bad config or an Embree failure.
    Image render(const TraceConfig& config, TraceStats* stats = nullptr) const;

    /// The ray-origin epsilon in world units (kEpsilonRelative × the scene's diagonal).
    float epsilon() const;

private:
    /// The Embree scene and the tables the tile loop reads (detail::TracerState), which this
    /// library's own translation units reach through detail::tracerState.
    struct Impl;
    friend const detail::TracerState& detail::tracerState(const Tracer& tracer);
    std::unique_ptr<Impl> m_impl;
};

/// Builds a Tracer and renders once; `stats->buildSeconds` includes the build.
Image trace(const scenes::Scene& scene, const TraceConfig& config, TraceStats* stats = nullptr);

/// Checks a config against scenes::checkRenderLimits (spp 1..kMaxSpp, maxDepth
/// 0..kMaxMirrorDepth, threads >= 0); throws stencilref::Error naming the setting.
void validateConfig(const TraceConfig& config);

/// The Embree version string this library was compiled with, e.g. "3.13.5".
std::string embreeVersion();

}  // namespace stencilref::raytrace
