// Tracer::render: the renderer's tile loop (shading, colour sums, AOVs and virtual images) over
// the shared steps of detail/tile_loop.h, and the output channels and metadata of docs/aov.md.
// bench.h's renderTimed is the same render with its phases timed.

#include <cstdint>

#include "core/aov.h"
#include "core/error.h"
#include "raytrace/bench.h"
#include "raytrace/detail/bench.h"
#include "raytrace/detail/shade.h"
#include "raytrace/detail/tile_loop.h"
#include "raytrace/raytrace.h"
#include "scenes/limits.h"

namespace stencilref::raytrace {
namespace detail {
namespace {

/// The image planes a tile pair writes (null where not wanted), which must start out holding
/// their fill values: the background colour, aov::fillValue (writePair skips lines holding
/// them). Row 0 at the top.
struct OutputPlanes {
    int width = 0;
    float* planes[kPairPlanes] = {};  ///< R, G, B, then the AOVs in aov::Aov order
    struct Virtual {
        unsigned geomID;
        float* r;
        float* g;
        float* b;
    };
    std::vector<Virtual> virtuals;
};

/// Adds `colour` to pixel `i` of `planes` (r, g, b planes), as glm::vec3's += does.
void addColour(float (&planes)[3][kPairPixels], int i, const glm::vec3& colour) {
    planes[0][i] += colour.r;
    planes[1][i] += colour.g;
    planes[2][i] += colour.b;
}

/// The AOVs of a pixel whose path ends at the background after `depth` reflections.
void finishBackground(TileScratch& scratch, int pixel, int depth) {
    scratch.aov[planeOf(aov::Aov::Bounces)][pixel] = float(depth);
    scratch.aov[planeOf(aov::Aov::ObjectId)][pixel] = 0.0f;
    scratch.aov[planeOf(aov::Aov::Receiver)][pixel] = 0.0f;
    scratch.aov[planeOf(aov::Aov::Shadow)][pixel] = 0.0f;
    scratch.aov[planeOf(aov::Aov::ShadowLayers)][pixel] = 0.0f;
    scratch.aov[planeOf(aov::Aov::Z)][pixel] = aov::fillValue(aov::Aov::Z);
}

/// The renderer's HitSink: shades a stream's hits, adds each path's contributions to the
/// sample's colour planes and, on the pixels' AOV paths (TileScratch::aovPath), sets the AOVs.
class RenderSink {
public:
    RenderSink(const PathSteps& steps, const HitShader& shader, TileScratch& scratch)
        : m_steps(steps),
          m_shader(shader),
          m_scratch(scratch),
          m_background(steps.state().scene->background),
          m_shadowAlpha(steps.state().shadowAlpha),
          m_epsilon(steps.state().epsilon) {}

    void prepareHits(const Path* paths, int n, int maxDepth) {
        m_shader.shadeHits(m_scratch.rayhits, paths, n, maxDepth, m_scratch.lit);
    }
    void endAtBackground(const Path& p) {
        addColour(m_scratch.sampleColour, p.pixel, p.throughput * m_background);
        if (m_scratch.aovPath[p.pixel]) finishBackground(m_scratch, p.pixel, p.depth);
    }
    void visitHit(int /*i*/, const Path& p, const ObjectInfo& object) {
        if (m_scratch.aovPath[p.pixel] && p.depth == 0)
            m_scratch.aov[planeOf(aov::Aov::Mirror)][p.pixel] = object.mirror ? 1.0f : 0.0f;
    }
    void reflect(int i, const Path& p, const ObjectInfo& object, Path& next) {
        // A perfect mirror's surface term, 0 · lit, would add +0: shadeHits does not shade such
        // hits, and nothing is added.
        if (object.reflectance < 1.0f)
            addColour(m_scratch.sampleColour, p.pixel,
                      p.throughput * (1.0f - object.reflectance) * lit(i));
        next.throughput = p.throughput * object.reflectance;
    }
    void endAtSurface(int /*i*/, const Path& p, unsigned geomID, const ObjectInfo& object,
                      float t) {
        if (!m_scratch.aovPath[p.pixel]) return;
        m_scratch.aov[planeOf(aov::Aov::Bounces)][p.pixel] = float(p.depth);
        m_scratch.aov[planeOf(aov::Aov::ObjectId)][p.pixel] = float(geomID + 1);
        m_scratch.aov[planeOf(aov::Aov::Receiver)][p.pixel] = object.receiver ? 1.0f : 0.0f;
        m_scratch.aov[planeOf(aov::Aov::Z)][p.pixel] = (p.length + t) * p.cosPrimary;
    }
    void queueShadow(int k, int i, const Path& p) {
        m_scratch.pending[k] = {p.pixel, m_scratch.aovPath[p.pixel], p.throughput * lit(i)};
    }
    void addUnshadowed(int i, const Path& p, float /*t*/) {
        addColour(m_scratch.sampleColour, p.pixel, p.throughput * lit(i));
    }
    void resolveShadows(int count) {
        for (int k = 0; k < count; ++k) {
            const PendingShadow& pending = m_scratch.pending[k];
            const bool occluded = m_steps.occluded(m_scratch, k);
            addColour(m_scratch.sampleColour, pending.pixel,
                      occluded ? (1.0f - m_shadowAlpha) * pending.weighted : pending.weighted);
            if (pending.aov) {
                const int layers =
                    m_steps.layers() ? countLayers(m_scratch.records[k], m_epsilon) : 0;
                m_scratch.aov[planeOf(aov::Aov::Shadow)][pending.pixel] = occluded ? 1.0f : 0.0f;
                m_scratch.aov[planeOf(aov::Aov::ShadowLayers)][pending.pixel] = float(layers);
            }
        }
    }

private:
    /// Hit i's colour from shadeHits, read where it is used (shadeHits skips some hits).
    glm::vec3 lit(int i) const {
        return glm::vec3(m_scratch.lit[i][0], m_scratch.lit[i][1], m_scratch.lit[i][2]);
    }

    const PathSteps& m_steps;
    const HitShader& m_shader;
    TileScratch& m_scratch;
    glm::vec3 m_background;
    float m_shadowAlpha;
    float m_epsilon;
};
static_assert(HitSink<RenderSink>);

/// The renderer's tile pairs: each tile's samples traced and summed, the virtual images, and
/// the pair written to the image.
class TileRenderer {
public:
    TileRenderer(const TracerState& state, const TraceConfig& config, const OutputPlanes& out)
        : m_steps(state, config),
          m_shader(state),
          m_scene(*state.scene),
          m_maxDepth(config.maxDepth),
          m_offsets(scenes::sampleOffsets(config.spp)),
          m_aovSample(findCentreSample(m_offsets)),
          m_out(out) {}

    /// Renders tile pair (px, ty), i.e. tiles (2 px, ty) and (2 px + 1, ty) where they exist,
    /// with `scratch`; adds its rays to `rays` and its time to `clock`.
    void tracePair(int px, int ty, TileScratch& scratch, RayCounts& rays, PhaseClock& clock) const {
        forEachTileOfPair(m_scene.camera, px, ty,
                          [&](int tx, int y) { traceTile(tx, y, scratch, rays, clock); });
        writePair(scratch, px, ty, 1.0f / float(m_offsets.size()));
    }

private:
    /// Renders tile (tx, ty) into its half of the pair in scratch.
    void traceTile(int tx, int ty, TileScratch& scratch, RayCounts& rays, PhaseClock& clock) const {
        const TileRegion region = tileRegion(m_scene.camera, tx, ty);
        for (float* plane : scratch.colourPlanes) fillHalf(plane, region.half, 0.0f);
        for (int a = 0; a < kAovPlanes; ++a)
            fillHalf(scratch.aov[a], region.half, aov::fillValue(aov::Aov(a)));
        RenderSink sink(m_steps, m_shader, scratch);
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
        for (const OutputPlanes::Virtual& image : m_out.virtuals)
            traceVirtualImage(image, region, scratch, sink, rays, clock);
    }

    /// One mirror's virtual image over the tile: its unmasked reflection, one level, averaged
    /// over the samples like the colour, written straight to the image.
    void traceVirtualImage(const OutputPlanes::Virtual& image, const TileRegion& region,
                           TileScratch& scratch, RenderSink& sink, RayCounts& rays,
                           PhaseClock& clock) const {
        const ObjectInfo& mirror = m_steps.state().objects[image.geomID];
        const int spp = int(m_offsets.size());
        for (float* plane : scratch.virtualSum) fillHalf(plane, region.half, 0.0f);
        for (int sample = 0; sample < spp; ++sample) {
            for (float* plane : scratch.sampleColour) fillHalf(plane, region.half, 0.0f);
            fillHalf(scratch.aovPath, region.half, false);
            const int n = makeVirtualPaths(scratch, region, m_offsets[std::size_t(sample)], mirror);
            m_steps.tracePaths(scratch, n, 0, image.geomID, true, sink, rays, clock);
            addHalf(scratch.virtualSum, scratch.sampleColour, region.half);
        }
        const float inverseSpp = 1.0f / float(spp);
        for (int row = 0; row < region.h; ++row) {
            const std::size_t first = rowStart(region.x0, region.y0 + row);
            for (int col = 0; col < region.w; ++col) {
                const int i = pairPixel(region.half, col, row);
                image.r[first + std::size_t(col)] = scratch.virtualSum[0][i] * inverseSpp;
                image.g[first + std::size_t(col)] = scratch.virtualSum[1][i] * inverseSpp;
                image.b[first + std::size_t(col)] = scratch.virtualSum[2][i] * inverseSpp;
            }
        }
    }

    /// Fills scratch.paths with the virtual camera paths of `mirror` over `region` for one
    /// sample offset: from the reflected eye along the reflected direction. A pixel whose ray
    /// has nothing in front of the mirror plane gets no path and keeps the background. Returns
    /// the number of paths.
    int makeVirtualPaths(TileScratch& scratch, const TileRegion& region, glm::vec2 offset,
                         const ObjectInfo& mirror) const {
        int n = 0;
        m_steps.forEachCameraRay(region, offset, [&](int pixel, const glm::vec3& dir) {
            Path& p = scratch.paths[n];
            m_steps.startCameraPath(p, dir, pixel);
            const VirtualRay ray = virtualRay(m_scene.camera.eye, dir, mirror.planeNormal,
                                              mirror.planeD, p.nearLength, p.farLength);
            if (ray.segment.empty()) {
                for (int c = 0; c < 3; ++c) scratch.sampleColour[c][pixel] = m_scene.background[c];
                return;
            }
            p.org = ray.org;
            p.dir = ray.dir;
            p.tnear = ray.segment.tnear;
            p.tfar = ray.segment.tfar;
            ++n;
        });
        return n;
    }

    /// Writes the planes of pair (px, ty) into the image, the colour sums times `inverseSpp`.
    /// A full row of a pair is 16 floats, one whole cache line of each plane where the row
    /// starts on a line (Image aligns planes, so every row of a width that is a multiple of
    /// 16): written with streaming stores, which skip reading the line first and keep the
    /// image out of the caches that the BVH needs; a line that holds only its plane's fill
    /// (the background colour, the AOV's aov::fillValue) is not written at all, since render()
    /// created the image holding it. Other rows (image edges) take ordinary stores.
    /// forEachTilePair fences the streaming stores per task.
    void writePair(TileScratch& scratch, int px, int ty, float inverseSpp) const {
        const int x0 = px * kPairWidth;
        const int y0 = ty * kTileSize;
        const int w = std::min(kPairWidth, m_scene.camera.width - x0);
        const int h = std::min(kTileSize, m_scene.camera.height - y0);
        if (inverseSpp != 1.0f)  // the sums become the averages
            for (float* plane : scratch.colourPlanes)
                for (int i = 0; i < kPairPixels; ++i) plane[i] *= inverseSpp;
        for (int c = 0; c < kPairPlanes; ++c) {
            if (!m_out.planes[c]) continue;  // shadowLayers without TraceConfig::layers
            const bool isAov = c >= 3;
            const float* plane = isAov ? scratch.aov[c - 3] : scratch.colourPlanes[c];
            const float fill = isAov ? aov::fillValue(aov::Aov(c - 3)) : m_scene.background[c];
            for (int row = 0; row < h; ++row) {
                float* dst = m_out.planes[c] + rowStart(x0, y0 + row);
                const float* src = plane + row * kPairWidth;
                if (w == kPairWidth && reinterpret_cast<std::uintptr_t>(dst) % 64 == 0) {
                    if (holdsOnly(src, fill)) continue;
                    for (int q = 0; q < kPairWidth; q += 4)
                        _mm_stream_ps(dst + q, _mm_load_ps(src + q));
                } else {
                    std::copy_n(src, w, dst);
                }
            }
        }
    }

    /// Whether the kPairWidth floats at `row` (16-byte aligned) all have the bits of `value`.
    static bool holdsOnly(const float* row, float value) {
        const __m128i bits = _mm_castps_si128(_mm_set1_ps(value));
        __m128i same = _mm_set1_epi32(-1);
        for (int q = 0; q < kPairWidth; q += 4)
            same =
                _mm_and_si128(same, _mm_cmpeq_epi32(_mm_castps_si128(_mm_load_ps(row + q)), bits));
        return _mm_movemask_epi8(same) == 0xffff;
    }

    /// Index of image pixel (x, y) in the output planes (row 0 at the top).
    std::size_t rowStart(int x, int y) const {
        return std::size_t(y) * std::size_t(m_out.width) + std::size_t(x);
    }

    PathSteps m_steps;
    HitShader m_shader;
    const scenes::Scene& m_scene;
    int m_maxDepth;
    std::vector<glm::vec2> m_offsets;
    int m_aovSample;
    const OutputPlanes& m_out;
};

/// Refuses a frame whose planes would exceed config.memoryLimit: R, G, B, A, the shared AOVs,
/// shadowLayers and three per mirror for the virtual images, each held twice at the end (the
/// image, and the file writer's interleaved copy).
void checkFrameMemory(const scenes::Scene& scene, const TraceConfig& config) {
    std::uint64_t planes = 4 + aov::kSharedAovCount + (config.layers ? 1 : 0);
    if (config.virtualImages)
        for (const scenes::Object& o : scene.objects) planes += o.mirror ? 3 : 0;
    scenes::checkFrameMemory(scene.camera.width, scene.camera.height, planes * 4 * 2,
                             config.memoryLimit, "the ray-traced image and its AOV planes");
}

/// Renders the image with its channels and metadata; `phases` non-null: times each kind of ray.
Image renderImage(const TracerState& state, const TraceConfig& config, TraceStats& stats,
                  PhaseSeconds* phases) {
    validateConfig(config);
    const scenes::Scene& scene = *state.scene;
    const scenes::Camera& camera = scene.camera;
    checkFrameMemory(scene, config);

    // Every plane starts out holding what the tile loop leaves where a pixel sees only the
    // background, and the loop skips writing lines that hold just that: the colour planes the
    // background colour, the AOVs their fill values. Channels are added first and their planes
    // taken afterwards (adding may reallocate).
    Image image(camera.width, camera.height,
                {scene.background.r, scene.background.g, scene.background.b});
    OutputPlanes out;
    out.width = camera.width;
    const auto wanted = [&](int a) {
        return aov::Aov(a) != aov::Aov::ShadowLayers || config.layers;
    };
    std::size_t channels[kPairPlanes] = {0, 1, 2};  // R, G, B, then the AOVs as added
    for (int a = 0; a < kAovPlanes; ++a)
        if (wanted(a))
            channels[3 + a] =
                image.addChannel(aov::channelName(aov::Aov(a)), aov::fillValue(aov::Aov(a)));
    struct VirtualChannels {
        unsigned geomID;
        std::size_t r, g, b;
    };
    std::vector<VirtualChannels> virtuals;
    if (config.virtualImages)
        for (std::size_t i = 0; i < state.objects.size(); ++i)
            if (state.objects[i].mirror && !state.objects[i].mesh->triangles.empty()) {
                const int id = int(i) + 1;
                virtuals.push_back({unsigned(i), image.addChannel(aov::virtualChannel(id, 'R')),
                                    image.addChannel(aov::virtualChannel(id, 'G')),
                                    image.addChannel(aov::virtualChannel(id, 'B'))});
            }
    for (int c = 0; c < kPairPlanes; ++c)
        if (c < 3 || wanted(c - 3)) out.planes[c] = image.channel(channels[c]).data();
    for (const VirtualChannels& v : virtuals)
        out.virtuals.push_back({v.geomID, image.channel(v.r).data(), image.channel(v.g).data(),
                                image.channel(v.b).data()});

    const TileRenderer renderer(state, config, out);
    const TileRun run =
        runTilePairs(state, config.threads, phases != nullptr, config.progress,
                     [&](int px, int ty, TileScratch& scratch, RayCounts& rays, PhaseClock& clock) {
                         renderer.tracePair(px, ty, scratch, rays, clock);
                     });
    state.device.throwIfError("tracing");
    stats = statsOf(state, run);
    if (phases) *phases = sharePhaseSeconds(run.clock, run.seconds);

    const std::vector<glm::vec2> offsets = scenes::sampleOffsets(config.spp);
    auto& meta = image.metadata();
    aov::writeCommonMetadata(
        meta, scenes::renderProvenance(scene, "raytrace", offsets, config.maxDepth, config.layers));
    meta[aov::kMetaEmbreeVersion] = embreeVersion();
    return image;
}

}  // namespace
}  // namespace detail

Image Tracer::render(const TraceConfig& config, TraceStats* stats) const {
    TraceStats local;
    Image image = detail::renderImage(detail::tracerState(*this), config, local, nullptr);
    if (stats) *stats = local;
    return image;
}

TimedRun renderTimed(const Tracer& tracer, const TraceConfig& config) {
    TimedRun run;
    detail::renderImage(detail::tracerState(tracer), config, run.stats, &run.phases);
    return run;
}

Image trace(const scenes::Scene& scene, const TraceConfig& config, TraceStats* stats) {
    validateConfig(config);
    const Tracer tracer(scene, config.threads);
    return tracer.render(config, stats);
}

}  // namespace stencilref::raytrace
