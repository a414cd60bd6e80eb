#pragma once
// Private to compare/: the generic metrics pass (compare/metrics.cpp).

#include <memory>
#include <string>
#include <vector>

#include "compare/detail/pixels.h"

namespace stencilref::compare::detail {

/// What the metrics pass is set up with. The AOV entries give names, tolerances and kinds; their
/// planes are given with each band.
struct MetricsInput {
    int width = 0, height = 0;
    Encoder encoder{Space::Srgb};
    std::vector<std::string> colourNames;  ///< the names of the colour lanes
    std::vector<ComparedAov> aovs;
    double failThreshold = 0.0;  ///< in the compared space (1/255 units already divided)
    double warnThreshold = 0.0;
    /// Keep every pixel's PixelState (the diagnosis and the class map need it).
    bool keepState = false;
    int threads = 0;
};

struct RowPartial;

/// The metrics pass, fed in bands of rows (the whole image being one band). It leaves the
/// metrics (percentiles still to fill), the colour errors, and per pixel the PixelState that the
/// diagnosis starts from.
class MetricsPass {
public:
    explicit MetricsPass(MetricsInput input);
    ~MetricsPass();
    MetricsPass(const MetricsPass&) = delete;
    MetricsPass& operator=(const MetricsPass&) = delete;

    /// Measures rows y0 .. y0 + count − 1. The colour planes and the AOV entries' planes point at
    /// the first pixel of row y0.
    void addRows(const ColourPlanes& reference, const ColourPlanes& test,
                 const std::vector<ComparedAov>& aovs, int y0, int count);
    /// Combines the rows in row order into metrics and channels, once every row is in.
    void finish();

    Metrics metrics;
    std::vector<ChannelResult> channels;
    /// Per row, the nonzero colour errors (the largest |Δ| of a pixel), for the percentiles.
    std::vector<std::vector<float>> nonzeroErrors;
    /// Finite pixels whose colour error is 0.
    std::size_t zeroErrors = 0;
    /// PixelState bits of every pixel, when MetricsInput::keepState.
    std::unique_ptr<std::uint8_t[]> state;

private:
    MetricsInput m_in;
    std::vector<RowPartial> m_rows;
};

/// Sets p50, p95 and p99 from the colour errors the pass kept.
void fillPercentiles(Metrics& metrics, const MetricsPass& pass, int threads);

}  // namespace stencilref::compare::detail
