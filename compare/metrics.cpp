// The generic metrics: one pass over every pixel, in parallel rows. Each row keeps its own
// sums, counts and maximum; the rows are combined in row order, so the figures are the same
// bytes whatever the thread count. Nonfinite pixels are counted per channel and left out of the
// sums, so that no metric comes out NaN because of them.

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "compare/detail/compare.h"
#include "compare/detail/metrics.h"
#include "core/error.h"
#include "core/threads.h"

namespace stencilref::compare::detail {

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
    std::size_t zeros = 0;  ///< finite pixels whose colour error is 0
    MaxCandidate max;
    std::vector<std::size_t> nonfiniteRef, nonfiniteTest;  ///< colour lanes, then the AOVs
    std::vector<AovPartial> aovs;
};

namespace {

/// The colour part of the pass over one row: four pixels at a time with the channels as planes,
/// one pixel at a time (channels as lanes) where a group holds a nonfinite value or the row ends.
/// Both paths apply the same transfer function lane by lane, so a pixel's error does not depend
/// on which one measured it.
class RowColour {
public:
    /// `reference` and `test` hold the band; `offset` is the image index of its first pixel.
    RowColour(const MetricsInput& in, const ColourPlanes& reference, const ColourPlanes& test,
              std::size_t offset, RowPartial& row, float* error, std::uint8_t* state)
        : m_in(in),
          m_ref(reference),
          m_tst(test),
          m_offset(offset),
          m_row(row),
          m_error(error),
          m_state(state),
          m_fail(float(in.failThreshold)),
          m_warn(float(in.warnThreshold)) {}

    void run(std::size_t begin, std::size_t end) {
        std::size_t i = begin;
        while (i < end) {
            if (i + 4 <= end && group(i, begin)) {
                i += 4;
                if (++m_groups == kFlushGroups) flush();
                continue;
            }
            pixel(i, begin);
            ++i;
        }
        flush();
    }

private:
    /// Float partial sums are moved into the row's doubles this often, so that they never sum
    /// more than a few hundred values.
    static constexpr int kFlushGroups = 64;
    /// Values beyond ±this are compared in double: the square of their difference, or
    /// kFlushGroups of them summed, or their sRGB encoding (12.92 × v), could pass float's
    /// largest value (3.4e38).
    static constexpr float kLargeValue = 1e18f;

    /// |encoded r − encoded t| of compared channel `c`, in double, encoded as Encoder does.
    double wideDifference(float r, float t, int c) const {
        const auto encode = [&](double v) {
            if (!m_in.encoder.srgb() || c >= 3) return v;
            return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
        };
        return r == t ? 0.0 : std::abs(encode(r) - encode(t));
    }

    void flush() {
        for (int l = 0; l < 4; ++l) {
            m_row.sumAbs += double(m_abs[l]);
            m_row.sumSq += double(m_sq[l]);
        }
        m_abs = m_sq = simd::vfloat4::Zero();
        m_groups = 0;
    }

    simd::vfloat4 encodePlane(const simd::vfloat4& v, int c) const {
        return m_in.encoder.encodePlane(v, c);
    }

    bool group(std::size_t i, std::size_t begin) {
        const int lanes = m_ref.count;
        simd::vfloat4 r[4], t[4];
        for (int c = 0; c < lanes; ++c) {
            r[c].load(m_ref.lane[c] + i);
            t[c].load(m_tst.lane[c] + i);
            if (!simd::all(finiteLanes(r[c]) & finiteLanes(t[c]))) return false;
        }
        simd::vfloat4 d[4], e = simd::vfloat4::Zero();
        for (int c = 0; c < lanes; ++c) {
            // Equal stored values are equal in any space: skip the transfer function.
            d[c] = simd::all(r[c] == t[c]) ? simd::vfloat4::Zero()
                                           : simd::abs(encodePlane(r[c], c) - encodePlane(t[c], c));
            if (simd::any(simd::abs(r[c]) > simd::vfloat4(kLargeValue)) ||
                simd::any(simd::abs(t[c]) > simd::vfloat4(kLargeValue))) {
                // Encoded, squared or summed in float these would overflow to infinity: a single
                // finite 3.4e38 made the RMSE inf. In double they stay finite.
                for (int l = 0; l < 4; ++l) {
                    const double wide = wideDifference(r[c][l], t[c][l], c);
                    d[c][l] = float(wide);
                    m_row.sumAbs += wide;
                    m_row.sumSq += wide * wide;
                }
            } else {
                m_abs += d[c];
                m_sq += d[c] * d[c];
            }
            e = simd::max(e, d[c]);
        }
        e.store(m_error + (i - begin));
        for (int l = 0; l < 4; ++l) {
            m_state[i - begin + std::size_t(l)] =
                std::uint8_t((e[l] > m_fail ? kFails : 0) | (e[l] > m_warn ? kWarns : 0));
            if (double(e[l]) > m_row.max.value) {
                int lane = 0;
                for (int c = 1; c < lanes; ++c)
                    if (d[c][l] > d[lane][l]) lane = c;
                m_row.max = {double(e[l]), m_offset + i + std::size_t(l), lane,
                             encodePlane(r[lane], lane)[l], encodePlane(t[lane], lane)[l]};
            }
        }
        m_row.finite += 4;
        return true;
    }

    void pixel(std::size_t i, std::size_t begin) {
        const int lanes = m_ref.count;
        const simd::vfloat4 r = m_ref.load(i);
        const simd::vfloat4 t = m_tst.load(i);
        const simd::vbool4 finiteR = finiteLanes(r), finiteT = finiteLanes(t);
        bool finite = true;
        for (int c = 0; c < lanes; ++c) {
            if (!finiteR[c]) ++m_row.nonfiniteRef[std::size_t(c)], finite = false;
            if (!finiteT[c]) ++m_row.nonfiniteTest[std::size_t(c)], finite = false;
        }
        if (!finite) {
            m_error[i - begin] = std::numeric_limits<float>::quiet_NaN();
            m_state[i - begin] = kNonfinite;
            return;
        }
        simd::vfloat4 d = simd::all(r == t)
                              ? simd::vfloat4::Zero()
                              : simd::abs(m_in.encoder.encode(r) - m_in.encoder.encode(t));
        for (int c = 0; c < lanes; ++c) {
            double wide = double(d[c]);
            if (std::abs(r[c]) > kLargeValue || std::abs(t[c]) > kLargeValue) {
                wide = wideDifference(r[c], t[c], c);
                d[c] = float(wide);
            }
            m_row.sumAbs += wide;
            m_row.sumSq += wide * wide;
        }
        const float e = maxLane(d, lanes);
        m_error[i - begin] = e;
        ++m_row.finite;
        if (double(e) > m_row.max.value) {
            int lane = 0;
            for (int c = 1; c < lanes; ++c)
                if (d[c] > d[lane]) lane = c;
            m_row.max = {double(e), m_offset + i, lane, m_in.encoder.encode(r)[lane],
                         m_in.encoder.encode(t)[lane]};
        }
        m_state[i - begin] = std::uint8_t((e > m_fail ? kFails : 0) | (e > m_warn ? kWarns : 0));
    }

    const MetricsInput& m_in;
    const ColourPlanes& m_ref;
    const ColourPlanes& m_tst;
    std::size_t m_offset;
    RowPartial& m_row;
    float* m_error;         ///< the row's first error
    std::uint8_t* m_state;  ///< the row's first state
    float m_fail, m_warn;
    simd::vfloat4 m_abs = simd::vfloat4::Zero(), m_sq = simd::vfloat4::Zero();
    int m_groups = 0;
};

}  // namespace

MetricsPass::MetricsPass(MetricsInput input) : m_in(std::move(input)) {
    const std::size_t pixels = std::size_t(m_in.width) * std::size_t(m_in.height);
    // Left uninitialised: the pass writes every element, each row on the thread that measures it.
    if (m_in.keepState) state.reset(new std::uint8_t[pixels]);
    m_rows.resize(std::size_t(m_in.height));
    nonzeroErrors.resize(std::size_t(m_in.height));
}

MetricsPass::~MetricsPass() = default;

void MetricsPass::addRows(const ColourPlanes& reference, const ColourPlanes& test,
                          const std::vector<ComparedAov>& aovs, int y0, int count) {
    const MetricsInput& in = m_in;
    STENCILREF_CHECK_EQ(aovs.size(), in.aovs.size());
    STENCILREF_CHECK(y0 >= 0 && y0 + count <= in.height);
    const std::size_t width = std::size_t(in.width);
    const int lanes = reference.count;
    const std::size_t slots = std::size_t(lanes) + aovs.size();

    forEachRow(count, in.threads, [&](int r) {
        const int y = y0 + r;
        RowPartial& row = m_rows[std::size_t(y)];
        row.nonfiniteRef.assign(slots, 0);
        row.nonfiniteTest.assign(slots, 0);
        row.aovs.resize(aovs.size());
        const std::size_t begin = std::size_t(r) * width;    // in the band
        const std::size_t offset = std::size_t(y0) * width;  // of the band in the image
        std::vector<std::uint8_t> local;
        std::uint8_t* states = nullptr;
        if (in.keepState) {
            states = state.get() + offset + begin;
        } else {
            local.resize(width);
            states = local.data();
        }
        std::vector<float> errors(width);
        RowColour(in, reference, test, offset, row, errors.data(), states)
            .run(begin, begin + width);
        // Only the nonzero errors are kept for the percentiles: where the images agree (most
        // pixels, usually) they cost no memory.
        std::size_t nonzero = 0;
        for (const float e : errors) nonzero += e != 0.0f && !std::isnan(e);
        std::vector<float>& kept = nonzeroErrors[std::size_t(y)];
        kept.reserve(nonzero);
        for (const float e : errors)
            if (e != 0.0f && !std::isnan(e)) kept.push_back(e);
        row.zeros = row.finite - nonzero;

        for (std::size_t i = begin; i < begin + width; ++i) {
            std::uint8_t& pixelState = states[i - begin];
            for (std::size_t k = 0; k < aovs.size(); ++k) {
                const ComparedAov& aov = aovs[k];
                const float a = aov.reference[i], b = aov.test[i];
                const bool badA = aovNonfinite(a, aov.depth), badB = aovNonfinite(b, aov.depth);
                if (badA) ++row.nonfiniteRef[std::size_t(lanes) + k];
                if (badB) ++row.nonfiniteTest[std::size_t(lanes) + k];
                if (badA || badB) {
                    pixelState |= kNonfinite;
                    continue;
                }
                const double diff = aovDifference(a, b);
                AovPartial& p = row.aovs[k];
                if (std::isfinite(diff)) {
                    p.sumAbs += diff;
                    ++p.counted;
                }
                p.max.offer({diff, offset + i, 0, a, b});
                if (diff > aov.tolerance) {
                    ++p.over;
                    pixelState |= kFails;
                }
            }
            if (pixelState & kNonfinite) ++row.nonfinite;
            if (pixelState & kFailing) ++row.overFail;
            if (pixelState & (kFailing | kWarns)) ++row.overWarn;
        }
    });
}

void MetricsPass::finish() {
    const MetricsInput& in = m_in;
    const std::size_t width = std::size_t(in.width);
    const std::size_t pixels = width * std::size_t(in.height);
    const int lanes = int(in.colourNames.size());
    const std::size_t slots = std::size_t(lanes) + in.aovs.size();
    const std::vector<RowPartial>& rows = m_rows;

    // Combine in row order.
    Metrics& m = metrics;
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
        zeroErrors += row.zeros;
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
        channels.push_back(c);
    }
    m_rows.clear();
}

void fillPercentiles(Metrics& metrics, const MetricsPass& pass, int threads) {
    // Nearest rank over the finite pixels: the smallest value with at least ceil(p/100 · n)
    // pixels at or below it. Errors are non-negative floats, whose bit patterns sort as their
    // values do, so two counting passes find the exact value: the high 16 bits first (counted per
    // chunk of rows in parallel; sums of counts do not depend on the order), then the low 16
    // bits among the values that share the high ones. Zero errors are only counted.
    constexpr std::size_t kHigh = (0x7f800000u >> 16) + 1;  // up to +inf
    const auto bitsOf = [](float e) { return std::bit_cast<std::uint32_t>(e); };
    const std::vector<std::vector<float>>& rows = pass.nonzeroErrors;
    // One histogram (255 KiB) per thread rather than 64: zeroing 64 of them took most of the
    // compare of two 320 × 240 images.
    const int chunks = int(std::min<std::size_t>(
        {64, std::size_t(usableThreads(threads)), std::max<std::size_t>(1, rows.size())}));
    const std::size_t perChunk = (rows.size() + std::size_t(chunks) - 1) / std::size_t(chunks);
    std::vector<std::vector<std::uint64_t>> partial(static_cast<std::size_t>(chunks));
    forEachRow(chunks, threads, [&](int k) {
        std::vector<std::uint64_t>& h = partial[std::size_t(k)];
        h.assign(kHigh, 0);
        const std::size_t end = std::min(rows.size(), std::size_t(k + 1) * perChunk);
        for (std::size_t r = std::size_t(k) * perChunk; r < end; ++r)
            for (const float e : rows[r]) ++h[bitsOf(e) >> 16];
    });
    std::vector<std::uint64_t> high(kHigh, 0);
    high[0] = pass.zeroErrors;
    for (const auto& h : partial)
        for (std::size_t b = 0; b < h.size(); ++b) high[b] += h[b];
    std::uint64_t n = 0;
    for (const std::uint64_t count : high) n += count;
    double* targets[3] = {&metrics.p50, &metrics.p95, &metrics.p99};
    const double percents[3] = {50.0, 95.0, 99.0};
    if (n == 0) {
        for (double* t : targets) *t = std::numeric_limits<double>::quiet_NaN();
        return;
    }
    for (int t = 0; t < 3; ++t) {
        const std::uint64_t rank =
            std::max<std::uint64_t>(1, std::uint64_t(std::ceil(percents[t] / 100.0 * double(n))));
        std::uint64_t below = 0;
        std::uint32_t bucket = 0;
        while (below + high[bucket] < rank) below += high[bucket++];
        std::vector<std::uint64_t> low(1u << 16, 0);
        if (bucket == 0) low[0] = pass.zeroErrors;
        for (const std::vector<float>& row : rows)
            for (const float e : row)
                if ((bitsOf(e) >> 16) == bucket) ++low[bitsOf(e) & 0xffffu];
        std::uint32_t l = 0;
        while (below + low[l] < rank) below += low[l++];
        *targets[t] = double(std::bit_cast<float>((bucket << 16) | l));
    }
}

}  // namespace stencilref::compare::detail
