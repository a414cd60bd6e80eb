#pragma once
// Private to compare/: the generic metrics pass (compare/metrics.cpp).

#include <string>
#include <vector>

#include "compare/detail/pixels.h"

namespace stencilref::compare::detail {

/// What the metrics pass reads.
struct MetricsInput {
    int width = 0, height = 0;
    ColourPlanes reference, test;
    Encoder encoder{Space::Srgb};
    std::vector<std::string> colourNames;  ///< the names of the colour lanes
    std::vector<ComparedAov> aovs;
    double failThreshold = 0.0;  ///< in the compared space (1/255 units already divided)
    double warnThreshold = 0.0;
    int threads = 0;
};

/// What it leaves: the metrics (percentiles still to fill) and, per pixel, the colour error and
/// the PixelState that the diagnosis starts from.
struct MetricsPass {
    Metrics metrics;
    std::vector<ChannelResult> channels;
    std::vector<float> error;  ///< largest colour |Δ| per pixel; NaN where a colour is nonfinite
    std::vector<std::uint8_t> state;
};

/// Measures every pixel.
MetricsPass measure(const MetricsInput& input);

/// Sets p50, p95 and p99 from the per-pixel errors, reordering `error` (its last use).
void fillPercentiles(Metrics& metrics, std::vector<float>& error);

}  // namespace stencilref::compare::detail
