#pragma once
/// Private to raytrace/: the Embree 3 C API behind small RAII owners, the per-object tables the
/// tile loops read, the intersection contexts with their filter functions, and the ray set-up
/// shared by the renderer and the bare benchmark loop (so that both trace exactly the same rays).
///
/// Embree conventions checked on Debian's 3.13.5 (tests/raytrace/embree_test.cpp): a triangle's
/// geometric normal Ng = cross(v1 - v0, v2 - v0), i.e. the normal of the counter-clockwise front
/// face, so a ray sees the front face when dot(Ng, dir) < 0; hit.u weights v1 and hit.v weights v2.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>
#include <glm/glm.hpp>

#include "raytrace/raytrace.h"
#include "scenes/scenes.h"

namespace stencilref::raytrace::detail {

/// Embree's error codes as text (Embree 3 has no rtcGetErrorString).
const char* errorText(RTCError code);

/// Geometry mask bits: every object is visible to camera and reflection rays; shadow rays see
/// only casters.
inline constexpr unsigned kMaskVisible = 1u;
inline constexpr unsigned kMaskCaster = 2u;

/// One RTCDevice with an error callback that records the first error and a memory monitor.
class Device {
public:
    Device();
    ~Device();
    Device(const Device&) = delete;
    Device& operator=(const Device&) = delete;

    RTCDevice get() const { return m_device; }
    /// Throws stencilref::Error with our text if Embree reported an error since the last check.
    void throwIfError(const char* what) const;

    std::size_t bytes() const { return std::size_t(std::max<std::int64_t>(0, m_bytes.load())); }
    std::size_t peakBytes() const { return std::size_t(std::max<std::int64_t>(0, m_peak.load())); }

private:
    static void onError(void* self, RTCError code, const char* message);
    static bool onMemory(void* self, ssize_t bytes, bool post);

    RTCDevice m_device = nullptr;
    mutable std::mutex m_mutex;
    mutable RTCError m_error = RTC_ERROR_NONE;
    mutable std::string m_message;
    std::atomic<std::int64_t> m_bytes{0};
    std::atomic<std::int64_t> m_peak{0};
};

/// Owns an RTCScene.
class SceneHandle {
public:
    explicit SceneHandle(RTCScene scene) : m_scene(scene) {}
    ~SceneHandle() {
        if (m_scene) rtcReleaseScene(m_scene);
    }
    SceneHandle(const SceneHandle&) = delete;
    SceneHandle& operator=(const SceneHandle&) = delete;
    RTCScene get() const { return m_scene; }

private:
    RTCScene m_scene = nullptr;
};

/// What the tile loops need to know about one object, in geometry-id order.
struct ObjectInfo {
    const scenes::Mesh* mesh = nullptr;
    const scenes::Material* material = nullptr;
    bool mirror = false;
    bool receiver = false;
    bool caster = false;
    /// A receiver whose front side faces the shadow light: its points get a shadow ray.
    bool shadowTested = false;
    float reflectance = 1.0f;
    glm::vec3 planeNormal{0.0f};
    float planeD = 0.0f;
};

/// A hit recorded by the layers filter.
struct LayerHit {
    float t;
    unsigned geomID;
    unsigned primID;
};

/// The raw hits of one layered shadow ray (distinct primitives; counting merges them along t).
struct LayerRecord {
    static constexpr int kCapacity = 2 * kMaxShadowLayers;
    int count = 0;
    bool overflow = false;
    LayerHit hits[kCapacity];
};

/// Camera and reflection rays: back faces and `excludeGeomID` are rejected (cameraFilter).
struct CameraContext {
    RTCIntersectContext base;
    unsigned excludeGeomID = RTC_INVALID_GEOMETRY_ID;
};

/// Shadow rays: `sourceGeomID[ray.id]` (a receiver that is also a caster) is rejected, and with
/// layers every other hit is recorded into `records[ray.id]` and rejected so traversal goes on.
struct ShadowContext {
    RTCIntersectContext base;
    const unsigned* sourceGeomID = nullptr;
    LayerRecord* records = nullptr;
};

void cameraFilter(const RTCFilterFunctionNArguments* args);
void shadowSelfFilter(const RTCFilterFunctionNArguments* args);
void layersFilter(const RTCFilterFunctionNArguments* args);

inline void initCameraContext(CameraContext& context, unsigned excludeGeomID) {
    rtcInitIntersectContext(&context.base);
    context.base.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    context.base.filter = cameraFilter;
    context.excludeGeomID = excludeGeomID;
}

/// `anySelfCaster`: some shadow-tested receiver is also a caster (else no filter is needed
/// for plain occlusion).
inline void initShadowContext(ShadowContext& context, bool layers, bool anySelfCaster,
                              const unsigned* sourceGeomID, LayerRecord* records) {
    rtcInitIntersectContext(&context.base);
    context.base.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    context.base.filter = layers ? layersFilter : (anySelfCaster ? shadowSelfFilter : nullptr);
    context.sourceGeomID = anySelfCaster ? sourceGeomID : nullptr;
    context.records = records;
}

/// Number of distinct caster surfaces in a layer record: hits sorted by t, merged when closer
/// than `epsilon` along the ray; saturates at kMaxShadowLayers.
int countLayers(LayerRecord& record, float epsilon);

/// Sets FTZ/DAZ for the lifetime of the object and restores the previous mode (Embree's
/// recommendation for every thread that traces; restoring keeps other TBB users unaffected).
class FlushDenormals {
public:
    FlushDenormals() : m_saved(_mm_getcsr()) {
        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    }
    ~FlushDenormals() { _mm_setcsr(m_saved); }
    FlushDenormals(const FlushDenormals&) = delete;
    FlushDenormals& operator=(const FlushDenormals&) = delete;

private:
    unsigned m_saved;
};

// ---- Ray set-up shared by the renderer and the bare benchmark loop ----

inline constexpr float kInfinity = std::numeric_limits<float>::infinity();
/// Tiles are 8 × 8 pixels, traced in 4 × 4 block order (docs/performance.md says why).
inline constexpr int kTileSize = 8;
inline constexpr int kTilePixels = kTileSize * kTileSize;

/// Pixel offset (x, y) inside a tile of the i-th ray in 4 × 4 block order.
inline glm::ivec2 tilePixel(int i) {
    const int block = i >> 4;
    const int inBlock = i & 15;
    return {(block & 1) * 4 + (inBlock & 3), (block >> 1) * 4 + (inBlock >> 2)};
}

inline void setRay(RTCRay& ray, const glm::vec3& org, const glm::vec3& dir, float tnear, float tfar,
                   unsigned mask, unsigned id) {
    ray.org_x = org.x;
    ray.org_y = org.y;
    ray.org_z = org.z;
    ray.tnear = tnear;
    ray.dir_x = dir.x;
    ray.dir_y = dir.y;
    ray.dir_z = dir.z;
    ray.time = 0.0f;
    ray.tfar = tfar;
    ray.mask = mask;
    ray.id = id;
    ray.flags = 0;
}

inline void setRayHit(RTCRayHit& rayhit, const glm::vec3& org, const glm::vec3& dir, float tnear,
                      float tfar, unsigned mask, unsigned id) {
    setRay(rayhit.ray, org, dir, tnear, tfar, mask, id);
    rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rayhit.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rayhit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

/// The t range of a path segment: the unfolded path may only end in [nearLength, farLength]
/// (path lengths of the near and far planes along the primary direction), and a secondary
/// segment starts `epsilon` off its surface. Empty when tfar <= tnear.
struct Segment {
    float tnear;
    float tfar;
    bool empty() const { return !(tfar > tnear); }
};

inline Segment secondarySegment(float pathLength, float nearLength, float farLength,
                                float epsilon) {
    return {std::max(epsilon, nearLength - pathLength), farLength - pathLength};
}

/// Mirror reflection of direction `d` about a plane with unit normal `n`.
inline glm::vec3 reflectDirection(const glm::vec3& d, const glm::vec3& n) {
    return d - 2.0f * glm::dot(n, d) * n;
}

/// The shadow ray from receiver point p towards the shadow light: unit direction and tfar
/// (the distance to a point light; +inf for a directional light).
struct ShadowRay {
    glm::vec3 dir;
    float tfar;
};

inline ShadowRay shadowRayTowards(const scenes::Light& light, const glm::vec3& p) {
    if (light.type == scenes::LightType::Point) {
        const glm::vec3 toLight = light.position - p;
        const float distance = glm::length(toLight);
        return {toLight / distance, distance};
    }
    return {-light.direction, kInfinity};
}

/// The virtual camera ray of mirror plane (n, d): from the reflected eye along the reflected
/// direction, limited to the world in front of the plane and to [nearLength, farLength].
struct VirtualRay {
    glm::vec3 org;
    glm::vec3 dir;
    Segment segment;
};

inline VirtualRay virtualRay(const glm::vec3& eye, const glm::vec3& dir, const glm::vec3& n,
                             float d, float nearLength, float farLength) {
    VirtualRay ray;
    ray.org = eye - 2.0f * (glm::dot(n, eye) + d) * n;
    ray.dir = reflectDirection(dir, n);
    // s(t) = n.(org + t dir) + d must be > 0 (in front of the mirror plane).
    const float s0 = glm::dot(n, ray.org) + d;
    const float slope = glm::dot(n, ray.dir);
    float lo = nearLength;
    float hi = farLength;
    if (slope > 0.0f) {
        lo = std::max(lo, -s0 / slope);
    } else if (slope < 0.0f) {
        hi = std::min(hi, -s0 / slope);
    } else if (!(s0 > 0.0f)) {
        hi = lo;  // parallel to the plane and behind it: nothing
    }
    ray.segment = {lo, hi};
    return ray;
}

/// The state a Tracer shares between its renders and the benchmark loops.
struct TracerState {
    const scenes::Scene* scene = nullptr;
    Device device;
    std::unique_ptr<SceneHandle> rtcScene;
    std::vector<ObjectInfo> objects;  ///< by geometry id = objectId - 1
    float epsilon = 0.0f;
    bool anySelfCaster = false;  ///< a shadow-tested receiver also casts shadows
    const scenes::Light* shadowLight = nullptr;
    float shadowAlpha = 0.0f;
    double buildSeconds = 0.0;
    int buildThreads = 0;
};

/// Worker threads for `requested` (0 = all cores), as usableThreads gives them: never more than
/// TBB runs, so that the count reported is the count used.
int resolveThreads(int requested);

/// Runs `pairBody(pairX, tileY)` over every pair of horizontally adjacent 8 × 8 tiles of a
/// width × height image (tiles 2 pairX and 2 pairX + 1 of tile row tileY; a row's last pair
/// may hold one tile) with `threads` workers, FTZ/DAZ set in each task, and calls `progress`
/// (if any) serially with the fraction of tiles done. Bodies may use streaming stores: each
/// task fences them before it ends.
void forEachTilePair(int width, int height, int threads, const std::function<void(float)>& progress,
                     const std::function<void(int, int)>& pairBody);

}  // namespace stencilref::raytrace::detail
