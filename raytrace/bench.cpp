// The benchmark entry points of bench.h (renderTimed is in render.cpp, beside the render it
// times): the bare loop, which runs the tile loop's shared steps (detail/tile_loop.h) with a
// HitSink that writes one float per pixel and nothing else, and the Tracer's build and memory
// figures.

#include <new>
#include <vector>

#include "raytrace/bench.h"
#include "raytrace/detail/bench.h"
#include "raytrace/detail/tile_loop.h"

namespace stencilref::raytrace {
namespace detail {

PhaseSeconds sharePhaseSeconds(const PhaseClock& clock, double wallSeconds) {
    std::uint64_t sum = 0;
    for (int i = 0; i < kPhaseCount; ++i) sum += clock.ticks[i];
    if (sum == 0) return {};
    auto share = [&](int phase) { return wallSeconds * double(clock.ticks[phase]) / double(sum); };
    return {share(kPhasePrimary), share(kPhaseShadow), share(kPhaseReflection),
            share(kPhaseVirtual)};
}

namespace {

/// One pixel's AOVs in the bare loop, an array of them in TileScratch::sinkScratch reset per
/// tile and never read: the bare loop does the renderer's per-tile work so that its figures
/// compare with the renderer's (docs/performance.md, "The bare loop's per-pixel AOVs"); the
/// renderer keeps its AOVs as planes.
struct PixelAovs {
    float mirror = 0.0f;
    float bounces = 0.0f;
    float objectId = 0.0f;
    float receiver = 0.0f;
    float shadow = 0.0f;
    float shadowLayers = 0.0f;
    float z = kInfinity;
};
static_assert(sizeof(PixelAovs) * kTilePixels == kSinkScratchBytes &&
                  alignof(PixelAovs) == alignof(float),
              "the bare loop's AOVs fill the sink's scratch exactly, as measured");

/// Sets the tile's PixelAovs in `scratch` to their initial values.
void resetPixelAovs(TileScratch& scratch) {
    for (int i = 0; i < kTilePixels; ++i)
        new (scratch.sinkScratch + std::size_t(i) * sizeof(PixelAovs)) PixelAovs{};
}

/// The bare loop's HitSink: no shading, no colours, no AOVs; the pixel's last float is the
/// miss (0), the unshadowed surface's t, or the shadow ray's occlusion (0 or 1).
class BareSink {
public:
    BareSink(const PathSteps& steps, TileScratch& scratch) : m_steps(steps), m_scratch(scratch) {}

    void prepareHits(const Path* /*paths*/, int /*n*/, int /*maxDepth*/) {}
    void endAtBackground(const Path& p) { m_scratch.sampleColour[0][p.pixel] = 0.0f; }
    void visitHit(int /*i*/, const Path& /*p*/, const ObjectInfo& /*object*/) {}
    void reflect(int /*i*/, const Path& /*p*/, const ObjectInfo& /*object*/, Path& /*next*/) {}
    void endAtSurface(int /*i*/, const Path& /*p*/, unsigned /*geomID*/,
                      const ObjectInfo& /*object*/, float /*t*/) {}
    void queueShadow(int k, int /*i*/, const Path& p) {
        m_scratch.pending[k] = {p.pixel, false, glm::vec3(0.0f)};
    }
    void addUnshadowed(int /*i*/, const Path& p, float t) {
        m_scratch.sampleColour[0][p.pixel] = t;
    }
    void resolveShadows(int count) {
        for (int k = 0; k < count; ++k)
            m_scratch.sampleColour[0][m_scratch.pending[k].pixel] =
                m_steps.occluded(m_scratch, k) ? 1.0f : 0.0f;
    }

private:
    const PathSteps& m_steps;
    TileScratch& m_scratch;
};
static_assert(HitSink<BareSink>);

/// The bare loop's tile pairs: the renderer's samples and paths, one float per pixel out.
class BareTracer {
public:
    BareTracer(const TracerState& state, const TraceConfig& config, float* pixels)
        : m_steps(state, config),
          m_camera(state.scene->camera),
          m_maxDepth(config.maxDepth),
          m_offsets(scenes::sampleOffsets(config.spp)),
          m_aovSample(findCentreSample(m_offsets)),
          m_pixels(pixels) {}

    void tracePair(int px, int ty, TileScratch& scratch, RayCounts& rays, PhaseClock& clock) const {
        forEachTileOfPair(m_camera, px, ty,
                          [&](int tx, int y) { traceTile(tx, y, scratch, rays, clock); });
    }

private:
    void traceTile(int tx, int ty, TileScratch& scratch, RayCounts& rays, PhaseClock& clock) const {
        const TileRegion region = tileRegion(m_camera, tx, ty);
        // The renderer's per-tile resets, kept so that the bare loop's work stays as measured.
        for (float* plane : scratch.colourPlanes) fillHalf(plane, region.half, 0.0f);
        resetPixelAovs(scratch);
        BareSink sink(m_steps, scratch);
        forEachSample(m_offsets, m_aovSample,
                      [&](glm::vec2 offset, bool colourSample, bool aovSample) {
                          for (float* plane : scratch.sampleColour)
                              fillHalf(plane, region.half, 0.0f);
                          fillHalf(scratch.aovPath, region.half, aovSample);
                          const int n = m_steps.makeCameraPaths(scratch, region, offset);
                          m_steps.tracePaths(scratch, n, m_maxDepth, RTC_INVALID_GEOMETRY_ID, false,
                                             sink, rays, clock);
                          if (colourSample)
                              addHalf(scratch.colourPlanes, scratch.sampleColour, region.half);
                      });
        for (int row = 0; row < region.h; ++row) {
            const std::size_t first =
                std::size_t(region.y0 + row) * std::size_t(m_camera.width) + std::size_t(region.x0);
            for (int col = 0; col < region.w; ++col)
                m_pixels[first + std::size_t(col)] =
                    scratch.colourPlanes[0][pairPixel(region.half, col, row)];
        }
    }

    PathSteps m_steps;
    const scenes::Camera& m_camera;
    int m_maxDepth;
    std::vector<glm::vec2> m_offsets;
    int m_aovSample;
    float* m_pixels;
};

}  // namespace
}  // namespace detail

TimedRun traceBare(const Tracer& tracer, const TraceConfig& config) {
    using namespace detail;
    validateConfig(config);
    const TracerState& state = tracerState(tracer);
    const scenes::Camera& camera = state.scene->camera;
    std::vector<float> pixels(std::size_t(camera.width) * std::size_t(camera.height), 0.0f);
    const BareTracer bare(state, config, pixels.data());
    const TileRun run =
        runTilePairs(state, config.threads, true, {},
                     [&](int px, int ty, TileScratch& scratch, RayCounts& rays, PhaseClock& clock) {
                         bare.tracePair(px, ty, scratch, rays, clock);
                     });
    state.device.throwIfError("tracing");
    return {statsOf(state, run), sharePhaseSeconds(run.clock, run.seconds)};
}

double buildSeconds(const Tracer& tracer) { return detail::tracerState(tracer).buildSeconds; }
std::size_t embreeBytes(const Tracer& tracer) { return detail::tracerState(tracer).device.bytes(); }
std::size_t embreePeakBytes(const Tracer& tracer) {
    return detail::tracerState(tracer).device.peakBytes();
}

}  // namespace stencilref::raytrace
