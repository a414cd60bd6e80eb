#pragma once
// Private to compare/: the generic metrics pass (compare/metrics.cpp).

#include <memory>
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
    bool keepState =
        false;  ///< keep every pixel's PixelState (the diagnosis and class map need it)
    int threads = 0;
};

/// What it leaves: the metrics (percentiles still to fill), the colour errors, and per pixel the
/// PixelState that the diagnosis starts from.
struct MetricsPass {
    Metrics metrics;
    std::vector<ChannelResult> channels;
    /// Per row, the nonzero colour errors (the largest |Δ| of a pixel), for the percentiles.
    std::vector<std::vector<float>> nonzeroErrors;
    /// Finite pixels whose colour error is 0.
    std::size_t zeroErrors = 0;
    /// PixelState bits of every pixel, when MetricsInput::keepState.
    std::unique_ptr<std::uint8_t[]> state;
};

/// Measures every pixel.
MetricsPass measure(const MetricsInput& input);

/// Sets p50, p95 and p99 from the colour errors the pass kept.
void fillPercentiles(Metrics& metrics, const MetricsPass& pass, int threads);

}  // namespace stencilref::compare::detail
