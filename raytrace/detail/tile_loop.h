#pragma once
/// Private to raytrace/: the steps of the tile loop that the renderer (render.cpp) and the bare
/// benchmark loop (bench.cpp) share, so that both trace exactly the same rays. Inline, so that
/// each loop is compiled in one translation unit with its steps inlined.
///
/// Per tile (8 × 8 pixels, 4 × 4 block order), per sample: the tile's camera paths
/// (makeCameraPaths) are traced as one rtcIntersect1M stream (intersectPaths); each hit is
/// followed (followHits): a mirror hit with budget left becomes a path of the next stream
/// (reflection rays, compacted), a hit on a shadow-tested receiver queues a shadow ray, and the
/// queued rays go out as one rtcOccluded1M stream per level (or, with layers, rtcIntersect1M
/// with the recording filter; traceShadows). tracePaths runs these steps level by level. What
/// is done with each hit (shading, colour sums and AOVs, or the bare loop's one float per
/// pixel) is the HitSink's. Every contribution to a pixel is added in a fixed order, so the
/// result does not depend on threads.

#include <algorithm>
#include <chrono>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include <tbb/enumerable_thread_specific.h>
#include <x86intrin.h>

#include "core/aov.h"
#include "raytrace/detail/embree.h"

namespace stencilref::raytrace::detail {

/// A tile pair is two horizontally adjacent tiles, written to the image together. The tile
/// loop indexes a pixel within its pair as row × kPairWidth + column (a tile's own pixels are
/// one half of that), so that a pair's planes are the image's rows.
inline constexpr int kPairWidth = 2 * kTileSize;
inline constexpr int kPairPixels = kTileSize * kPairWidth;
/// AOV planes a pair keeps: aov::Aov's Mirror..Z, in that order (stencil is the rasterizer's).
inline constexpr int kAovPlanes = aov::kSharedAovCount;
/// Planes a pair writes: R, G, B and the AOV planes.
inline constexpr int kPairPlanes = 3 + kAovPlanes;

/// The index of AOV `a` among the AOV planes.
constexpr int planeOf(aov::Aov a) { return int(a); }

/// One sample's path through the mirrors.
struct Path {
    glm::vec3 org;
    glm::vec3 dir;
    float tnear;
    float tfar;
    float throughput;  ///< product of the reflectances so far (the renderer's)
    float length;      ///< path length before this segment (unit directions)
    float nearLength;  ///< path length of the near plane along the primary direction
    float farLength;   ///< path length of the far plane
    float cosPrimary;  ///< dot(primary direction, camera forward)
    int pixel;         ///< index into the pair's planes
    int depth;         ///< reflections performed
};

/// A queued shadow ray: which pixel it darkens and the colour it weighs.
struct PendingShadow {
    int pixel;
    bool aov;
    glm::vec3 weighted;  ///< throughput × lit colour
};

/// Bytes of TileScratch::sinkScratch: a float per AOV plane for each pixel of a tile.
inline constexpr std::size_t kSinkScratchBytes =
    std::size_t(kTilePixels) * kAovPlanes * sizeof(float);

/// Per-thread scratch memory of the tile loop. The order and sizes of the members are measured
/// (docs/performance.md, "The member order of TileScratch"): keep them.
struct TileScratch {
    Path paths[kTilePixels];
    Path nextPaths[kTilePixels];
    RTCRayHit rayhits[kTilePixels];
    /// The renderer's lit colour of each hit of rayhits: r, g, b and a pad (one 16-byte store).
    alignas(16) float lit[kTilePixels][4];
    RTCRay shadowRays[kTilePixels];
    RTCRayHit shadowRayhits[kTilePixels];
    unsigned sourceGeomID[kTilePixels];
    PendingShadow pending[kTilePixels];
    LayerRecord records[kTilePixels];
    // The pair's colours and AOVs as planes (sampleColour, virtualSum, colourPlanes, aov; pixel
    // index as above): row r of a plane is the pair's 16 pixels of that image row, so that sums
    // are vector adds and the image is written in whole lines.
    alignas(64) float sampleColour[3][kPairPixels];  ///< one sample's r, g, b
    alignas(64) float virtualSum[3][kPairPixels];    ///< a virtual image's sums
    /// A sink's own per-tile memory, untyped here: the bare loop's (raytrace/bench.cpp).
    alignas(float) std::byte sinkScratch[kSinkScratchBytes];
    bool aovPath[kPairPixels];
    alignas(64) float colourPlanes[3][kPairPixels];  ///< the sums over samples
    alignas(64) float aov[kAovPlanes][kPairPixels];
};

/// The pair index of pixel (col, row) of the tile in half `half` (0 left, 1 right).
inline int pairPixel(int half, int col, int row) {
    return row * kPairWidth + half * kTileSize + col;
}

/// Sets `values[i]` = `value` for the pixels i of the tile in half `half`.
template <class T>
inline void fillHalf(T* values, int half, const T& value) {
    for (int row = 0; row < kTileSize; ++row)
        std::fill_n(values + pairPixel(half, 0, row), kTileSize, value);
}

/// `sum` += `sample`, plane by plane, for the pixels of the tile in half `half`.
inline void addHalf(float (&sum)[3][kPairPixels], const float (&sample)[3][kPairPixels], int half) {
    for (int c = 0; c < 3; ++c)
        for (int row = 0; row < kTileSize; ++row) {
            const int first = pairPixel(half, 0, row);
            for (int col = 0; col < kTileSize; ++col) sum[c][first + col] += sample[c][first + col];
        }
}

/// Where tile (tx, ty) lies: its first pixel, its size (smaller at the image's right and bottom
/// edges) and its half of the pair.
struct TileRegion {
    int x0, y0, w, h, half;
};

inline TileRegion tileRegion(const scenes::Camera& camera, int tx, int ty) {
    const int x0 = tx * kTileSize;
    const int y0 = ty * kTileSize;
    return {x0, y0, std::min(kTileSize, camera.width - x0), std::min(kTileSize, camera.height - y0),
            tx & 1};
}

/// Calls `traceTile(tx, ty)` for the tiles of pair (px, ty) that exist.
template <class TraceTile>
inline void forEachTileOfPair(const scenes::Camera& camera, int px, int ty, TraceTile&& traceTile) {
    const int tilesX = (camera.width + kTileSize - 1) / kTileSize;
    for (int tx = 2 * px; tx < std::min(2 * px + 2, tilesX); ++tx) traceTile(tx, ty);
}

/// Calls `traceSample(offset, colourSample, aovSample)` for the samples of a tile: the colour
/// samples in order, then (only if none is the centre, `aovSample` < 0) the centre for the AOVs
/// alone.
template <class TraceSample>
inline void forEachSample(const std::vector<glm::vec2>& offsets, int aovSample,
                          TraceSample&& traceSample) {
    const int spp = int(offsets.size());
    const int batches = aovSample < 0 ? spp + 1 : spp;
    for (int sample = 0; sample < batches; ++sample) {
        const bool colourSample = sample < spp;
        traceSample(colourSample ? offsets[std::size_t(sample)] : glm::vec2(0.5f), colourSample,
                    colourSample ? sample == aovSample : true);
    }
}

/// The index of the centre sample (0.5, 0.5) among the offsets, or -1.
inline int findCentreSample(const std::vector<glm::vec2>& offsets) {
    for (std::size_t i = 0; i < offsets.size(); ++i)
        if (offsets[i] == glm::vec2(0.5f)) return int(i);
    return -1;
}

/// Per-phase time accounting for the benchmarks (raytrace/bench.h; detail/bench.h shares the
/// ticks out as seconds): cycle counts (rdtsc) per kind of ray, nothing when disabled.
enum Phase { kPhasePrimary, kPhaseShadow, kPhaseReflection, kPhaseVirtual, kPhaseCount };

struct PhaseClock {
    bool enabled = false;
    std::uint64_t ticks[kPhaseCount] = {};
    std::uint64_t start = 0;

    static std::uint64_t now() {
#if defined(__x86_64__) || defined(__i386__)
        return __rdtsc();
#else
        return 0;
#endif
    }
    void begin() {
        if (enabled) start = now();
    }
    void end(Phase phase) {
        if (enabled) ticks[phase] += now() - start;
    }
};

/// What the tile loop does with the hits of a stream, called by followHits and tracePaths in
/// this order per stream: prepareHits once; per hit, endAtBackground for a path that leaves
/// the scene, else visitHit, then either reflect (a mirror with budget left; endAtBackground
/// follows for the reflected path when the far plane ends it at the mirror) or endAtSurface and
/// then queueShadow (shadow ray `k` queued) or addUnshadowed; after the shadow stream,
/// resolveShadows once. `i` indexes the stream's hits (TileScratch::rayhits).
template <class S>
concept HitSink = requires(S& sink, const Path& path, Path& next, const ObjectInfo& object,
                           const Path* paths, int i, unsigned geomID, float t) {
    sink.prepareHits(paths, i, i);
    sink.endAtBackground(path);
    sink.visitHit(i, path, object);
    sink.reflect(i, path, object, next);
    sink.endAtSurface(i, path, geomID, object, t);
    sink.queueShadow(i, i, path);
    sink.addUnshadowed(i, path, t);
    sink.resolveShadows(i);
};

/// How many paths a stream's hits continued and how many shadow rays they queued.
struct StreamCounts {
    int next = 0;
    int shadows = 0;
};

/// The shared steps over one render's (or bare run's) fixed state.
class PathSteps {
public:
    PathSteps(const TracerState& state, const TraceConfig& config)
        : m_state(state),
          m_camera(state.scene->camera),
          m_rays(state.scene->camera),
          m_layers(config.layers),
          m_rtcScene(state.rtcScene->get()) {}

    const TracerState& state() const { return m_state; }
    const scenes::Camera& camera() const { return m_camera; }
    const scenes::CameraRays& cameraRays() const { return m_rays; }
    bool layers() const { return m_layers; }

    /// Sets `p` to the camera path of pixel `pixel` of the pair along unit direction `dir`, from
    /// the eye over [near, far] (a virtual image sets its own origin and range). Written in
    /// place: a Path built on the stack and copied is stored as scalars and reloaded as vectors,
    /// a store-forwarding stall per ray.
    void startCameraPath(Path& p, const glm::vec3& dir, int pixel) const {
        const float cosPrimary = glm::dot(dir, m_rays.forward());
        p.nearLength = m_camera.nearClip / cosPrimary;
        p.farLength = m_camera.farClip / cosPrimary;
        p.cosPrimary = cosPrimary;
        p.throughput = 1.0f;
        p.length = 0.0f;
        p.depth = 0;
        p.pixel = pixel;
        p.org = m_camera.eye;
        p.dir = dir;
        p.tnear = p.nearLength;
        p.tfar = p.farLength;
    }

    /// Calls `visit(pixel, dir)` for the pixels of `region` in 4 × 4 block order with the unit
    /// direction of the sample at `offset` in each.
    template <class Visit>
    void forEachCameraRay(const TileRegion& region, glm::vec2 offset, Visit&& visit) const {
        for (int k = 0; k < kTilePixels; ++k) {
            const glm::ivec2 local = tilePixel(k);
            if (local.x >= region.w || local.y >= region.h) continue;
            const float px = float(region.x0 + local.x) + offset.x;
            const float py = float(region.y0 + local.y) + offset.y;
            visit(pairPixel(region.half, local.x, local.y), m_rays.direction(px, py));
        }
    }

    /// Fills scratch.paths with the camera paths of `region` for one sample offset; returns
    /// their number.
    int makeCameraPaths(TileScratch& scratch, const TileRegion& region, glm::vec2 offset) const {
        int n = 0;
        forEachCameraRay(region, offset, [&](int pixel, const glm::vec3& dir) {
            startCameraPath(scratch.paths[n++], dir, pixel);
        });
        return n;
    }

    /// Traces paths[0, n) as one coherent stream into scratch.rayhits (back faces and
    /// `excludeGeomID` rejected).
    void intersectPaths(TileScratch& scratch, const Path* paths, int n,
                        unsigned excludeGeomID) const {
        for (int i = 0; i < n; ++i) {
            const Path& p = paths[i];
            setRayHit(scratch.rayhits[i], p.org, p.dir, p.tnear, p.tfar, kMaskVisible, unsigned(i));
        }
        CameraContext context;
        initCameraContext(context, excludeGeomID);
        rtcIntersect1M(m_rtcScene, &context.base, scratch.rayhits, unsigned(n), sizeof(RTCRayHit));
    }

    /// Follows the hits of paths[0, n): continues mirror hits with budget left into next[],
    /// queues the shadow rays of shadow-tested receivers, and tells `sink` about each hit.
    template <HitSink Sink>
    StreamCounts followHits(TileScratch& scratch, const Path* paths, Path* next, int n,
                            int maxDepth, Sink& sink) const {
        StreamCounts counts;
        for (int i = 0; i < n; ++i) {
            const Path& p = paths[i];
            const RTCRayHit& rh = scratch.rayhits[i];
            if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
                sink.endAtBackground(p);
                continue;
            }
            const ObjectInfo& object = m_state.objects[rh.hit.geomID];
            const float t = rh.ray.tfar;
            const glm::vec3 hitPoint = p.org + t * p.dir;
            sink.visitHit(i, p, object);
            if (object.mirror && p.depth < maxDepth) {
                Path& q = next[counts.next];
                q = p;
                q.depth = p.depth + 1;
                q.length = p.length + t;
                q.org = hitPoint;
                q.dir = reflectDirection(p.dir, object.planeNormal);
                const Segment segment =
                    secondarySegment(q.length, q.nearLength, q.farLength, m_state.epsilon);
                sink.reflect(i, p, object, q);
                if (segment.empty()) {  // the far plane ends the path at the mirror
                    sink.endAtBackground(q);
                    continue;
                }
                q.tnear = segment.tnear;
                q.tfar = segment.tfar;
                ++counts.next;
                continue;
            }
            // The final surface of this path.
            sink.endAtSurface(i, p, rh.hit.geomID, object, t);
            if (object.shadowTested) {
                const ShadowRay shadowRay = shadowRayTowards(*m_state.shadowLight, hitPoint);
                const int k = counts.shadows++;
                sink.queueShadow(k, i, p);
                scratch.sourceGeomID[k] = rh.hit.geomID;
                if (m_layers) {
                    setRayHit(scratch.shadowRayhits[k], hitPoint, shadowRay.dir, m_state.epsilon,
                              shadowRay.tfar, kMaskCaster, unsigned(k));
                    scratch.records[k].count = 0;
                    scratch.records[k].overflow = false;
                } else {
                    setRay(scratch.shadowRays[k], hitPoint, shadowRay.dir, m_state.epsilon,
                           shadowRay.tfar, kMaskCaster, unsigned(k));
                }
            } else {
                sink.addUnshadowed(i, p, t);
            }
        }
        return counts;
    }

    /// Traces the `count` queued shadow rays as one stream.
    void traceShadows(TileScratch& scratch, int count) const {
        ShadowContext context;
        initShadowContext(context, m_layers, m_state.anySelfCaster, scratch.sourceGeomID,
                          scratch.records);
        if (m_layers)
            rtcIntersect1M(m_rtcScene, &context.base, scratch.shadowRayhits, unsigned(count),
                           sizeof(RTCRayHit));
        else
            rtcOccluded1M(m_rtcScene, &context.base, scratch.shadowRays, unsigned(count),
                          sizeof(RTCRay));
    }

    /// Whether traced shadow ray `k` met a caster.
    bool occluded(const TileScratch& scratch, int k) const {
        return m_layers ? scratch.records[k].count > 0
                        : scratch.shadowRays[k].tfar < 0.0f;  // Embree sets -inf when occluded
    }

    /// Traces scratch.paths[0, n) and everything they lead to, level by level: intersect,
    /// sink.prepareHits, followHits, then the level's shadow rays and sink.resolveShadows.
    /// `virtualPass`: rays of a virtual image (counted and timed as such).
    template <HitSink Sink>
    void tracePaths(TileScratch& scratch, int n, int maxDepth, unsigned excludeGeomID,
                    bool virtualPass, Sink& sink, RayCounts& rays, PhaseClock& clock) const {
        Path* paths = scratch.paths;
        Path* next = scratch.nextPaths;
        Phase phase = virtualPass ? kPhaseVirtual : kPhasePrimary;
        while (n > 0) {
            clock.begin();
            intersectPaths(scratch, paths, n, excludeGeomID);
            if (phase == kPhaseReflection)
                rays.reflection += std::uint64_t(n);
            else if (phase == kPhaseVirtual)
                rays.virtualRays += std::uint64_t(n);
            else
                rays.primary += std::uint64_t(n);
            sink.prepareHits(paths, n, maxDepth);
            const StreamCounts counts = followHits(scratch, paths, next, n, maxDepth, sink);
            clock.end(phase);

            if (counts.shadows > 0) {
                clock.begin();
                traceShadows(scratch, counts.shadows);
                sink.resolveShadows(counts.shadows);
                if (virtualPass)
                    rays.virtualRays += std::uint64_t(counts.shadows);
                else
                    rays.shadow += std::uint64_t(counts.shadows);
                clock.end(virtualPass ? kPhaseVirtual : kPhaseShadow);
            }
            std::swap(paths, next);
            n = counts.next;
            if (!virtualPass) phase = kPhaseReflection;
        }
    }

private:
    const TracerState& m_state;
    const scenes::Camera& m_camera;
    scenes::CameraRays m_rays;
    bool m_layers;
    RTCScene m_rtcScene;
};

/// The figures of a run over every tile pair.
struct TileRun {
    RayCounts rays;
    PhaseClock clock;  ///< the ticks summed over the workers
    double seconds = 0.0;
    int threads = 0;
};

/// Runs `tracePair(px, ty, scratch, rays, clock)` over every tile pair of the image with
/// `threads` workers (0 = all cores), each worker with its own scratch and totals. The totals
/// are summed once at the end: an atomic add per pair is a locked instruction, which waits for
/// the pair's streaming stores to reach memory.
template <class TracePair>
TileRun runTilePairs(const TracerState& state, int threads, bool timePhases,
                     const std::function<void(float)>& progress, TracePair&& tracePair) {
    struct Worker {
        TileScratch scratch;
        RayCounts rays;
        PhaseClock clock;
    };
    tbb::enumerable_thread_specific<Worker> workers;
    const scenes::Camera& camera = state.scene->camera;
    TileRun run;
    run.threads = resolveThreads(threads);

    const auto start = std::chrono::steady_clock::now();
    forEachTilePair(camera.width, camera.height, run.threads, progress, [&](int px, int ty) {
        Worker& worker = workers.local();
        worker.clock.enabled = timePhases;
        tracePair(px, ty, worker.scratch, worker.rays, worker.clock);
    });
    run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    for (const Worker& worker : workers) {
        run.rays.primary += worker.rays.primary;
        run.rays.shadow += worker.rays.shadow;
        run.rays.reflection += worker.rays.reflection;
        run.rays.virtualRays += worker.rays.virtualRays;
        for (int i = 0; i < kPhaseCount; ++i) run.clock.ticks[i] += worker.clock.ticks[i];
    }
    return run;
}

/// The stats of a run: its size, threads, rays and seconds, the Tracer's build and memory.
inline TraceStats statsOf(const TracerState& state, const TileRun& run) {
    TraceStats stats;
    stats.width = state.scene->camera.width;
    stats.height = state.scene->camera.height;
    stats.threads = run.threads;
    stats.rays = run.rays;
    stats.renderSeconds = run.seconds;
    stats.buildSeconds = state.buildSeconds;
    stats.embreeBytes = state.device.bytes();
    return stats;
}

}  // namespace stencilref::raytrace::detail
