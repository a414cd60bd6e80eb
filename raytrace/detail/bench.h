#pragma once
/// Private to raytrace/: what the renderer's timed run (renderTimed, render.cpp) and the bare
/// loop share of the benchmark's figures (raytrace/bench.h), implemented in raytrace/bench.cpp.

#include "raytrace/bench.h"
#include "raytrace/detail/tile_loop.h"

namespace stencilref::raytrace::detail {

/// `wallSeconds` shared out pro rata of the clock's ticks per phase.
PhaseSeconds sharePhaseSeconds(const PhaseClock& clock, double wallSeconds);

}  // namespace stencilref::raytrace::detail
