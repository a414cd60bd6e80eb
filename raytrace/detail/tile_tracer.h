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

#include <cmath>

#include "raytrace/detail/embree.h"
#include "scenes/texture.h"

namespace stencilref::raytrace::detail {

/// The camera's ray directions with the basis computed once: the same expression as
/// scenes::Camera::rayDirection, evaluated in the same order, so bit-identical to it
/// (tests/raytrace checks), without three normalisations per ray.
class CameraRays {
public:
    explicit CameraRays(const scenes::Camera& camera)
        : m_forward(camera.forward()),
          m_right(camera.right()),
          m_up(camera.trueUp()),
          m_tanHalf(std::tan(glm::radians(camera.fovYDeg) * 0.5f)),
          m_aspect(float(camera.width) / float(camera.height)),
          m_width(float(camera.width)),
          m_height(float(camera.height)) {}

    glm::vec3 direction(float px, float py) const {
        const float ndcX = 2.0f * px / m_width - 1.0f;
        const float ndcY = 1.0f - 2.0f * py / m_height;
        return glm::normalize(m_forward + (ndcX * m_tanHalf * m_aspect) * m_right +
                              (ndcY * m_tanHalf) * m_up);
    }
    const glm::vec3& forward() const { return m_forward; }

private:
    glm::vec3 m_forward, m_right, m_up;
    float m_tanHalf, m_aspect, m_width, m_height;
};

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

/// AOVs of one pixel's centre sample.
struct PixelAovs {
    float mirror = 0.0f;
    float bounces = 0.0f;
    float objectId = 0.0f;
    float receiver = 0.0f;
    float shadow = 0.0f;
    float shadowLayers = 0.0f;
    float z = kInfinity;
};

/// A queued shadow ray: which pixel it darkens and the colour it weighs.
struct PendingShadow {
    int pixel;
    bool aov;
    glm::vec3 weighted;  ///< throughput × lit colour
};

/// Per-thread scratch memory of the tile loop.
struct TileScratch {
    Path paths[kTilePixels];
    Path nextPaths[kTilePixels];
    RTCRayHit rayhits[kTilePixels];
    RTCRay shadowRays[kTilePixels];
    RTCRayHit shadowRayhits[kTilePixels];
    unsigned sourceGeomID[kTilePixels];
    PendingShadow pending[kTilePixels];
    LayerRecord records[kTilePixels];
    glm::vec3 sampleColour[kTilePixels];
    glm::vec3 colourSum[kTilePixels];
    PixelAovs aovs[kTilePixels];
    bool aovPath[kTilePixels];
};

/// The image planes a tile writes (null where not wanted). Row 0 at the top.
struct OutputPlanes {
    int width = 0;
    float* r = nullptr;
    float* g = nullptr;
    float* b = nullptr;
    float* mirror = nullptr;
    float* bounces = nullptr;
    float* objectId = nullptr;
    float* receiver = nullptr;
    float* shadow = nullptr;
    float* shadowLayers = nullptr;
    float* z = nullptr;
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
               const std::vector<glm::vec2>& offsets, int aovSample, const CameraRays& camera,
               const OutputPlanes& out)
        : m_state(state),
          m_scene(*state.scene),
          m_lights(makeLightTerms(*state.scene)),
          m_config(config),
          m_offsets(offsets),
          m_aovSample(aovSample),
          m_camera(camera),
          m_out(out),
          m_rtcScene(state.rtcScene->get()) {}

    /// Renders tile (tx, ty) with `scratch`; adds its rays to `rays` and its time to `clock`.
    void traceTile(int tx, int ty, TileScratch& scratch, RayCounts& rays, PhaseClock& clock) const {
        const int x0 = tx * kTileSize;
        const int y0 = ty * kTileSize;
        const int w = std::min(kTileSize, m_scene.camera.width - x0);
        const int h = std::min(kTileSize, m_scene.camera.height - y0);
        const int spp = int(m_offsets.size());
        for (int i = 0; i < kTilePixels; ++i) {
            scratch.colourSum[i] = glm::vec3(0.0f);
            scratch.aovs[i] = PixelAovs{};
        }

        // The samples, then (only if no sample is the centre) the centre for the AOVs alone.
        const int batches = m_aovSample < 0 ? spp + 1 : spp;
        for (int sample = 0; sample < batches; ++sample) {
            const bool colourSample = sample < spp;
            const glm::vec2 offset =
                colourSample ? m_offsets[std::size_t(sample)] : glm::vec2(0.5f);
            const bool aovSample = colourSample ? sample == m_aovSample : true;
            for (int i = 0; i < kTilePixels; ++i) {
                scratch.sampleColour[i] = glm::vec3(0.0f);
                scratch.aovPath[i] = aovSample;
            }
            const int n = makeCameraPaths(scratch, x0, y0, w, h, offset, nullptr);
            tracePaths(scratch, n, m_config.maxDepth, RTC_INVALID_GEOMETRY_ID, false, rays, clock);
            if (colourSample)
                for (int i = 0; i < kTilePixels; ++i)
                    scratch.colourSum[i] += scratch.sampleColour[i];
        }

        if constexpr (kShade) {
            const float inverseSpp = 1.0f / float(spp);
            for (int row = 0; row < h; ++row) {
                const std::size_t first = rowStart(x0, y0 + row);
                float r[kTileSize], g[kTileSize], b[kTileSize], mirror[kTileSize],
                    bounces[kTileSize], objectId[kTileSize], receiver[kTileSize], shadow[kTileSize],
                    layers[kTileSize], z[kTileSize];
                for (int col = 0; col < w; ++col) {
                    const int i = row * w + col;
                    const glm::vec3 c = scratch.colourSum[i] * inverseSpp;
                    r[col] = c.r;
                    g[col] = c.g;
                    b[col] = c.b;
                    const PixelAovs& a = scratch.aovs[i];
                    mirror[col] = a.mirror;
                    bounces[col] = a.bounces;
                    objectId[col] = a.objectId;
                    receiver[col] = a.receiver;
                    shadow[col] = a.shadow;
                    layers[col] = a.shadowLayers;
                    z[col] = a.z;
                }
                writeRow(m_out.r + first, r, w);
                writeRow(m_out.g + first, g, w);
                writeRow(m_out.b + first, b, w);
                writeRow(m_out.mirror + first, mirror, w);
                writeRow(m_out.bounces + first, bounces, w);
                writeRow(m_out.objectId + first, objectId, w);
                writeRow(m_out.receiver + first, receiver, w);
                writeRow(m_out.shadow + first, shadow, w);
                if (m_out.shadowLayers) writeRow(m_out.shadowLayers + first, layers, w);
                writeRow(m_out.z + first, z, w);
            }
            _mm_sfence();  // the streaming stores are visible before the tile counts as done
        } else {
            for (int row = 0; row < h; ++row) {
                const std::size_t first = rowStart(x0, y0 + row);
                for (int col = 0; col < w; ++col)
                    m_out.bare[first + std::size_t(col)] = scratch.colourSum[row * w + col].x;
            }
        }

        // The virtual images: each mirror's unmasked reflection, one level, averaged likewise.
        for (const OutputPlanes::Virtual& image : m_out.virtuals) {
            const ObjectInfo& mirror = m_state.objects[image.geomID];
            for (int i = 0; i < kTilePixels; ++i) scratch.colourSum[i] = glm::vec3(0.0f);
            for (int sample = 0; sample < spp; ++sample) {
                for (int i = 0; i < kTilePixels; ++i) {
                    scratch.sampleColour[i] = glm::vec3(0.0f);
                    scratch.aovPath[i] = false;
                }
                const int n =
                    makeCameraPaths(scratch, x0, y0, w, h, m_offsets[std::size_t(sample)], &mirror);
                tracePaths(scratch, n, 0, image.geomID, true, rays, clock);
                for (int i = 0; i < kTilePixels; ++i)
                    scratch.colourSum[i] += scratch.sampleColour[i];
            }
            if constexpr (kShade) {
                const float inverseSpp = 1.0f / float(spp);
                for (int row = 0; row < h; ++row) {
                    const std::size_t first = rowStart(x0, y0 + row);
                    for (int col = 0; col < w; ++col) {
                        const glm::vec3 c = scratch.colourSum[row * w + col] * inverseSpp;
                        image.r[first + std::size_t(col)] = c.r;
                        image.g[first + std::size_t(col)] = c.g;
                        image.b[first + std::size_t(col)] = c.b;
                    }
                }
            }
        }
    }

private:
    /// Writes one tile row of a plane. Full aligned rows use streaming stores: the image
    /// (11 planes, 88 MiB at 1920 x 1080) is written once and never read back while rendering,
    /// so it should not evict the BVH and the meshes from the caches.
    static void writeRow(float* dst, const float* values, int w) {
        if (w == kTileSize && (reinterpret_cast<std::uintptr_t>(dst) & 15u) == 0) {
            static_assert(kTileSize == 8);
            _mm_stream_ps(dst, _mm_loadu_ps(values));
            _mm_stream_ps(dst + 4, _mm_loadu_ps(values + 4));
            return;
        }
        for (int col = 0; col < w; ++col) dst[col] = values[col];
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
            p.pixel = local.y * w + local.x;
            if (mirror) {
                const VirtualRay ray = virtualRay(camera.eye, dir, mirror->planeNormal,
                                                  mirror->planeD, p.nearLength, p.farLength);
                if (ray.segment.empty()) {  // nothing in front of the plane: background
                    if constexpr (kShade) scratch.sampleColour[p.pixel] = m_scene.background;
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

    /// Starts loading the triangles and then the vertex normals and uvs of the stream's hits.
    /// On a mesh of a million triangles nearly every ray of a tile hits another triangle, and
    /// shading them one after another would wait for each cache miss in turn.
    void prefetchShadingData(const RTCRayHit* rayhits, int n) const {
        for (int i = 0; i < n; ++i) {
            const unsigned geomID = rayhits[i].hit.geomID;
            if (geomID == RTC_INVALID_GEOMETRY_ID) continue;
            __builtin_prefetch(&m_state.objects[geomID].mesh->triangles[rayhits[i].hit.primID]);
        }
        for (int i = 0; i < n; ++i) {
            const unsigned geomID = rayhits[i].hit.geomID;
            if (geomID == RTC_INVALID_GEOMETRY_ID) continue;
            const ObjectInfo& object = m_state.objects[geomID];
            const scenes::Mesh& mesh = *object.mesh;
            const glm::uvec3 tri = mesh.triangles[rayhits[i].hit.primID];
            if (mesh.normals.size() == mesh.positions.size()) {
                __builtin_prefetch(&mesh.normals[tri.x]);
                __builtin_prefetch(&mesh.normals[tri.y]);
                __builtin_prefetch(&mesh.normals[tri.z]);
            }
            if (object.material->texture && mesh.uvs.size() == mesh.positions.size()) {
                __builtin_prefetch(&mesh.uvs[tri.x]);
                __builtin_prefetch(&mesh.uvs[tri.y]);
                __builtin_prefetch(&mesh.uvs[tri.z]);
            }
        }
    }

    /// The lit colour of a surface point (no shadow): albedo(uv) · (ambient + Σ colour·max(0,
    /// n·l)).
    glm::vec3 shade(const ObjectInfo& object, unsigned primID, float u, float v,
                    const glm::vec3& p) const {
        const scenes::Mesh& mesh = *object.mesh;
        const glm::uvec3 tri = mesh.triangles[primID];
        glm::vec3 n;
        if (mesh.normals.size() == mesh.positions.size())
            n = glm::normalize(interpolate(mesh.normals, tri, u, v));
        else
            n = glm::normalize(glm::cross(mesh.positions[tri.y] - mesh.positions[tri.x],
                                          mesh.positions[tri.z] - mesh.positions[tri.x]));
        const scenes::Material& material = *object.material;
        glm::vec3 albedo = material.albedo;
        if (material.texture) {
            const glm::vec2 uv = mesh.uvs.size() == mesh.positions.size()
                                     ? interpolate(mesh.uvs, tri, u, v)
                                     : glm::vec2(0.0f);
            albedo *= scenes::sampleTexture(*material.texture, material.filter, material.wrap, uv);
        }
        glm::vec3 light = m_scene.ambient;
        for (const LightTerm& l : m_lights) {
            // Light::directionTo, inlined: normalize(position - p), or -direction.
            const glm::vec3 toLight = l.point ? glm::normalize(l.vector - p) : l.vector;
            light += l.color * std::max(0.0f, glm::dot(n, toLight));
        }
        return albedo * light;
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

            if constexpr (kShade) prefetchShadingData(scratch.rayhits, n);

            int nextCount = 0;
            int shadowCount = 0;
            for (int i = 0; i < n; ++i) {
                const Path& p = paths[i];
                const RTCRayHit& rh = scratch.rayhits[i];
                const bool aov = kShade && scratch.aovPath[p.pixel];
                if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
                    if constexpr (kShade) {
                        scratch.sampleColour[p.pixel] += p.throughput * m_scene.background;
                        if (aov) finishBackground(scratch.aovs[p.pixel], p.depth);
                    } else {
                        scratch.sampleColour[p.pixel].x = 0.0f;  // the bare loop's pixel write
                    }
                    continue;
                }
                const ObjectInfo& object = m_state.objects[rh.hit.geomID];
                const float t = rh.ray.tfar;
                const glm::vec3 hitPoint = p.org + t * p.dir;
                glm::vec3 lit(0.0f);
                if constexpr (kShade) {
                    lit = shade(object, rh.hit.primID, rh.hit.u, rh.hit.v, hitPoint);
                    if (aov && p.depth == 0)
                        scratch.aovs[p.pixel].mirror = object.mirror ? 1.0f : 0.0f;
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
                        scratch.sampleColour[p.pixel] +=
                            p.throughput * (1.0f - object.reflectance) * lit;
                        q.throughput = p.throughput * object.reflectance;
                    }
                    if (segment.empty()) {  // the far plane ends the path at the mirror
                        if constexpr (kShade) {
                            scratch.sampleColour[p.pixel] += q.throughput * m_scene.background;
                            if (aov) finishBackground(scratch.aovs[p.pixel], q.depth);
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
                    if (aov) {
                        PixelAovs& a = scratch.aovs[p.pixel];
                        a.bounces = float(p.depth);
                        a.objectId = float(rh.hit.geomID + 1);
                        a.receiver = object.receiver ? 1.0f : 0.0f;
                        a.z = (p.length + t) * p.cosPrimary;
                    }
                }
                if (object.shadowTested) {
                    const ShadowRay shadowRay = shadowRayTowards(*m_state.shadowLight, hitPoint);
                    const int k = shadowCount++;
                    scratch.pending[k] = {p.pixel, aov, p.throughput * lit};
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
                    scratch.sampleColour[p.pixel] += p.throughput * lit;
                } else {
                    scratch.sampleColour[p.pixel].x = t;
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
                scratch.sampleColour[pending.pixel] +=
                    occluded ? (1.0f - m_state.shadowAlpha) * pending.weighted : pending.weighted;
                if (pending.aov) {
                    scratch.aovs[pending.pixel].shadow = occluded ? 1.0f : 0.0f;
                    scratch.aovs[pending.pixel].shadowLayers = float(layers);
                }
            } else {
                scratch.sampleColour[pending.pixel].x = occluded ? 1.0f : 0.0f;
            }
        }
    }

    static void finishBackground(PixelAovs& a, int depth) {
        a.bounces = float(depth);
        a.objectId = 0.0f;
        a.receiver = 0.0f;
        a.shadow = 0.0f;
        a.shadowLayers = 0.0f;
        a.z = kInfinity;
    }

    /// A light as shade() reads it: a point light's position or a directional light's -direction.
    struct LightTerm {
        bool point;
        glm::vec3 vector;
        glm::vec3 color;
    };

    static std::vector<LightTerm> makeLightTerms(const scenes::Scene& scene) {
        std::vector<LightTerm> terms;
        for (const scenes::Light& l : scene.lights) {
            const bool point = l.type == scenes::LightType::Point;
            terms.push_back({point, point ? l.position : -l.direction, l.color});
        }
        return terms;
    }

    const TracerState& m_state;
    const scenes::Scene& m_scene;
    std::vector<LightTerm> m_lights;
    const TraceConfig& m_config;
    const std::vector<glm::vec2>& m_offsets;
    int m_aovSample;
    const CameraRays& m_camera;
    const OutputPlanes& m_out;
    RTCScene m_rtcScene;
};

}  // namespace stencilref::raytrace::detail
