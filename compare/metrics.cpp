// The generic metrics: one pass over every pixel, in parallel rows. Each row keeps its own
// sums, counts and maximum; the rows are combined in row order, so the figures are the same
// bytes whatever the thread count. Nonfinite pixels are counted per channel and left out of the
// sums, so that no metric comes out NaN because of them.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "compare/detail/metrics.h"

namespace stencilref::compare::detail {

namespace {

struct MaxCandidate {
    double value = -1.0;  ///< below every |Δ|, so the first pixel sets it
    std::size_t index = 0;
    int lane = 0;
    float reference = 0.0f, test = 0.0f;

    /// Keeps the larger; on a tie the earlier one (rows are merged in order).
    void offer(const MaxCandidate& other) {
        if (other.value > value) *this = other;
    }
};

struct AovPartial {
    double sumAbs = 0.0;
    std::size_t counted = 0;
    std::size_t over = 0;
    MaxCandidate max;
};

struct RowPartial {
    double sumAbs = 0.0, sumSq = 0.0;
    std::size_t finite = 0, overWarn = 0, overFail = 0, nonfinite = 0;
    MaxCandidate max;
    std::vector<std::size_t> nonfiniteRef, nonfiniteTest;  ///< colour lanes, then the AOVs
    std::vector<AovPartial> aovs;
};

}  // namespace

MetricsPass measure(const MetricsInput& in) {
    const std::size_t width = std::size_t(in.width);
    const std::size_t pixels = width * std::size_t(in.height);
    const int lanes = in.reference.count;
    const std::size_t slots = std::size_t(lanes) + in.aovs.size();
    const float failT = float(in.failThreshold);
    const float warnT = float(in.warnThreshold);

    MetricsPass out;
    out.error.assign(pixels, 0.0f);
    out.state.assign(pixels, kPasses);
    std::vector<RowPartial> rows(std::size_t(in.height));

    forEachRow(in.height, in.threads, [&](int y) {
        RowPartial& row = rows[std::size_t(y)];
        row.nonfiniteRef.assign(slots, 0);
        row.nonfiniteTest.assign(slots, 0);
        row.aovs.resize(in.aovs.size());
        const std::size_t begin = std::size_t(y) * width;
        for (std::size_t i = begin; i < begin + width; ++i) {
            const simd::vfloat4 r = in.reference.load(i);
            const simd::vfloat4 t = in.test.load(i);
            const simd::vbool4 finiteR = finiteLanes(r), finiteT = finiteLanes(t);
            bool colourFinite = true;
            for (int c = 0; c < lanes; ++c) {
                if (!finiteR[c]) ++row.nonfiniteRef[std::size_t(c)], colourFinite = false;
                if (!finiteT[c]) ++row.nonfiniteTest[std::size_t(c)], colourFinite = false;
            }
            std::uint8_t state = kPasses;
            bool warns = false;
            if (colourFinite) {
                // Equal stored values are equal in any space: skip the transfer function.
                const simd::vfloat4 d =
                    simd::all(r == t) ? simd::vfloat4::Zero()
                                      : simd::abs(in.encoder.encode(r) - in.encoder.encode(t));
                const float e = maxLane(d, lanes);
                out.error[i] = e;
                double sumAbs = 0.0, sumSq = 0.0;
                for (int c = 0; c < lanes; ++c) {
                    sumAbs += double(d[c]);
                    sumSq += double(d[c]) * double(d[c]);
                }
                row.sumAbs += sumAbs;
                row.sumSq += sumSq;
                ++row.finite;
                if (double(e) > row.max.value) {
                    int lane = 0;
                    for (int c = 1; c < lanes; ++c)
                        if (d[c] > d[lane]) lane = c;
                    const simd::vfloat4 er = in.encoder.encode(r), et = in.encoder.encode(t);
                    row.max = {double(e), i, lane, er[lane], et[lane]};
                }
                warns = e > warnT;
                if (e > failT) state = kFails;
            } else {
                out.error[i] = std::numeric_limits<float>::quiet_NaN();
                state = kNonfinite;
            }
            for (std::size_t k = 0; k < in.aovs.size(); ++k) {
                const ComparedAov& aov = in.aovs[k];
                const float a = aov.reference[i], b = aov.test[i];
                const bool badA = aovNonfinite(a, aov.depth), badB = aovNonfinite(b, aov.depth);
                if (badA) ++row.nonfiniteRef[std::size_t(lanes) + k];
                if (badB) ++row.nonfiniteTest[std::size_t(lanes) + k];
                if (badA || badB) {
                    state = kNonfinite;
                    continue;
                }
                const double diff = aovDifference(a, b);
                AovPartial& p = row.aovs[k];
                if (std::isfinite(diff)) {
                    p.sumAbs += diff;
                    ++p.counted;
                }
                p.max.offer({diff, i, 0, a, b});
                if (diff > aov.tolerance) {
                    ++p.over;
                    if (state == kPasses) state = kFails;
                }
            }
            out.state[i] = state;
            if (state == kNonfinite) ++row.nonfinite;
            if (state != kPasses) ++row.overFail;
            if (state != kPasses || warns) ++row.overWarn;
        }
    });

    // Combine in row order.
    Metrics& m = out.metrics;
    m.pixels = pixels;
    double sumAbs = 0.0, sumSq = 0.0;
    MaxCandidate max;
    std::vector<std::size_t> nfRef(slots, 0), nfTest(slots, 0);
    std::vector<AovPartial> aovs(in.aovs.size());
    for (const RowPartial& row : rows) {
        sumAbs += row.sumAbs;
        sumSq += row.sumSq;
        m.finitePixels += row.finite;
        m.pixelsOverWarn += row.overWarn;
        m.pixelsOverFail += row.overFail;
        m.nonfinitePixels += row.nonfinite;
        max.offer(row.max);
        for (std::size_t s = 0; s < slots; ++s) {
            nfRef[s] += row.nonfiniteRef[s];
            nfTest[s] += row.nonfiniteTest[s];
        }
        for (std::size_t k = 0; k < aovs.size(); ++k) {
            aovs[k].sumAbs += row.aovs[k].sumAbs;
            aovs[k].counted += row.aovs[k].counted;
            aovs[k].over += row.aovs[k].over;
            aovs[k].max.offer(row.aovs[k].max);
        }
    }
    const double values = double(m.finitePixels) * double(lanes);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    m.meanError = values > 0 ? sumAbs / values : nan;
    m.rmse = values > 0 ? std::sqrt(sumSq / values) : nan;
    m.psnrPeak = 1.0;
    if (values > 0 && m.rmse > 0.0) m.psnr = 20.0 * std::log10(m.psnrPeak / m.rmse);
    if (max.value >= 0.0) {
        m.maxError.value = max.value;
        m.maxError.x = int(max.index % width);
        m.maxError.y = int(max.index / width);
        m.maxError.channel = in.colourNames[std::size_t(max.lane)];
        m.maxError.reference = max.reference;
        m.maxError.test = max.test;
    }
    for (std::size_t s = 0; s < slots; ++s) {
        if (nfRef[s] == 0 && nfTest[s] == 0) continue;
        const std::string& name =
            s < std::size_t(lanes) ? in.colourNames[s] : in.aovs[s - std::size_t(lanes)].name;
        m.nonfinite.push_back({name, nfRef[s], nfTest[s]});
    }
    for (std::size_t k = 0; k < aovs.size(); ++k) {
        ChannelResult c;
        c.name = in.aovs[k].name;
        c.tolerance = in.aovs[k].tolerance;
        c.meanError = aovs[k].counted ? aovs[k].sumAbs / double(aovs[k].counted) : 0.0;
        c.pixelsOverTolerance = aovs[k].over;
        if (aovs[k].max.value >= 0.0) {
            c.maxError.value = aovs[k].max.value;
            c.maxError.x = int(aovs[k].max.index % width);
            c.maxError.y = int(aovs[k].max.index / width);
            c.maxError.channel = c.name;
            c.maxError.reference = aovs[k].max.reference;
            c.maxError.test = aovs[k].max.test;
        }
        out.channels.push_back(c);
    }
    return out;
}

void fillPercentiles(Metrics& metrics, std::vector<float>& error) {
    // Nearest rank over the finite pixels: the value with ceil(p/100 · n) pixels at or below it.
    // nth_element's answer does not depend on how it partitions, so this is deterministic.
    const auto finiteEnd =
        std::partition(error.begin(), error.end(), [](float e) { return !std::isnan(e); });
    const std::size_t n = std::size_t(finiteEnd - error.begin());
    if (n == 0) {
        metrics.p50 = metrics.p95 = metrics.p99 = std::numeric_limits<double>::quiet_NaN();
        return;
    }
    auto first = error.begin();
    double* targets[3] = {&metrics.p50, &metrics.p95, &metrics.p99};
    const double percents[3] = {50.0, 95.0, 99.0};
    for (int k = 0; k < 3; ++k) {
        const std::size_t rank =
            std::max<std::size_t>(1, std::size_t(std::ceil(percents[k] / 100.0 * double(n))));
        const auto nth = error.begin() + std::ptrdiff_t(rank - 1);
        // Each rank is at or above the previous one, so only the part above it is searched.
        std::nth_element(first, nth, finiteEnd);
        *targets[k] = double(*nth);
        first = nth;
    }
}

}  // namespace stencilref::compare::detail
