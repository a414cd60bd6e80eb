#pragma once
/// Private to raytrace/: the per-tile path tracer shared by Tracer::render (kShade = true: shading,
/// shadows, AOVs) and Tracer::traceBare (kShade = false: the same rays, same streams, same
/// filters, and nothing else but one float written per pixel). One template, so that the bare
/// benchmark loop cannot drift from the rays the renderer traces.
///
/// Per tile (8 × 8 pixels, 4 × 4 block order), per sample: one rtcIntersect1M stream of the
/// tile's camera rays; the hits are shaded, mirror hits with budget left become the next
/// stream (reflection rays, compacted), receiver hits queue a shadow ray; one rtcOccluded1M
/// (or, with layers, rtcIntersect1M with the recording filter) stream per level. Every
/// contribution to a pixel is added in a fixed order, so the result does not depend on threads.
/// The renderer writes the image a tile pair (16 × 8 pixels) at a time (writePair).

#include <cmath>

#include "core/aov.h"
#include "core/error.h"
#include "raytrace/detail/embree.h"
#include "raytrace/detail/shade.h"
#include "scenes/shading.h"
#include "scenes/texture.h"

namespace stencilref::raytrace::detail {

/// One sample's path through the mirrors.
struct Path {
    glm::vec3 org;
    glm::vec3 dir;
    float tnear;
    float tfar;
    float throughput;  ///< product of the reflectances so far
    float length;      ///< path length before this segment (unit directions)
    float nearLength;  ///< path length of the near plane along the primary direction
    float farLength;   ///< path length of the far plane
    float cosPrimary;  ///< dot(primary direction, camera forward)
    int pixel;         ///< index into the tile's pixel arrays
    int depth;         ///< reflections performed
};

/// AOVs of one pixel's centre sample. The renderer keeps them as planes (TileScratch::aov);
/// traceBare still resets an array of these per tile, as it always has, so that its work does
/// not change.
struct PixelAovs {
    float mirror = 0.0f;
    float bounces = 0.0f;
    float objectId = 0.0f;
    float receiver = 0.0f;
    float shadow = 0.0f;
    float shadowLayers = 0.0f;
    float z = kInfinity;
};

/// AOV planes a pair keeps: aov::Aov's Mirror..Z, in that order (stencil is the rasterizer's).
inline constexpr int kAovPlanes = aov::kSharedAovCount;

/// The index of AOV `a` among the AOV planes.
constexpr int planeOf(aov::Aov a) { return int(a); }

/// A tile pair is two horizontally adjacent tiles, written to the image together. The tile
/// loop indexes a pixel within its pair as row × kPairWidth + column (a tile's own pixels are
/// one half of that), so that a pair's planes are the image's rows.
inline constexpr int kPairWidth = 2 * kTileSize;
inline constexpr int kPairPixels = kTileSize * kPairWidth;
/// Planes a pair writes: R, G, B and the AOV planes.
inline constexpr int kPairPlanes = 3 + kAovPlanes;

/// A queued shadow ray: which pixel it darkens and the colour it weighs.
struct PendingShadow {
    int pixel;
    bool aov;
    glm::vec3 weighted;  ///< throughput × lit colour
};

/// Per-thread scratch memory of the tile loop. The order of the members was measured: with the
/// colour sample planes after aovPath the bare loop ran 5 % slower and the renderer no faster
/// (by the look of it, cache-set or 4 KiB-alias conflicts with the ray arrays).
struct TileScratch {
    Path paths[kTilePixels];
    Path nextPaths[kTilePixels];
    RTCRayHit rayhits[kTilePixels];
    /// The renderer's shade() of each hit of rayhits: r, g, b and a pad (one 16-byte store).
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
    PixelAovs aovs[kTilePixels];
    bool aovPath[kPairPixels];
    alignas(64) float colourPlanes[3][kPairPixels];  ///< the sums over samples
    alignas(64) float aov[kAovPlanes][kPairPixels];
};

/// The image planes a tile writes (null where not wanted), which must start out holding their
/// fill values: the background colour, aov::fillValue (writePair skips lines holding them). Row
/// 0 at the top.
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
    float* bare = nullptr;  ///< traceBare: one float per pixel
};

template <bool kShade>
class TileTracer {
public:
    TileTracer(const TracerState& state, const TraceConfig& config,
               const std::vector<glm::vec2>& offsets, int aovSample,
               const scenes::CameraRays& camera, const OutputPlanes& out)
        : m_state(state),
          m_scene(*state.scene),
          m_config(config),
          m_offsets(offsets),
          m_aovSample(aovSample),
          m_camera(camera),
          m_out(out),
          m_rtcScene(state.rtcScene->get()),
          m_shadeObjects(makeShadeObjects(state)) {}

    /// Renders tile pair (px, ty), i.e. tiles (2 px, ty) and (2 px + 1, ty) where they exist,
    /// with `scratch`; adds its rays to `rays` and its time to `clock`.
    void tracePair(int px, int ty, TileScratch& scratch, RayCounts& rays, PhaseClock& clock) const {
        const int tilesX = (m_scene.camera.width + kTileSize - 1) / kTileSize;
        for (int tx = 2 * px; tx < std::min(2 * px + 2, tilesX); ++tx)
            traceTile(tx, ty, scratch, rays, clock);
        if constexpr (kShade) writePair(scratch, px, ty, 1.0f / float(m_offsets.size()));
    }

private:
    /// The pair index of pixel (col, row) of the tile in half `half` (0 left, 1 right).
    static int pairPixel(int half, int col, int row) {
        return row * kPairWidth + half * kTileSize + col;
    }

    /// Sets `values[i]` = `value` for the pixels i of the tile in half `half`.
    template <class T>
    static void fillHalf(T* values, int half, const T& value) {
        for (int row = 0; row < kTileSize; ++row)
            std::fill_n(values + pairPixel(half, 0, row), kTileSize, value);
    }

    /// Adds `colour` to pixel `i` of `planes` (r, g, b planes), as glm::vec3's += does.
    static void addColour(float (&planes)[3][kPairPixels], int i, const glm::vec3& colour) {
        planes[0][i] += colour.r;
        planes[1][i] += colour.g;
        planes[2][i] += colour.b;
    }

    /// `sum` += `sample`, plane by plane, for the pixels of the tile in half `half`.
    static void addHalf(float (&sum)[3][kPairPixels], const float (&sample)[3][kPairPixels],
                        int half) {
        for (int c = 0; c < 3; ++c)
            for (int row = 0; row < kTileSize; ++row) {
                const int first = pairPixel(half, 0, row);
                for (int col = 0; col < kTileSize; ++col)
                    sum[c][first + col] += sample[c][first + col];
            }
    }

    /// Renders tile (tx, ty) into its half of the pair in scratch.
    void traceTile(int tx, int ty, TileScratch& scratch, RayCounts& rays, PhaseClock& clock) const {
        const int x0 = tx * kTileSize;
        const int y0 = ty * kTileSize;
        const int w = std::min(kTileSize, m_scene.camera.width - x0);
        const int h = std::min(kTileSize, m_scene.camera.height - y0);
        const int half = tx & 1;
        const int spp = int(m_offsets.size());
        for (float* plane : scratch.colourPlanes) fillHalf(plane, half, 0.0f);
        if constexpr (kShade) {
            for (int a = 0; a < kAovPlanes; ++a)
                fillHalf(scratch.aov[a], half, aov::fillValue(aov::Aov(a)));
        } else {
            for (int i = 0; i < kTilePixels; ++i) scratch.aovs[i] = PixelAovs{};
        }

        // The samples, then (only if no sample is the centre) the centre for the AOVs alone.
        const int batches = m_aovSample < 0 ? spp + 1 : spp;
        for (int sample = 0; sample < batches; ++sample) {
            const bool colourSample = sample < spp;
            const glm::vec2 offset =
                colourSample ? m_offsets[std::size_t(sample)] : glm::vec2(0.5f);
            const bool aovSample = colourSample ? sample == m_aovSample : true;
            for (float* plane : scratch.sampleColour) fillHalf(plane, half, 0.0f);
            fillHalf(scratch.aovPath, half, aovSample);
            const int n = makeCameraPaths(scratch, x0, y0, w, h, offset, nullptr);
            tracePaths(scratch, n, m_config.maxDepth, RTC_INVALID_GEOMETRY_ID, false, rays, clock);
            if (colourSample) addHalf(scratch.colourPlanes, scratch.sampleColour, half);
        }

        if constexpr (!kShade) {
            for (int row = 0; row < h; ++row) {
                const std::size_t first = rowStart(x0, y0 + row);
                for (int col = 0; col < w; ++col)
                    m_out.bare[first + std::size_t(col)] =
                        scratch.colourPlanes[0][pairPixel(half, col, row)];
            }
        }

        // The virtual images: each mirror's unmasked reflection, one level, averaged likewise.
        for (const OutputPlanes::Virtual& image : m_out.virtuals) {
            const ObjectInfo& mirror = m_state.objects[image.geomID];
            for (float* plane : scratch.virtualSum) fillHalf(plane, half, 0.0f);
            for (int sample = 0; sample < spp; ++sample) {
                for (float* plane : scratch.sampleColour) fillHalf(plane, half, 0.0f);
                fillHalf(scratch.aovPath, half, false);
                const int n =
                    makeCameraPaths(scratch, x0, y0, w, h, m_offsets[std::size_t(sample)], &mirror);
                tracePaths(scratch, n, 0, image.geomID, true, rays, clock);
                addHalf(scratch.virtualSum, scratch.sampleColour, half);
            }
            if constexpr (kShade) {
                const float inverseSpp = 1.0f / float(spp);
                for (int row = 0; row < h; ++row) {
                    const std::size_t first = rowStart(x0, y0 + row);
                    for (int col = 0; col < w; ++col) {
                        const int i = pairPixel(half, col, row);
                        image.r[first + std::size_t(col)] = scratch.virtualSum[0][i] * inverseSpp;
                        image.g[first + std::size_t(col)] = scratch.virtualSum[1][i] * inverseSpp;
                        image.b[first + std::size_t(col)] = scratch.virtualSum[2][i] * inverseSpp;
                    }
                }
            }
        }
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

    /// Fills scratch.paths with the tile's camera rays for one sample offset, in 4 × 4 block
    /// order; `mirror` non-null: the virtual rays of that mirror, whose empty ranges are left
    /// out (their pixels keep the background). Returns the number of paths.
    int makeCameraPaths(TileScratch& scratch, int x0, int y0, int w, int h, glm::vec2 offset,
                        const ObjectInfo* mirror) const {
        const scenes::Camera& camera = m_scene.camera;
        int n = 0;
        for (int k = 0; k < kTilePixels; ++k) {
            const glm::ivec2 local = tilePixel(k);
            if (local.x >= w || local.y >= h) continue;
            const float px = float(x0 + local.x) + offset.x;
            const float py = float(y0 + local.y) + offset.y;
            const glm::vec3 dir = m_camera.direction(px, py);
            const float cosPrimary = glm::dot(dir, m_camera.forward());
            Path& p = scratch.paths[n];
            p.nearLength = camera.nearClip / cosPrimary;
            p.farLength = camera.farClip / cosPrimary;
            p.cosPrimary = cosPrimary;
            p.throughput = 1.0f;
            p.length = 0.0f;
            p.depth = 0;
            p.pixel = pairPixel((x0 / kTileSize) & 1, local.x, local.y);
            if (mirror) {
                const VirtualRay ray = virtualRay(camera.eye, dir, mirror->planeNormal,
                                                  mirror->planeD, p.nearLength, p.farLength);
                if (ray.segment.empty()) {  // nothing in front of the plane: background
                    if constexpr (kShade)
                        for (int c = 0; c < 3; ++c)
                            scratch.sampleColour[c][p.pixel] = m_scene.background[c];
                    continue;
                }
                p.org = ray.org;
                p.dir = ray.dir;
                p.tnear = ray.segment.tnear;
                p.tfar = ray.segment.tfar;
            } else {
                p.org = camera.eye;
                p.dir = dir;
                p.tnear = p.nearLength;
                p.tfar = p.farLength;
            }
            ++n;
        }
        return n;
    }

    /// Fills scratch.lit[i] with the lit colour (no shadow) of every hit of the stream, by the
    /// one formula of scenes/shading.h: hits on untextured objects (nearly all of them) four at
    /// a time on vfloat4 lanes, which round exactly as its float instantiation (detail/shade.h),
    /// textured ones one by one on float (shade()). Hits on a perfect mirror (reflectance 1)
    /// with reflections left are not shaded: only its reflection shows (the colours are finite
    /// and non-negative, so 0 · lit is +0).
    void shadeHits(TileScratch& scratch, const Path* paths, int n, int maxDepth) const {
        using OIIO::simd::vfloat4;
        using Lanes = scenes::Vec3Of<vfloat4>;
        int fast[kTilePixels];
        int fastCount = 0;
        for (int i = 0; i < n; ++i) {
            const RTCRayHit& rh = scratch.rayhits[i];
            if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
            const ShadeObject& object = m_shadeObjects[rh.hit.geomID];
            if (object.perfectMirror && paths[i].depth < maxDepth) continue;
            if (object.simd) {
                // Fetch the hit's triangle now, non-temporally: it is read once, and the BVH
                // needs the caches more (measured: +0.01 in bench trace's ratio; the same for
                // the normals measured worse).
                _mm_prefetch(reinterpret_cast<const char*>(&object.triangles[rh.hit.primID]),
                             _MM_HINT_NTA);
                fast[fastCount++] = i;
            } else {
                const glm::vec3 c = shade(rh, paths[i]);
                scratch.lit[i][0] = c.r;
                scratch.lit[i][1] = c.g;
                scratch.lit[i][2] = c.b;
            }
        }
        for (int first = 0; first < fastCount; first += 4) {
            // A short last group repeats its last hit (written twice, the same value).
            int lane[4];
            for (int k = 0; k < 4; ++k) lane[k] = fast[std::min(first + k, fastCount - 1)];
            // Gather each lane's inputs as (x, y, z, junk) rows, then transpose rows to lanes.
            __m128 n0[4], n1[4], n2[4], org[4], dir[4];
            const RTCRayHit* rh[4];
            for (int k = 0; k < 4; ++k) rh[k] = &scratch.rayhits[lane[k]];
            const unsigned geomID[4] = {rh[0]->hit.geomID, rh[1]->hit.geomID, rh[2]->hit.geomID,
                                        rh[3]->hit.geomID};
            for (int k = 0; k < 4; ++k) {
                const ShadeObject& object = m_shadeObjects[geomID[k]];
                const glm::uvec3 tri = object.triangles[rh[k]->hit.primID];
                n0[k] = loadNormal(object, tri.x);
                n1[k] = loadNormal(object, tri.y);
                n2[k] = loadNormal(object, tri.z);
                const Path& path = paths[lane[k]];
                org[k] = _mm_loadu_ps(&path.org.x);  // org, then dir.x
                dir[k] = _mm_loadu_ps(&path.dir.x);  // dir, then tnear
            }
            // Read straight from the ray hits: no scalar copies loaded back as a vector (a
            // store-forwarding stall each).
            const vfloat4 u = _mm_setr_ps(rh[0]->hit.u, rh[1]->hit.u, rh[2]->hit.u, rh[3]->hit.u);
            const vfloat4 v = _mm_setr_ps(rh[0]->hit.v, rh[1]->hit.v, rh[2]->hit.v, rh[3]->hit.v);
            const vfloat4 t =
                _mm_setr_ps(rh[0]->ray.tfar, rh[1]->ray.tfar, rh[2]->ray.tfar, rh[3]->ray.tfar);
            for (__m128* rows : {n0, n1, n2, org, dir})
                _MM_TRANSPOSE4_PS(rows[0], rows[1], rows[2], rows[3]);
            Lanes albedo;
            if (geomID[0] == geomID[1] && geomID[0] == geomID[2] && geomID[0] == geomID[3]) {
                const float* a = m_shadeObjects[geomID[0]].albedo;
                albedo = {vfloat4(a[0]), vfloat4(a[1]), vfloat4(a[2])};
            } else {
                const auto component = [&](int d) {
                    return vfloat4(
                        m_shadeObjects[geomID[0]].albedo[d], m_shadeObjects[geomID[1]].albedo[d],
                        m_shadeObjects[geomID[2]].albedo[d], m_shadeObjects[geomID[3]].albedo[d]);
                };
                albedo = {component(0), component(1), component(2)};
            }
            const Lanes normal =
                scenes::interpolateNormal(Lanes{n0[0], n0[1], n0[2]}, Lanes{n1[0], n1[1], n1[2]},
                                          Lanes{n2[0], n2[1], n2[2]}, u, v);
            const Lanes p =
                pointOnRay(Lanes{org[0], org[1], org[2]}, Lanes{dir[0], dir[1], dir[2]}, t);
            const Lanes c =
                scenes::shadeSurface(albedo, normal, p, m_scene.ambient, m_scene.lights);
            // Lanes back to (r, g, b, junk) rows, one 16-byte store per hit.
            __m128 rows[4] = {c.x, c.y, c.z, _mm_setzero_ps()};
            _MM_TRANSPOSE4_PS(rows[0], rows[1], rows[2], rows[3]);
            for (int k = 0; k < 4; ++k) _mm_store_ps(scratch.lit[lane[k]], rows[k]);
        }
    }

    /// The lit colour (no shadow) of hit `rh` along `path`, one hit on float: textured objects.
    glm::vec3 shade(const RTCRayHit& rh, const Path& path) const {
        const auto of = [](const glm::vec3& v) { return scenes::Vec3Of<float>{v.x, v.y, v.z}; };
        const ObjectInfo& object = m_state.objects[rh.hit.geomID];
        const scenes::Mesh& mesh = *object.mesh;
        const glm::uvec3 tri = mesh.triangles[rh.hit.primID];
        const float u = rh.hit.u;
        const float v = rh.hit.v;
        const scenes::Vec3Of<float> normal = scenes::interpolateNormal(
            of(mesh.normals[tri.x]), of(mesh.normals[tri.y]), of(mesh.normals[tri.z]), u, v);
        const scenes::Material& material = *object.material;
        glm::vec3 albedo = material.albedo;
        if (material.texture) {
            const glm::vec2 uv = interpolate(mesh.uvs, tri, u, v);
            albedo *= scenes::sampleTexture(*material.texture, material.filter, material.wrap, uv);
        }
        const scenes::Vec3Of<float> lit = scenes::shadeSurface(
            of(albedo), normal, pointOnRay(of(path.org), of(path.dir), rh.ray.tfar),
            m_scene.ambient, m_scene.lights);
        return {lit.x, lit.y, lit.z};
    }

    /// Traces scratch.paths[0, n) and everything they lead to. `virtualPass`: rays of a virtual
    /// image (counted and timed as such).
    void tracePaths(TileScratch& scratch, int n, int maxDepth, unsigned excludeGeomID,
                    bool virtualPass, RayCounts& rays, PhaseClock& clock) const {
        Path* paths = scratch.paths;
        Path* next = scratch.nextPaths;
        Phase phase = virtualPass ? kPhaseVirtual : kPhasePrimary;
        while (n > 0) {
            clock.begin();
            for (int i = 0; i < n; ++i) {
                const Path& p = paths[i];
                setRayHit(scratch.rayhits[i], p.org, p.dir, p.tnear, p.tfar, kMaskVisible,
                          unsigned(i));
            }
            CameraContext context;
            initCameraContext(context, excludeGeomID);
            rtcIntersect1M(m_rtcScene, &context.base, scratch.rayhits, unsigned(n),
                           sizeof(RTCRayHit));
            if (phase == kPhaseReflection)
                rays.reflection += std::uint64_t(n);
            else if (phase == kPhaseVirtual)
                rays.virtualRays += std::uint64_t(n);
            else
                rays.primary += std::uint64_t(n);

            if constexpr (kShade) shadeHits(scratch, paths, n, maxDepth);

            int nextCount = 0;
            int shadowCount = 0;
            for (int i = 0; i < n; ++i) {
                const Path& p = paths[i];
                const RTCRayHit& rh = scratch.rayhits[i];
                const bool onAovPath = kShade && scratch.aovPath[p.pixel];
                if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
                    if constexpr (kShade) {
                        addColour(scratch.sampleColour, p.pixel, p.throughput * m_scene.background);
                        if (onAovPath) finishBackground(scratch, p.pixel, p.depth);
                    } else {
                        scratch.sampleColour[0][p.pixel] = 0.0f;  // the bare loop's pixel write
                    }
                    continue;
                }
                const ObjectInfo& object = m_state.objects[rh.hit.geomID];
                const float t = rh.ray.tfar;
                const glm::vec3 hitPoint = p.org + t * p.dir;
                // The hit's shade() from shadeHits, read where it is used (it skips some hits).
                const auto lit = [&] {
                    if constexpr (kShade)
                        return glm::vec3(scratch.lit[i][0], scratch.lit[i][1], scratch.lit[i][2]);
                    else
                        return glm::vec3(0.0f);
                };
                if constexpr (kShade) {
                    if (onAovPath && p.depth == 0)
                        scratch.aov[planeOf(aov::Aov::Mirror)][p.pixel] =
                            object.mirror ? 1.0f : 0.0f;
                }
                if (object.mirror && p.depth < maxDepth) {
                    Path& q = next[nextCount];
                    q = p;
                    q.depth = p.depth + 1;
                    q.length = p.length + t;
                    q.org = hitPoint;
                    q.dir = reflectDirection(p.dir, object.planeNormal);
                    const Segment segment =
                        secondarySegment(q.length, q.nearLength, q.farLength, m_state.epsilon);
                    if constexpr (kShade) {
                        // A perfect mirror's surface term, 0 · lit, would add +0: shadeHits
                        // does not shade such hits, and nothing is added.
                        if (object.reflectance < 1.0f)
                            addColour(scratch.sampleColour, p.pixel,
                                      p.throughput * (1.0f - object.reflectance) * lit());
                        q.throughput = p.throughput * object.reflectance;
                    }
                    if (segment.empty()) {  // the far plane ends the path at the mirror
                        if constexpr (kShade) {
                            addColour(scratch.sampleColour, p.pixel,
                                      q.throughput * m_scene.background);
                            if (onAovPath) finishBackground(scratch, p.pixel, q.depth);
                        }
                        continue;
                    }
                    q.tnear = segment.tnear;
                    q.tfar = segment.tfar;
                    ++nextCount;
                    continue;
                }
                // The final surface of this path.
                if constexpr (kShade) {
                    if (onAovPath) {
                        scratch.aov[planeOf(aov::Aov::Bounces)][p.pixel] = float(p.depth);
                        scratch.aov[planeOf(aov::Aov::ObjectId)][p.pixel] =
                            float(rh.hit.geomID + 1);
                        scratch.aov[planeOf(aov::Aov::Receiver)][p.pixel] =
                            object.receiver ? 1.0f : 0.0f;
                        scratch.aov[planeOf(aov::Aov::Z)][p.pixel] = (p.length + t) * p.cosPrimary;
                    }
                }
                if (object.shadowTested) {
                    const ShadowRay shadowRay = shadowRayTowards(*m_state.shadowLight, hitPoint);
                    const int k = shadowCount++;
                    scratch.pending[k] = {p.pixel, onAovPath, p.throughput * lit()};
                    scratch.sourceGeomID[k] = rh.hit.geomID;
                    if (m_config.layers) {
                        setRayHit(scratch.shadowRayhits[k], hitPoint, shadowRay.dir,
                                  m_state.epsilon, shadowRay.tfar, kMaskCaster, unsigned(k));
                        scratch.records[k].count = 0;
                        scratch.records[k].overflow = false;
                    } else {
                        setRay(scratch.shadowRays[k], hitPoint, shadowRay.dir, m_state.epsilon,
                               shadowRay.tfar, kMaskCaster, unsigned(k));
                    }
                } else if constexpr (kShade) {
                    addColour(scratch.sampleColour, p.pixel, p.throughput * lit());
                } else {
                    scratch.sampleColour[0][p.pixel] = t;
                }
            }
            clock.end(phase);

            if (shadowCount > 0) {
                clock.begin();
                traceShadows(scratch, shadowCount);
                if (virtualPass)
                    rays.virtualRays += std::uint64_t(shadowCount);
                else
                    rays.shadow += std::uint64_t(shadowCount);
                clock.end(virtualPass ? kPhaseVirtual : kPhaseShadow);
            }
            std::swap(paths, next);
            n = nextCount;
            if (!virtualPass) phase = kPhaseReflection;
        }
    }

    void traceShadows(TileScratch& scratch, int count) const {
        ShadowContext context;
        initShadowContext(context, m_config.layers, m_state.anySelfCaster, scratch.sourceGeomID,
                          scratch.records);
        if (m_config.layers)
            rtcIntersect1M(m_rtcScene, &context.base, scratch.shadowRayhits, unsigned(count),
                           sizeof(RTCRayHit));
        else
            rtcOccluded1M(m_rtcScene, &context.base, scratch.shadowRays, unsigned(count),
                          sizeof(RTCRay));
        for (int k = 0; k < count; ++k) {
            int layers = 0;
            bool occluded = false;
            if (m_config.layers) {
                if constexpr (kShade) {
                    layers = countLayers(scratch.records[k], m_state.epsilon);
                    occluded = layers > 0;
                } else {
                    occluded = scratch.records[k].count > 0;
                }
            } else {
                occluded = scratch.shadowRays[k].tfar < 0.0f;  // Embree sets -inf when occluded
            }
            const PendingShadow& pending = scratch.pending[k];
            if constexpr (kShade) {
                addColour(
                    scratch.sampleColour, pending.pixel,
                    occluded ? (1.0f - m_state.shadowAlpha) * pending.weighted : pending.weighted);
                if (pending.aov) {
                    scratch.aov[planeOf(aov::Aov::Shadow)][pending.pixel] = occluded ? 1.0f : 0.0f;
                    scratch.aov[planeOf(aov::Aov::ShadowLayers)][pending.pixel] = float(layers);
                }
            } else {
                scratch.sampleColour[0][pending.pixel] = occluded ? 1.0f : 0.0f;
            }
        }
    }

    static void finishBackground(TileScratch& scratch, int pixel, int depth) {
        scratch.aov[planeOf(aov::Aov::Bounces)][pixel] = float(depth);
        scratch.aov[planeOf(aov::Aov::ObjectId)][pixel] = 0.0f;
        scratch.aov[planeOf(aov::Aov::Receiver)][pixel] = 0.0f;
        scratch.aov[planeOf(aov::Aov::Shadow)][pixel] = 0.0f;
        scratch.aov[planeOf(aov::Aov::ShadowLayers)][pixel] = 0.0f;
        scratch.aov[planeOf(aov::Aov::Z)][pixel] = aov::fillValue(aov::Aov::Z);
    }

    /// What shadeHits reads of an object, by geometry id.
    struct ShadeObject {
        bool simd;           ///< untextured: shaded four at a time
        bool perfectMirror;  ///< a mirror of reflectance 1
        const glm::uvec3* triangles;
        const glm::vec3* normals;
        std::size_t normalCount;
        float albedo[4];  ///< r, g, b, 0: one 16-byte load
    };

    static std::vector<ShadeObject> makeShadeObjects(const TracerState& state) {
        std::vector<ShadeObject> objects;
        for (const ObjectInfo& o : state.objects) {
            const scenes::Mesh& mesh = *o.mesh;
            // scenes::validateScene guarantees one normal per vertex: loadNormal relies on it.
            STENCILREF_CHECK_EQ(mesh.normals.size(), mesh.positions.size());
            const glm::vec3& a = o.material->albedo;
            objects.push_back({!o.material->texture,
                               o.mirror && o.reflectance == 1.0f,
                               mesh.triangles.data(),
                               mesh.normals.data(),
                               mesh.normals.size(),
                               {a.r, a.g, a.b, 0.0f}});
        }
        return objects;
    }

    /// Normal `i` of an object as (x, y, z, junk): one unaligned load where the next normal
    /// follows it in the array, three scalar loads for the last one.
    static __m128 loadNormal(const ShadeObject& object, unsigned i) {
        const glm::vec3& n = object.normals[i];
        if (__builtin_expect(i + 1 < object.normalCount, 1)) return _mm_loadu_ps(&n.x);
        return _mm_setr_ps(n.x, n.y, n.z, 0.0f);
    }

    const TracerState& m_state;
    const scenes::Scene& m_scene;
    const TraceConfig& m_config;
    const std::vector<glm::vec2>& m_offsets;
    int m_aovSample;
    const scenes::CameraRays& m_camera;
    const OutputPlanes& m_out;
    RTCScene m_rtcScene;
    std::vector<ShadeObject> m_shadeObjects;
};

}  // namespace stencilref::raytrace::detail
