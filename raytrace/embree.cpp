// The Embree side of the ray tracer: the device and its callbacks, the filter functions, the
// scene build (one triangle geometry per object, geometry id = objectId - 1) and the tile-pair
// scheduler that both tile loops run on.

#include <algorithm>
#include <chrono>
#include <cstring>
#include <thread>

#include <fmt/format.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "core/error.h"
#include "core/threads.h"
#include "raytrace/detail/embree.h"
#include "scenes/limits.h"
#include "scenes/matrices.h"

namespace stencilref::raytrace {
namespace detail {

const char* errorText(RTCError code) {
    switch (code) {
        case RTC_ERROR_NONE:
            return "no error";
        case RTC_ERROR_UNKNOWN:
            return "unknown error";
        case RTC_ERROR_INVALID_ARGUMENT:
            return "invalid argument";
        case RTC_ERROR_INVALID_OPERATION:
            return "invalid operation";
        case RTC_ERROR_OUT_OF_MEMORY:
            return "out of memory";
        case RTC_ERROR_UNSUPPORTED_CPU:
            return "unsupported CPU";
        case RTC_ERROR_CANCELLED:
            return "operation cancelled";
    }
    return "unrecognised error code";
}

Device::Device() {
    // start_threads=1: Embree starts its TBB threads now, not inside the first timed build.
    m_device = rtcNewDevice("start_threads=1");
    if (!m_device)
        throw Error("", fmt::format("embree: cannot create a device: {}",
                                    errorText(rtcGetDeviceError(nullptr))));
    rtcSetDeviceErrorFunction(m_device, &Device::onError, this);
    rtcSetDeviceMemoryMonitorFunction(m_device, &Device::onMemory, this);
}

Device::~Device() {
    if (m_device) rtcReleaseDevice(m_device);
}

void Device::onError(void* self, RTCError code, const char* message) {
    auto* device = static_cast<Device*>(self);
    std::lock_guard lock(device->m_mutex);
    if (device->m_error != RTC_ERROR_NONE) return;  // keep the first
    device->m_error = code;
    device->m_message = message ? message : "";
}

bool Device::onMemory(void* self, ssize_t bytes, bool /*post*/) {
    auto* device = static_cast<Device*>(self);
    const std::int64_t now = device->m_bytes.fetch_add(bytes) + bytes;
    std::int64_t peak = device->m_peak.load();
    while (now > peak && !device->m_peak.compare_exchange_weak(peak, now)) {
    }
    return true;
}

void Device::throwIfError(const char* what) const {
    std::lock_guard lock(m_mutex);
    if (m_error == RTC_ERROR_NONE) return;
    std::string text = fmt::format("embree: {}: {}", what, errorText(m_error));
    if (!m_message.empty()) text += fmt::format(" ({})", m_message);
    m_error = RTC_ERROR_NONE;
    m_message.clear();
    throw Error("", text);
}

// Filter functions. Embree may call them with N > 1 even for 1M streams (it packs coherent
// streams into packets), so each handles a packet; valid[i] == 0 marks an inactive lane.

void cameraFilter(const RTCFilterFunctionNArguments* args) {
    const auto* context = reinterpret_cast<const CameraContext*>(args->context);
    const unsigned n = args->N;
    for (unsigned i = 0; i < n; ++i) {
        if (args->valid[i] == 0) continue;
        const float facing = RTCHitN_Ng_x(args->hit, n, i) * RTCRayN_dir_x(args->ray, n, i) +
                             RTCHitN_Ng_y(args->hit, n, i) * RTCRayN_dir_y(args->ray, n, i) +
                             RTCHitN_Ng_z(args->hit, n, i) * RTCRayN_dir_z(args->ray, n, i);
        // Ng is the CCW front face's normal: a front face is seen when facing < 0.
        if (!(facing < 0.0f) || RTCHitN_geomID(args->hit, n, i) == context->excludeGeomID)
            args->valid[i] = 0;
    }
}

void shadowSelfFilter(const RTCFilterFunctionNArguments* args) {
    const auto* context = reinterpret_cast<const ShadowContext*>(args->context);
    const unsigned n = args->N;
    for (unsigned i = 0; i < n; ++i) {
        if (args->valid[i] == 0) continue;
        if (RTCHitN_geomID(args->hit, n, i) == context->sourceGeomID[RTCRayN_id(args->ray, n, i)])
            args->valid[i] = 0;
    }
}

void layersFilter(const RTCFilterFunctionNArguments* args) {
    const auto* context = reinterpret_cast<const ShadowContext*>(args->context);
    const unsigned n = args->N;
    for (unsigned i = 0; i < n; ++i) {
        if (args->valid[i] == 0) continue;
        args->valid[i] = 0;  // record and go on: traversal must report every surface
        const unsigned id = RTCRayN_id(args->ray, n, i);
        const unsigned geomID = RTCHitN_geomID(args->hit, n, i);
        if (context->sourceGeomID && geomID == context->sourceGeomID[id]) continue;
        const unsigned primID = RTCHitN_primID(args->hit, n, i);
        LayerRecord& record = context->records[id];
        bool seen = false;
        for (int k = 0; k < record.count && !seen; ++k)
            seen = record.hits[k].geomID == geomID && record.hits[k].primID == primID;
        if (seen) continue;  // a primitive split into several BVH leaves reports once per leaf
        if (record.count == LayerRecord::kCapacity) {
            record.overflow = true;
            continue;
        }
        record.hits[record.count++] = {RTCRayN_tfar(args->ray, n, i), geomID, primID};
    }
}

int countLayers(LayerRecord& record, float epsilon) {
    if (record.count == 0) return 0;
    std::sort(record.hits, record.hits + record.count,
              [](const LayerHit& a, const LayerHit& b) { return a.t < b.t; });
    int layers = 1;
    float clusterStart = record.hits[0].t;
    for (int k = 1; k < record.count; ++k) {
        // Hits within epsilon of the first hit of a cluster are one surface (an edge or a
        // diagonal shared by two triangles reports both at the same t).
        if (record.hits[k].t - clusterStart > epsilon) {
            ++layers;
            clusterStart = record.hits[k].t;
        }
    }
    if (record.overflow) layers = kMaxShadowLayers;
    return std::min(layers, kMaxShadowLayers);
}

int resolveThreads(int requested) { return usableThreads(requested); }

void forEachTilePair(int width, int height, int threads, const std::function<void(float)>& progress,
                     const std::function<void(int, int)>& pairBody) {
    const int tilesX = (width + kTileSize - 1) / kTileSize;
    const int tilesY = (height + kTileSize - 1) / kTileSize;
    const int pairsX = (tilesX + 1) / 2;
    const std::uint64_t tileCount = std::uint64_t(tilesX) * std::uint64_t(tilesY);
    std::atomic<std::uint64_t> done{0};
    std::atomic<int> reportedPercent{-1};
    std::mutex progressMutex;
    auto report = [&](std::uint64_t finished) {
        const int percent = int(finished * 100 / tileCount);
        if (percent <= reportedPercent.load(std::memory_order_relaxed)) return;
        std::unique_lock lock(progressMutex, std::try_to_lock);
        if (!lock.owns_lock() || percent <= reportedPercent.load()) return;
        reportedPercent.store(percent);
        progress(float(percent) / 100.0f);
    };

    tbb::task_arena arena(threads);
    arena.execute([&] {
        tbb::parallel_for(
            tbb::blocked_range2d<int>(0, tilesY, 1, 0, pairsX, 1),
            [&](const tbb::blocked_range2d<int>& range) {
                FlushDenormals flush;
                for (int ty = range.rows().begin(); ty != range.rows().end(); ++ty)
                    for (int px = range.cols().begin(); px != range.cols().end(); ++px) {
                        pairBody(px, ty);
                        if (progress) {
                            const std::uint64_t tiles = std::min(2, tilesX - 2 * px);
                            report(done.fetch_add(tiles, std::memory_order_relaxed) + tiles);
                        }
                    }
                _mm_sfence();  // the task's streaming stores are visible when it ends
            });
    });
    if (progress && reportedPercent.load() < 100) progress(1.0f);
}

}  // namespace detail

namespace {

/// Diagonal of everything a ray can start from or go to: objects, the eye, point lights.
float sceneDiagonal(const scenes::Scene& scene) {
    scenes::Bounds bounds = scene.bounds();
    bounds.extend(scene.camera.eye);
    for (const scenes::Light& light : scene.lights)
        if (light.type == scenes::LightType::Point) bounds.extend(light.position);
    return std::max(bounds.diagonal(), 1e-3f);
}

}  // namespace

struct Tracer::Impl : detail::TracerState {};

const detail::TracerState& detail::tracerState(const Tracer& tracer) { return *tracer.m_impl; }

Tracer::Tracer(const scenes::Scene& scene, int threads) : m_impl(std::make_unique<Impl>()) {
    using namespace detail;
    Impl& s = *m_impl;
    // Validated once here; the tile loop trusts the scene's indices and per-vertex attributes.
    scenes::validateScene(scene, scene.path.string());
    s.scene = &scene;
    s.epsilon = kEpsilonRelative * sceneDiagonal(scene);
    s.buildThreads = resolveThreads(threads);
    if (scene.shadow) {
        s.shadowLight = &scene.lights[std::size_t(scene.shadow->light)];
        s.shadowAlpha = scene.shadow->alpha;
    }

    const auto start = std::chrono::steady_clock::now();
    RTCDevice device = s.device.get();
    s.rtcScene = std::make_unique<SceneHandle>(rtcNewScene(device));
    RTCScene rtcScene = s.rtcScene->get();
    s.device.throwIfError("creating the scene");
    // ROBUST: watertight triangle tests, so rays through shared edges and face diagonals never
    // slip through a mesh (the ground truth must not have cracks); costs 1-5 % on streams.
    rtcSetSceneFlags(rtcScene,
                     RTCSceneFlags(RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION | RTC_SCENE_FLAG_ROBUST));
    rtcSetSceneBuildQuality(rtcScene, RTC_BUILD_QUALITY_MEDIUM);

    s.objects.resize(scene.objects.size());
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const scenes::Object& object = scene.objects[i];
        ObjectInfo& info = s.objects[i];
        info.mesh = &object.mesh;
        info.material = &scene.materials[std::size_t(object.material)];
        info.mirror = object.mirror;
        info.receiver = object.receiver;
        info.caster = object.castsShadow;
        info.reflectance = object.reflectance;
        info.planeNormal = glm::vec3(object.plane);
        info.planeD = object.plane.w;
        info.shadowTested = object.receiver && s.shadowLight &&
                            scenes::lightSide(object.plane, s.shadowLight->homogeneous()) > 0.0f;
        if (info.shadowTested && info.caster) s.anySelfCaster = true;

        const scenes::Mesh& mesh = object.mesh;
        if (mesh.triangles.empty()) continue;  // no geometry: its id stays free
        RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        // Vertices are copied (Embree reads 16 bytes per vertex, so its buffer is padded);
        // indices are shared with the mesh.
        auto* vertices = static_cast<float*>(
            rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                    3 * sizeof(float), mesh.positions.size()));
        s.device.throwIfError("allocating a vertex buffer");
        std::memcpy(vertices, mesh.positions.data(), mesh.positions.size() * sizeof(glm::vec3));
        static_assert(sizeof(glm::uvec3) == 3 * sizeof(unsigned));
        rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                   mesh.triangles.data(), 0, sizeof(glm::uvec3),
                                   mesh.triangles.size());
        rtcSetGeometryMask(geometry, kMaskVisible | (info.caster ? kMaskCaster : 0u));
        rtcCommitGeometry(geometry);
        rtcAttachGeometryByID(rtcScene, geometry, unsigned(i));
        s.device.throwIfError("creating a triangle geometry");
        STENCILREF_CHECK(rtcGetGeometry(rtcScene, unsigned(i)) == geometry);  // id = objectId - 1
        rtcReleaseGeometry(geometry);  // the scene keeps its reference
    }

    tbb::task_arena arena(s.buildThreads);
    arena.execute([&] {
        FlushDenormals flush;
        rtcCommitScene(rtcScene);
    });
    s.device.throwIfError("building the scene");
    s.buildSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Tracer::~Tracer() = default;

float Tracer::epsilon() const { return m_impl->epsilon; }

std::string embreeVersion() { return RTC_VERSION_STRING; }

void validateConfig(const TraceConfig& config) {
    scenes::checkRenderLimits({config.spp, config.maxDepth, config.threads});
}

}  // namespace stencilref::raytrace
