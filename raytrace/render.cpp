// Tracer::render and Tracer::traceBare: the tile loop of detail/tile_tracer.h over the image,
// the output channels and the metadata of docs/aov.md.

#include <chrono>
#include <cmath>

#include <fmt/format.h>
#include <tbb/enumerable_thread_specific.h>

#include "core/aov.h"
#include "core/error.h"
#include "raytrace/detail/tile_tracer.h"
#include "raytrace/raytrace.h"

namespace stencilref::raytrace {
namespace {

using namespace detail;

/// The index of the centre sample (0.5, 0.5) among the offsets, or -1.
int findCentreSample(const std::vector<glm::vec2>& offsets) {
    for (std::size_t i = 0; i < offsets.size(); ++i)
        if (offsets[i] == glm::vec2(0.5f)) return int(i);
    return -1;
}

/// Runs the tile tracer over the whole image; returns the wall-clock seconds.
template <bool kShade>
double runTiles(const TracerState& state, const TraceConfig& config, const OutputPlanes& out,
                TraceStats& stats, const std::function<void(float)>& progress) {
    const scenes::Camera& camera = state.scene->camera;
    const std::vector<glm::vec2> offsets = scenes::sampleOffsets(config.spp);
    const scenes::CameraRays cameraRays(camera);
    const TileTracer<kShade> tracer(state, config, offsets, findCentreSample(offsets), cameraRays,
                                    out);
    struct Worker {
        TileScratch scratch;
        WorkerTotals totals;
    };
    tbb::enumerable_thread_specific<Worker> workers;
    const int threads = resolveThreads(config.threads);

    const auto start = std::chrono::steady_clock::now();
    forEachTilePair(camera.width, camera.height, threads, progress, [&](int px, int ty) {
        Worker& worker = workers.local();
        worker.totals.clock.enabled = config.timePhases;
        tracer.tracePair(px, ty, worker.scratch, worker.totals.rays, worker.totals.clock);
    });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    stats.width = camera.width;
    stats.height = camera.height;
    stats.threads = threads;
    WorkerTotals totals;
    for (const Worker& worker : workers) totals.add(worker.totals);
    stats.rays = totals.rays;
    stats.renderSeconds = seconds;
    stats.buildSeconds = state.buildSeconds;
    stats.embreeBytes = state.device.bytes();
    if (config.timePhases) totals.fillPhaseSeconds(stats, seconds);
    return seconds;
}

}  // namespace

Image Tracer::render(const TraceConfig& config, TraceStats* stats) const {
    validateConfig(config);
    const TracerState& state = *m_impl;
    const scenes::Scene& scene = *state.scene;
    const scenes::Camera& camera = scene.camera;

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

    TraceStats local;
    runTiles<true>(state, config, out, local, config.progress);
    state.device.throwIfError("tracing");
    if (stats) *stats = local;

    const std::vector<glm::vec2> offsets = scenes::sampleOffsets(config.spp);
    aov::Provenance provenance;
    provenance.renderer = "raytrace";
    provenance.spp = config.spp;
    provenance.sampleOffsets = offsets;
    provenance.maxDepth = config.maxDepth;
    provenance.layers = config.layers;
    provenance.sceneFile = scene.path.string();
    provenance.sceneHash = scene.contentHash;
    if (scene.shadow) provenance.shadowAlpha = scene.shadow->alpha;
    auto& meta = image.metadata();
    aov::writeCommonMetadata(meta, provenance);
    meta[aov::kMetaEmbreeVersion] = embreeVersion();
    return image;
}

TraceStats Tracer::traceBare(const TraceConfig& config) const {
    validateConfig(config);
    const scenes::Camera& camera = m_impl->scene->camera;
    std::vector<float> pixels(std::size_t(camera.width) * std::size_t(camera.height), 0.0f);
    OutputPlanes out;
    out.width = camera.width;
    out.bare = pixels.data();
    TraceStats stats;
    runTiles<false>(*m_impl, config, out, stats, {});
    m_impl->device.throwIfError("tracing");
    return stats;
}

Image trace(const scenes::Scene& scene, const TraceConfig& config, TraceStats* stats) {
    validateConfig(config);
    const Tracer tracer(scene, config.threads);
    return tracer.render(config, stats);
}

}  // namespace stencilref::raytrace
