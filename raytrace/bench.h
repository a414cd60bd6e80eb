#pragma once
/// Benchmark instrumentation of the ray tracer, for `stencilref bench trace` (docs/performance.md):
/// the renderer with each kind of ray timed, a bare Embree loop that traces exactly the
/// renderer's rays and nothing else, and the Embree build and memory figures. Rendering needs
/// none of it (raytrace/raytrace.h).

#include <cstddef>

#include "raytrace/raytrace.h"

namespace stencilref::raytrace {

/// Wall-clock seconds attributed to each kind of ray (its generation, its tracing and the work
/// on its hits), shared out pro rata of the cycles measured in each phase over all threads;
/// they add up to about TraceStats::renderSeconds.
struct PhaseSeconds {
    double primary = 0.0;
    double shadow = 0.0;
    double reflection = 0.0;
    double virtualRays = 0.0;
};

/// The figures of one timed run.
struct TimedRun {
    TraceStats stats;
    PhaseSeconds phases;
};

/// Renders exactly as Tracer::render does (the image is made, then dropped) and times each kind
/// of ray; timing costs about 1 %. Throws as render() does.
TimedRun renderTimed(const Tracer& tracer, const TraceConfig& config);

/// Traces exactly the rays Tracer::render traces for `config` (same queries, same filters, same
/// tiles and streams) and does nothing else: no shading, no AOVs, one float per pixel written;
/// timed like renderTimed. `config.layers` picks the layered shadow query; colour-only details
/// (spp weights, textures) do not change the rays.
TimedRun traceBare(const Tracer& tracer, const TraceConfig& config);

/// Seconds the Tracer's build took.
double buildSeconds(const Tracer& tracer);
/// Bytes Embree holds now (BVH and its vertex copies), from its memory monitor.
std::size_t embreeBytes(const Tracer& tracer);
/// The most bytes Embree held since the Tracer was made.
std::size_t embreePeakBytes(const Tracer& tracer);

}  // namespace stencilref::raytrace
