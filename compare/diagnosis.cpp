// The technique's diagnosis: every failing pixel gets exactly one class, decided in this order
// (docs/compare.md): nonfinite, edge, mirror_leak, then inside a mirror reflection_mismatch
// unless the same receiver shows a shadow class, then double_blend, shadow_overhang,
// false_shadow, missing_shadow, and other. A decision whose input is missing is not guessed:
// the pixel becomes `other`, counted as undiagnosed, and the class is reported as not
// diagnosable.
//
// Rows are classified in parallel; each row's counts, boxes and histogram are combined in row
// order, so the result does not depend on the thread count.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "compare/detail/compare.h"
#include "compare/detail/diagnosis.h"
#include "compare/detail/pixels.h"
#include "core/aov.h"
#include "core/image.h"

namespace stencilref::compare::detail {

namespace {

/// Linear luminance below which the reference's shade is too dark to tell a shadow factor by
/// (8-bit quantisation alone moves it by several percent there): k comes from the AOVs then.
constexpr float kMinSignal = 0.01f;
/// Where the test is at least this bright (linear; sRGB 10/255), half an 8-bit step is at most
/// 5 % of its value, which moves k by less than 0.1 for alpha up to 0.6: a darker reference's
/// shade is then told by the test's precision, and the reference's own is exact.
constexpr float kMinTestSignal = 0.003f;
/// How far the estimated number of shadow layers may lie from a whole number.
constexpr double kLayerTolerance = 0.25;
/// A shadow scales every channel alike: each channel may stray this much (relative) from the
/// luminance ratio, plus kChromaSlack (linear) for quantisation.
constexpr float kChromaTolerance = 0.1f;
constexpr float kChromaSlack = 0.004f;
/// Neighbouring depths that differ by more than this fraction are a discontinuity.
constexpr double kDepthJump = 0.05;
/// The sub-pixel precision at and below which a test may show any value of the reference's
/// neighbourhood where the reference has detail finer than a pixel: GL's minimum.
constexpr int kFullEnvelopeBits = 4;
/// The most pixels within the edge radius that may fail besides a pixel inside the positional
/// envelope: speckle is scattered, an artifact is an area.
constexpr int kScatteredFailures = 2;
/// Half an 8-bit step, the precision of a PNG screenshot.
constexpr float kHalfStep = 0.5f / 255.0f;
/// The most extra shadow layers a darker reflected shadow is taken for from colour alone, where
/// the mirror's own term hides k (Classifier::decideShadowClass).
constexpr double kMirrorLayers = 2.0;
/// How many of its 8 neighbours a pixel that colour alone takes for a reflected shadow blended
/// again needs of the same kind: one more than scattered speckle has failing around it
/// (kScatteredFailures), and what the corner pixel of the smallest area, 2 × 2, has.
constexpr int kCoherentNeighbours = kScatteredFailures + 1;
/// Colour alone reads a darker reflected shadow as blended again only while the reflection is
/// otherwise right: when more than 1 / kWrongReflection of the reflected receivers' lit pixels
/// fail too, the whole reflection is wrong (no depth reset, no cull flip) and darker shadow
/// pixels are part of that.
constexpr std::size_t kWrongReflection = 2;
/// k above this is counted in the histogram's last bin.
constexpr int kMaxLayers = 64;

constexpr std::size_t slot(ArtifactClass cls) { return std::size_t(cls) - 1; }
constexpr std::uint16_t bit(ArtifactClass cls) { return std::uint16_t(1u << unsigned(cls)); }

struct RowPartial {
    std::array<std::size_t, kClassCount> counts{};
    std::array<BoundingBox, kClassCount> boxes{};
    std::size_t undiagnosed = 0;
    std::vector<std::size_t> histogram;  ///< k → pixels, k in [0, kMaxLayers]
    std::size_t fromLuminance = 0, fromShadowLayers = 0;
    LayerReport layers;
    bool layersBox = false;
};

void grow(BoundingBox& box, std::size_t count, int x, int y) {
    if (count == 0) {
        box = {x, y, x, y};
        return;
    }
    box.x0 = std::min(box.x0, x);
    box.y0 = std::min(box.y0, y);
    box.x1 = std::max(box.x1, x);
    box.y1 = std::max(box.y1, y);
}

/// What the shadow classes decided for one pixel.
struct ShadowDecision {
    ArtifactClass cls = ArtifactClass::None;  ///< None: no shadow class fits
    bool decided = true;                      ///< false: an input was missing
    std::uint16_t missing = 0;                ///< the classes that could not be decided
    int k = 0;                                ///< double_blend: the blend count
    bool fromLuminance = false;
};

/// The share of the neighbourhood's range a test with `bits` sub-pixel bits may reach
/// (Classifier::withinEnvelope): all of it at GL's minimum of 4 bits and below, half for each
/// bit more, as each bit halves the position error.
float envelopeScale(int bits) { return std::min(1.0f, std::ldexp(1.0f, kFullEnvelopeBits - bits)); }

class Classifier {
public:
    Classifier(const DiagnosisInput& in)
        : m_in(in),
          m_width(in.reference->width()),
          m_height(in.reference->height()),
          m_encoder(in.config->space),
          m_fail(float(in.config->failThreshold / 255.0)),
          m_radius(in.config->edgeRadius),
          m_envelopeScale(envelopeScale(in.subpixelBits)),
          m_ref(aovPlanes(*in.reference)),
          m_test(aovPlanes(*in.test)),
          m_virtuals(virtualImages(*in.reference)) {
        const std::size_t pixels = std::size_t(m_width) * std::size_t(m_height);
        m_mirrorsInView = !m_virtuals.empty() || std::any_of(m_ref.mirror, m_ref.mirror + pixels,
                                                             [](float m) { return m != 0.0f; });
        if (in.shadowAlpha && *in.shadowAlpha > 0.0 && *in.shadowAlpha < 1.0) {
            m_alphaValid = true;
            m_logKeep = std::log(1.0 - *in.shadowAlpha);
        }
        // The reflected receivers' lit pixels: how many there are and how many fail.
        std::size_t lit = 0, litFailing = 0;
        for (std::size_t i = 0; i < pixels; ++i)
            if (m_ref.mirror[i] != 0.0f && m_ref.receiver[i] != 0.0f && m_ref.shadow[i] == 0.0f) {
                ++lit;
                litFailing += (m_in.state[i] & kFailing) != 0;
            }
        m_reflectionRight = litFailing * kWrongReflection <= lit;
    }

    const AovPlanes& test() const { return m_test; }
    bool alphaValid() const { return m_alphaValid; }
    bool hasVirtuals() const { return !m_virtuals.empty(); }

    /// The class of failing pixel (x, y); `undecided` receives the classes that could not be
    /// decided on the way.
    ArtifactClass classify(int x, int y, std::uint16_t& undecided, ShadowDecision& shadow) const {
        const std::size_t i = index(x, y);
        if (m_in.state[i] & kNonfinite) return ArtifactClass::Nonfinite;
        if (nearDiscontinuity(x, y) && (matchesBothWays(x, y) || withinEnvelope(x, y) ||
                                        thinFeature(x, y) || shadowOutline(x, y)))
            return ArtifactClass::Edge;

        const bool inMirror = m_ref.mirror[i] != 0.0f;
        // A test that says it shows a mirror where the reference has none has the mirror's
        // outline elsewhere: that is no leak and no shadow.
        if (!inMirror && m_test.mirror && m_test.mirror[i] != 0.0f) return ArtifactClass::Other;
        if (!inMirror) {
            if (m_test.bounces) {
                if (m_test.bounces[i] > 0.0f) return ArtifactClass::MirrorLeak;
            } else if (hasVirtuals()) {
                if (showsVirtualImage(i)) return ArtifactClass::MirrorLeak;
            } else if (m_mirrorsInView) {
                undecided |= bit(ArtifactClass::MirrorLeak);
            }
        } else {
            // Without the test's objectId, colour alone decides: a receiver pixel of the
            // reference that darkens or brightens by whole shadow layers gets its shadow class,
            // anything else inside a mirror is reflection_mismatch, which has a budget.
            const bool sameReceiver = m_ref.receiver[i] != 0.0f &&
                                      (!m_test.objectId || m_test.objectId[i] == m_ref.objectId[i]);
            if (!sameReceiver) return ArtifactClass::ReflectionMismatch;
        }
        // The test's own AOVs are evidence: where it shows another object than the reference
        // (objectId) or another receiver state, no shadow class of the reference's surface
        // applies; the difference is the surface's outline.
        if (!inMirror && ((m_test.objectId && m_test.objectId[i] != m_ref.objectId[i]) ||
                          (m_test.receiver && m_test.receiver[i] != m_ref.receiver[i])))
            return ArtifactClass::Other;

        shadow = decideShadow(i, inMirror);
        if (inMirror && !shadow.decided) return ArtifactClass::ReflectionMismatch;
        undecided |= shadow.missing;
        if (shadow.cls != ArtifactClass::None) return shadow.cls;
        if (!shadow.decided) return ArtifactClass::Other;
        return inMirror ? ArtifactClass::ReflectionMismatch : ArtifactClass::Other;
    }

    /// Whether the reference shows a mirror or has a virtual image: otherwise no reflection is
    /// drawn in view, and mirror_leak cannot occur.
    bool mirrorsInView() const { return m_mirrorsInView; }

private:
    std::size_t index(int x, int y) const { return std::size_t(y) * std::size_t(m_width) + x; }

    simd::vfloat4 encodedRef(std::size_t i) const {
        return m_encoder.encode(m_in.referenceColour.load(i));
    }
    simd::vfloat4 encodedTest(std::size_t i) const {
        return m_encoder.encode(m_in.testColour.load(i));
    }

    /// Whether the reference's AOVs change between pixels a and b: another object, mirror,
    /// receiver or shadow state, or a depth jump.
    bool surfaceChanges(std::size_t a, std::size_t b) const {
        if (m_ref.objectId[a] != m_ref.objectId[b] || m_ref.mirror[a] != m_ref.mirror[b] ||
            m_ref.receiver[a] != m_ref.receiver[b] || m_ref.shadow[a] != m_ref.shadow[b])
            return true;
        const float za = m_ref.z[a], zb = m_ref.z[b];
        if (za == zb) return false;
        if (std::isinf(za) || std::isinf(zb)) return true;
        return std::abs(double(za) - double(zb)) > kDepthJump * std::min(za, zb);
    }

    /// Whether the reference changes between neighbouring pixels a and b: another object,
    /// mirror, receiver or shadow state, a depth jump, or a colour step over the fail threshold
    /// (texel seams, which no AOV marks).
    bool discontinuity(std::size_t a, std::size_t b) const {
        if (surfaceChanges(a, b)) return true;
        return colourDistance(encodedRef(a), encodedRef(b), m_in.referenceColour.count) > m_fail;
    }

    /// Whether a reference discontinuity lies within the edge radius of (x, y).
    bool nearDiscontinuity(int x, int y) const {
        const int x0 = std::max(0, x - m_radius), x1 = std::min(m_width - 1, x + m_radius);
        const int y0 = std::max(0, y - m_radius), y1 = std::min(m_height - 1, y + m_radius);
        for (int qy = y0; qy <= y1; ++qy)
            for (int qx = x0; qx <= x1; ++qx) {
                const std::size_t q = index(qx, qy);
                if (qx + 1 < m_width && discontinuity(q, q + 1)) return true;
                if (qy + 1 < m_height && discontinuity(q, q + std::size_t(m_width))) return true;
                if (qx == x0 && qx > 0 && discontinuity(q, q - 1)) return true;
                if (qy == y0 && qy > 0 && discontinuity(q, q - std::size_t(m_width))) return true;
            }
        return false;
    }

    /// Whether pixel a of one image agrees with pixel b of the other on every compared channel.
    bool agree(const simd::vfloat4& colourA, const simd::vfloat4& colourB, std::size_t a,
               std::size_t b, bool aIsRef) const {
        if (!(colourDistance(colourA, colourB, m_in.referenceColour.count) <= m_fail)) return false;
        for (const ComparedAov& aov : m_in.aovs) {
            const float va = aIsRef ? aov.reference[a] : aov.test[a];
            const float vb = aIsRef ? aov.test[b] : aov.reference[b];
            if (!(aovDifference(va, vb) <= aov.tolerance)) return false;
        }
        return true;
    }

    /// The two-way search: the reference's value at (x, y) appears in the test within the
    /// radius, and the test's value at (x, y) appears in the reference within the radius. A
    /// shifted edge passes both; a missing one fails the first.
    bool matchesBothWays(int x, int y) const {
        const std::size_t p = index(x, y);
        const simd::vfloat4 ref = encodedRef(p), tst = encodedTest(p);
        const int x0 = std::max(0, x - m_radius), x1 = std::min(m_width - 1, x + m_radius);
        const int y0 = std::max(0, y - m_radius), y1 = std::min(m_height - 1, y + m_radius);
        bool refFound = false, testFound = false;
        for (int qy = y0; qy <= y1 && !(refFound && testFound); ++qy)
            for (int qx = x0; qx <= x1 && !(refFound && testFound); ++qx) {
                const std::size_t q = index(qx, qy);
                if (!refFound) refFound = agree(ref, encodedTest(q), p, q, true);
                if (!testFound) testFound = agree(tst, encodedRef(q), p, q, false);
            }
        return refFound && testFound;
    }

    /// The positional tolerance: whether the test at (x, y) lies, channel by channel, within
    /// the envelope of the reference around it. A rasterizer with N sub-pixel bits samples the
    /// surface up to 2^-(N+1) pixel from the reference's point; where the reference changes by
    /// more than the fail threshold between pixel centres (texture detail finer than a pixel),
    /// its value between them is unknown, and the shifted sample may show any value the
    /// reference takes within the edge radius. The envelope is that range, scaled about the
    /// pixel's own value by min(1, 2^(4 - N)), widened by the fail threshold.
    bool withinEnvelope(int x, int y) const {
        if (m_envelopeScale <= 0.0f) return false;
        const std::size_t p = index(x, y);
        const simd::vfloat4 centre = encodedRef(p), tst = encodedTest(p);
        simd::vfloat4 lo = centre, hi = centre;
        int failingNeighbours = 0;
        const int x0 = std::max(0, x - m_radius), x1 = std::min(m_width - 1, x + m_radius);
        const int y0 = std::max(0, y - m_radius), y1 = std::min(m_height - 1, y + m_radius);
        for (int qy = y0; qy <= y1; ++qy)
            for (int qx = x0; qx <= x1; ++qx) {
                const std::size_t q = index(qx, qy);
                // One surface only: an outline moves by at most the position error, which the
                // two-way search already tolerates; a missing object is never an envelope.
                if (surfaceChanges(p, q)) return false;
                // A position error scatters failures over the detail; an artifact covers an
                // area, whose pixels fail with their neighbours.
                if (q != p && (m_in.state[q] & kFailing) &&
                    ++failingNeighbours > kScatteredFailures)
                    return false;
                const simd::vfloat4 v = encodedRef(q);
                lo = simd::min(lo, v);
                hi = simd::max(hi, v);
            }
        if (!(maxLane(hi - lo, m_in.referenceColour.count) > m_fail)) return false;
        const simd::vfloat4 scale(m_envelopeScale), slack(m_fail);
        const simd::vfloat4 low = centre + scale * (lo - centre) - slack;
        const simd::vfloat4 high = centre + scale * (hi - centre) + slack;
        for (int c = 0; c < m_in.referenceColour.count; ++c)
            if (!(tst[c] >= low[c] && tst[c] <= high[c])) return false;
        return true;
    }

    /// A feature thinner than a pixel (a spout's tip, a silhouette's corner) appears or
    /// vanishes at a pixel when positions move by a fraction of one: the test then shows what
    /// the reference shows next to it. A failing pixel with few failing pixels around it
    /// (kScatteredFailures), within the edge radius of a change of surface, whose test value
    /// occurs in the reference within the radius, is such an edge; the other half of the
    /// two-way search (the reference's value in the test) is what a vanished thin feature
    /// lacks.
    bool thinFeature(int x, int y) const {
        const std::size_t p = index(x, y);
        const simd::vfloat4 tst = encodedTest(p);
        bool surface = false, found = false;
        const bool scattered = visitScatteredNeighbours(x, y, [&](std::size_t q) {
            surface = surface || surfaceChanges(p, q);
            found = found || agree(tst, encodedRef(q), p, q, false);
        });
        return scattered && surface && found;
    }

    /// Calls `visit(q)` for every pixel q but (x, y) itself within the edge radius, and returns
    /// whether at most kScatteredFailures of them fail (it stops at the first one over): the
    /// neighbourhood of an edge, where a broken technique would fail an area.
    template <class Visit>
    bool visitScatteredNeighbours(int x, int y, Visit&& visit) const {
        const std::size_t p = index(x, y);
        const int x0 = std::max(0, x - m_radius), x1 = std::min(m_width - 1, x + m_radius);
        const int y0 = std::max(0, y - m_radius), y1 = std::min(m_height - 1, y + m_radius);
        int failing = 0;
        for (int qy = y0; qy <= y1; ++qy)
            for (int qx = x0; qx <= x1; ++qx) {
                const std::size_t q = index(qx, qy);
                if (q == p) continue;
                if ((m_in.state[q] & kFailing) && ++failing > kScatteredFailures) return false;
                visit(q);
            }
        return true;
    }

    /// A shadow's outline a pixel off, told by the test's own `shadow`: it says the pixel is
    /// shadowed where the reference's is lit (or lit where the reference's is shadowed), the
    /// colour moves the way a shadow does (darker, or brighter), and the reference takes the
    /// test's shadow state at a pixel of the same surface (objectId, mirror, receiver) within
    /// the edge radius. As for a thin feature, few pixels around it fail (kScatteredFailures):
    /// a shadow edge moved by the rasterizer's precision fails in scattered pixels, a missing,
    /// false or overhanging shadow covers an area. On a textured receiver the test's value need
    /// not occur in the reference nearby, which is why the two-way search misses it.
    bool shadowOutline(int x, int y) const {
        if (!m_test.shadow) return false;
        const std::size_t p = index(x, y);
        const bool testShadowed = m_test.shadow[p] != 0.0f;
        if (testShadowed == (m_ref.shadow[p] != 0.0f)) return false;
        const float lumRef = luminance(m_in.referenceColour.load(p));
        const float lumTest = luminance(m_in.testColour.load(p));
        if (testShadowed ? !(lumTest < lumRef) : !(lumTest > lumRef)) return false;
        const float shownId = m_test.objectId ? m_test.objectId[p] : m_ref.objectId[p];
        bool found = false;
        const bool scattered = visitScatteredNeighbours(x, y, [&](std::size_t q) {
            found = found ||
                    ((m_ref.shadow[q] != 0.0f) == testShadowed &&
                     m_ref.objectId[q] == m_ref.objectId[p] && m_ref.objectId[q] == shownId &&
                     m_ref.mirror[q] == m_ref.mirror[p] && m_ref.receiver[q] == m_ref.receiver[p]);
        });
        return scattered && found;
    }

    /// Whether the test at i shows one of the reference's virtual images: that image differs
    /// from the reference there, and the test lies less than half as far from it.
    bool showsVirtualImage(std::size_t i) const {
        const simd::vfloat4 ref = encodedRef(i), tst = encodedTest(i);
        const float toRef = colourDistance(tst, ref, 3);
        for (const VirtualImage& v : m_virtuals) {
            const simd::vfloat4 virt = m_encoder.encode(v.planes.load(i));
            if (colourDistance(virt, ref, 3) > m_fail &&
                colourDistance(tst, virt, 3) < 0.5f * toRef)
                return true;
        }
        return false;
    }

    /// How many shadow layers the test has beyond the reference, from linear colour:
    /// test ≈ reference · (1 − alpha)^k. nullopt where the signal is too weak or the change is
    /// not a uniform darkening of every channel.
    std::optional<double> extraLayers(std::size_t i) const {
        if (!m_alphaValid) return std::nullopt;
        const simd::vfloat4 ref = m_in.referenceColour.load(i);
        const simd::vfloat4 tst = m_in.testColour.load(i);
        const float lumRef = luminance(ref), lumTest = luminance(tst);
        if (!strongSignal(lumRef, lumTest)) return std::nullopt;
        const float ratio = lumTest / lumRef;
        for (int c = 0; c < 3; ++c)
            if (std::abs(tst[c] - ratio * ref[c]) >
                kChromaTolerance * ratio * ref[c] + kChromaSlack)
                return std::nullopt;
        return std::log(double(ratio)) / m_logKeep;
    }

    /// Whether the luminances are bright enough to take their ratio (kMinSignal,
    /// kMinTestSignal).
    static bool strongSignal(float lumRef, float lumTest) {
        return lumTest > 0.0f && lumRef > 0.0f &&
               (lumRef >= kMinSignal || lumTest >= kMinTestSignal);
    }

    static bool wholeAtLeast(double k, int least) {
        const double whole = std::round(k);
        return whole >= least && std::abs(k - whole) <= kLayerTolerance;
    }

    /// The shadow class of pixel i. Colour decides where the reference is bright enough; the
    /// test's AOVs decide where it is not, and inside a mirror also where the colour shows no
    /// shadow factor: a mirror pixel adds the mirror's own shaded surface to the reflection, so
    /// a reflected shadow blended twice is darker by less than (1 − alpha).
    ShadowDecision decideShadow(std::size_t i, bool inMirror) const {
        // A scene without a shadow has no shadow artifact: nothing is left undecided.
        if (m_in.shadowless) return ShadowDecision{};
        ShadowDecision d = decideShadowClass(i, inMirror);
        // The test's own shadow is evidence over the colour: a pixel it says is unshadowed
        // took no shadow layer, one it says is shadowed did not lose its shadow.
        if (m_test.shadow && d.cls != ArtifactClass::None) {
            const bool testShadowed = m_test.shadow[i] != 0.0f;
            if (d.cls == ArtifactClass::MissingShadow ? testShadowed : !testShadowed)
                d = ShadowDecision{};
        }
        return d;
    }

    /// Where the signal is weak: the number of extra layers over every value an 8-bit sRGB
    /// test could have stood for (half a step either way; conservative for a float test). When
    /// no whole number in that range (within kLayerTolerance) is a shadow class, none explains
    /// the pixel; when all of them give one class, it is that class; otherwise nullopt.
    std::optional<ShadowDecision> quantisedShadow(std::size_t i, bool receiver,
                                                  bool inShadow) const {
        if (!m_alphaValid) return std::nullopt;
        const simd::vfloat4 ref = m_in.referenceColour.load(i);
        const simd::vfloat4 tst = m_in.testColour.load(i);
        const float lumRef = luminance(ref);
        if (!(lumRef > 0.0f)) return std::nullopt;
        simd::vfloat4 lo = tst, hi = tst;
        for (int c = 0; c < 3; ++c) {
            const float srgb = linearToSrgb(std::clamp(tst[c], 0.0f, 1.0f));
            lo[c] = srgbToLinear(std::max(0.0f, srgb - kHalfStep));
            hi[c] = srgbToLinear(std::min(1.0f, srgb + kHalfStep));
        }
        const double fewest = std::log(double(luminance(hi)) / lumRef) / m_logKeep;
        const double most = luminance(lo) > 0.0f
                                ? std::log(double(luminance(lo)) / lumRef) / m_logKeep
                                : double(kMaxLayers);
        const int n0 = int(std::ceil(fewest - kLayerTolerance));
        const int n1 = std::min(kMaxLayers, int(std::floor(most + kLayerTolerance)));
        ShadowDecision d;
        bool first = true;
        for (int n = n0; n <= n1; ++n) {
            ShadowDecision c;
            c.fromLuminance = true;
            if (inShadow) {
                if (n >= 1) c.cls = ArtifactClass::DoubleBlend, c.k = n + 1;
                if (n <= -1) c.cls = ArtifactClass::MissingShadow;
            } else if (receiver) {
                if (n >= 2) c.cls = ArtifactClass::DoubleBlend, c.k = n;
                if (n == 1) c.cls = ArtifactClass::FalseShadow;
            } else if (n >= 1) {
                c.cls = ArtifactClass::ShadowOverhang;
            }
            if (n == 0 || (!first && c.cls != d.cls)) return std::nullopt;
            if (first) d = c;
            first = false;
        }
        return d;  // no whole number at all: cls None, decided
    }

    /// Inside a mirror, on a receiver the reference shows in shadow, from colour alone: the
    /// mirror's own term dilutes the ratio, so k cannot be read; a reflected shadow blended
    /// again is darker by less than (1 − alpha) per layer, never by more. No other class darkens
    /// a shadowed receiver, so a test darker within that range (up to kMirrorLayers extra
    /// layers) is double_blend, its k unknown (0); anything else stays undecided. A shadow
    /// blended again covers an area, so the pixel also needs kCoherentNeighbours of its 8
    /// neighbours to be failing pixels of the same kind; lone speckle (a minified texture seen
    /// through a rasterizer of coarse precision) is not double_blend.
    ShadowDecision reflectedShadowBlendedAgain(std::size_t i) const {
        ShadowDecision d;
        if (m_reflectionRight && blendedAgainInMirror(i)) {
            const int x = int(i % std::size_t(m_width)), y = int(i / std::size_t(m_width));
            int alike = 0;
            for (int qy = std::max(0, y - 1); qy <= std::min(m_height - 1, y + 1); ++qy)
                for (int qx = std::max(0, x - 1); qx <= std::min(m_width - 1, x + 1); ++qx) {
                    const std::size_t q = index(qx, qy);
                    if (q != i && (m_in.state[q] & kFailing) && blendedAgainInMirror(q)) ++alike;
                }
            if (alike >= kCoherentNeighbours) {
                d.cls = ArtifactClass::DoubleBlend;
                return d;
            }
        }
        const double lumRef = luminance(m_in.referenceColour.load(i));
        const double lumTest = luminance(m_in.testColour.load(i));
        d.decided = false;
        d.missing =
            bit(lumTest < lumRef ? ArtifactClass::DoubleBlend : ArtifactClass::MissingShadow);
        return d;
    }

    /// Whether pixel i lies on a receiver the reference shows in shadow inside a mirror (and
    /// the test shows that receiver, where it says), darker in the test by at most
    /// kMirrorLayers extra layers: what a reflected shadow blended again looks like in colour.
    bool blendedAgainInMirror(std::size_t i) const {
        if (!m_alphaValid || m_ref.mirror[i] == 0.0f || m_ref.receiver[i] == 0.0f ||
            m_ref.shadow[i] == 0.0f)
            return false;
        if (m_test.objectId && m_test.objectId[i] != m_ref.objectId[i]) return false;
        const double lumRef = luminance(m_in.referenceColour.load(i));
        const double lumTest = luminance(m_in.testColour.load(i));
        return lumTest < lumRef && lumTest >= std::exp(kMirrorLayers * m_logKeep) * lumRef;
    }

    /// decideShadow before the test's `shadow` is heard.
    ShadowDecision decideShadowClass(std::size_t i, bool inMirror) const {
        ShadowDecision d;
        const bool receiver = m_ref.receiver[i] != 0.0f;
        const bool inShadow = receiver && m_ref.shadow[i] != 0.0f;
        const simd::vfloat4 ref = m_in.referenceColour.load(i);
        const simd::vfloat4 tst = m_in.testColour.load(i);
        const bool darker = luminance(tst) < luminance(ref);
        const bool signal = m_alphaValid && strongSignal(luminance(ref), luminance(tst));
        const std::optional<double> k = extraLayers(i);

        if (inShadow) {
            if (signal) {
                if (k && wholeAtLeast(*k, 1)) {
                    d.cls = ArtifactClass::DoubleBlend;
                    d.k = int(std::round(*k)) + 1;
                    d.fromLuminance = true;
                } else if (k && *k <= -0.5) {
                    d.cls = ArtifactClass::MissingShadow;
                }
                if (d.cls == ArtifactClass::None && inMirror && !m_test.shadowLayers &&
                    !m_test.shadow)
                    return reflectedShadowBlendedAgain(i);
                if (d.cls != ArtifactClass::None || !inMirror || !m_test.shadowLayers) return d;
            }
            if (m_test.shadowLayers && darker && m_test.shadowLayers[i] >= 1.5f) {
                d.cls = ArtifactClass::DoubleBlend;
                d.k = int(std::lround(m_test.shadowLayers[i]));
                return d;
            }
            if (m_test.shadow) {
                if (m_test.shadow[i] == 0.0f) d.cls = ArtifactClass::MissingShadow;
                if (d.cls == ArtifactClass::None && darker && !m_test.shadowLayers)
                    d.decided = false, d.missing = bit(ArtifactClass::DoubleBlend);
                return d;
            }
            if (const auto q = quantisedShadow(i, receiver, inShadow)) return *q;
            if (inMirror) return reflectedShadowBlendedAgain(i);
            // Darker it could be blended again, brighter it could have lost its shadow.
            d.decided = false;
            d.missing = bit(darker ? ArtifactClass::DoubleBlend : ArtifactClass::MissingShadow);
            return d;
        }
        // A lit receiver pixel darkened by two or more layers was blended more than once: the
        // shadow's edge lies a pixel off, and the shadow stencil failed there too. With the
        // stencil a pixel takes at most one layer, so this is double_blend, not false_shadow.
        const ArtifactClass darkening =
            receiver ? ArtifactClass::FalseShadow : ArtifactClass::ShadowOverhang;
        if (signal) {
            if (receiver && k && wholeAtLeast(*k, 2)) {
                d.cls = ArtifactClass::DoubleBlend;
                d.k = int(std::round(*k));
                d.fromLuminance = true;
            } else if (k && wholeAtLeast(*k, 1)) {
                d.cls = darkening;
            }
            if (d.cls != ArtifactClass::None || !inMirror || !m_test.shadow) return d;
        }
        if (receiver && m_test.shadowLayers && darker && m_test.shadowLayers[i] >= 1.5f) {
            d.cls = ArtifactClass::DoubleBlend;
            d.k = int(std::lround(m_test.shadowLayers[i]));
            return d;
        }
        if (m_test.shadow) {
            if (m_test.shadow[i] != 0.0f && darker) d.cls = darkening;
            return d;
        }
        if (!darker) return d;  // brighter: no darkening class explains it
        if (const auto q = quantisedShadow(i, receiver, inShadow)) return *q;
        d.decided = false;
        d.missing = bit(darkening);
        return d;
    }

    const DiagnosisInput& m_in;
    int m_width, m_height;
    Encoder m_encoder;
    float m_fail;
    int m_radius;
    float m_envelopeScale;  ///< 0: no positional tolerance
    AovPlanes m_ref, m_test;
    std::vector<VirtualImage> m_virtuals;
    bool m_mirrorsInView = false;
    /// Whether at most 1 / kWrongReflection of the reflected receivers' lit pixels fail.
    bool m_reflectionRight = true;
    bool m_alphaValid = false;
    double m_logKeep = 0.0;  ///< ln(1 − alpha) < 0
};

/// Without the test's `bounces`, the reflection passes' shadow drawn beyond the mirror's outline
/// darkens what is there like one shadow layer, and reads as false_shadow. It lies on the
/// leaked reflection of its receiver: false_shadow pixels connected (8-neighbours) to a
/// mirror_leak pixel, directly or through other such pixels, are reflected content outside
/// the mirror, and so mirror_leak. Row order, one thread: the result does not depend on the
/// thread count.
void reflectedShadowsAreLeaks(int width, int height, std::vector<ArtifactClass>& classMap,
                              Diagnosis& d) {
    std::vector<std::size_t> stack;
    for (std::size_t i = 0; i < classMap.size(); ++i)
        if (classMap[i] == ArtifactClass::MirrorLeak) stack.push_back(i);
    if (stack.empty() || d.of(ArtifactClass::FalseShadow).pixels == 0) return;
    std::size_t moved = 0;
    while (!stack.empty()) {
        const std::size_t i = stack.back();
        stack.pop_back();
        const int x = int(i % std::size_t(width)), y = int(i / std::size_t(width));
        for (int qy = std::max(0, y - 1); qy <= std::min(height - 1, y + 1); ++qy)
            for (int qx = std::max(0, x - 1); qx <= std::min(width - 1, x + 1); ++qx) {
                const std::size_t q = std::size_t(qy) * std::size_t(width) + std::size_t(qx);
                if (classMap[q] != ArtifactClass::FalseShadow) continue;
                classMap[q] = ArtifactClass::MirrorLeak;
                stack.push_back(q);
                ++moved;
            }
    }
    if (moved == 0) return;
    for (const ArtifactClass cls : {ArtifactClass::MirrorLeak, ArtifactClass::FalseShadow}) {
        ClassResult& c = d.classes[slot(cls)];
        c.pixels = 0;
        c.box.reset();
        for (std::size_t i = 0; i < classMap.size(); ++i) {
            if (classMap[i] != cls) continue;
            const int x = int(i % std::size_t(width)), y = int(i / std::size_t(width));
            if (!c.box) c.box = BoundingBox{x, y, x, y};
            BoundingBox& b = *c.box;
            b.x0 = std::min(b.x0, x), b.x1 = std::max(b.x1, x), b.y1 = y;
            ++c.pixels;
        }
    }
}
}  // namespace

std::vector<std::string> missingDiagnosisAovs(const std::vector<std::string>& channels) {
    std::vector<std::string> missing;
    for (const char* name : kDiagnosisAovs)
        if (std::find(channels.begin(), channels.end(), name) == channels.end())
            missing.emplace_back(name);
    return missing;
}

Diagnosis diagnose(const DiagnosisInput& in, std::vector<ArtifactClass>& classMap) {
    const int width = in.reference->width(), height = in.reference->height();
    const std::size_t pixels = std::size_t(width) * std::size_t(height);
    const Classifier classifier(in);
    const AovPlanes ref = aovPlanes(*in.reference);
    const AovPlanes& test = classifier.test();
    const bool layerReport = test.stencil && ref.shadowLayers && test.shadowLayers;

    std::uint16_t noBudgetBits = 0;
    for (int k = 1; k <= kClassCount; ++k)
        if (hasNoBudget(ArtifactClass(k))) noBudgetBits |= bit(ArtifactClass(k));
    classMap.assign(pixels, ArtifactClass::None);
    std::vector<RowPartial> rows(static_cast<std::size_t>(height));
    forEachRow(height, in.config->threads, [&](int y) {
        RowPartial& row = rows[std::size_t(y)];
        row.histogram.assign(kMaxLayers + 1, 0);
        for (int x = 0; x < width; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(width) + std::size_t(x);
            if (layerReport && (unsigned(test.stencil[i]) & aov::kStencilReceiverMask) != 0) {
                LayerReport& l = row.layers;
                ++l.receiverPixels;
                const bool refMany = ref.shadowLayers[i] >= 2.0f;
                const bool testMany = test.shadowLayers[i] >= 2.0f;
                l.referenceMultiple += refMany;
                l.testMultiple += testMany;
                if (refMany != testMany) {
                    if (!row.layersBox) row.layers.disagreeBox = BoundingBox{x, y, x, y};
                    BoundingBox& b = *row.layers.disagreeBox;
                    b.x0 = std::min(b.x0, x), b.x1 = std::max(b.x1, x), b.y1 = y;
                    row.layersBox = true;
                    ++l.disagree;
                }
            }
            if (!(in.state[i] & kFailing)) continue;
            std::uint16_t undecided = 0;
            ShadowDecision shadow;
            const ArtifactClass cls = classifier.classify(x, y, undecided, shadow);
            classMap[i] = cls;
            const std::size_t s = slot(cls);
            grow(row.boxes[s], row.counts[s], x, y);
            ++row.counts[s];
            // Undiagnosed only where a class without a budget might have explained it: one
            // with a budget (missing_shadow) could not have failed the verdict by itself.
            if (cls == ArtifactClass::Other && (undecided & noBudgetBits)) ++row.undiagnosed;
            // k = 0: a reflected shadow judged by its darkening alone, k unknown.
            if (cls == ArtifactClass::DoubleBlend && shadow.k > 0) {
                ++row.histogram[std::size_t(std::clamp(shadow.k, 0, kMaxLayers))];
                ++(shadow.fromLuminance ? row.fromLuminance : row.fromShadowLayers);
            }
        }
    });

    Diagnosis d;
    d.ran = true;
    std::vector<std::size_t> histogram(kMaxLayers + 1, 0);
    LayerReport layers;
    for (int c = 0; c < kClassCount; ++c) d.classes[std::size_t(c)].cls = ArtifactClass(c + 1);
    for (const RowPartial& row : rows) {
        for (std::size_t s = 0; s < std::size_t(kClassCount); ++s) {
            if (row.counts[s] == 0) continue;
            ClassResult& c = d.classes[s];
            if (!c.box)
                c.box = row.boxes[s];
            else
                c.box = BoundingBox{std::min(c.box->x0, row.boxes[s].x0), c.box->y0,
                                    std::max(c.box->x1, row.boxes[s].x1), row.boxes[s].y1};
            c.pixels += row.counts[s];
        }
        d.undiagnosedPixels += row.undiagnosed;
        for (std::size_t k = 0; k < histogram.size(); ++k) histogram[k] += row.histogram[k];
        d.doubleBlend.fromLuminance += row.fromLuminance;
        d.doubleBlend.fromShadowLayers += row.fromShadowLayers;
        layers.receiverPixels += row.layers.receiverPixels;
        layers.referenceMultiple += row.layers.referenceMultiple;
        layers.testMultiple += row.layers.testMultiple;
        layers.disagree += row.layers.disagree;
        if (row.layers.disagreeBox) {
            const BoundingBox& b = *row.layers.disagreeBox;
            if (!layers.disagreeBox)
                layers.disagreeBox = b;
            else
                layers.disagreeBox =
                    BoundingBox{std::min(layers.disagreeBox->x0, b.x0), layers.disagreeBox->y0,
                                std::max(layers.disagreeBox->x1, b.x1), b.y1};
        }
    }
    for (std::size_t k = 0; k < histogram.size(); ++k)
        if (histogram[k]) d.doubleBlend.histogram[int(k)] = histogram[k];
    if (layerReport) d.layers = layers;
    if (!test.bounces && classifier.hasVirtuals())
        reflectedShadowsAreLeaks(width, height, classMap, d);

    DoubleBlendReport& db = d.doubleBlend;
    db.alpha = in.shadowAlpha;
    db.kEstimated = classifier.alphaValid();
    if (!in.shadowAlpha)
        db.note = "no shadow alpha in the metadata: k is not estimated from luminance";
    else if (!db.kEstimated)
        db.note = fmt::format("shadow alpha {} is not in (0, 1): k is not estimated from luminance",
                              *in.shadowAlpha);

    // The classes whose inputs are missing, wholly or for dark pixels.
    const auto add = [&](ArtifactClass cls, std::string reason) {
        d.notDiagnosable.push_back({cls, std::move(reason)});
    };
    if (!test.bounces && !classifier.hasVirtuals()) {
        if (classifier.mirrorsInView())
            add(ArtifactClass::MirrorLeak,
                fmt::format("the test has no {} channel and the reference no virtual<id> images",
                            aov::kBounces));
        else
            d.impossible.push_back({ArtifactClass::MirrorLeak,
                                    "the reference shows no mirror and has no virtual<id> image: "
                                    "no reflection is drawn in view"});
    }
    if (in.shadowless) {
        for (const ArtifactClass cls : {ArtifactClass::DoubleBlend, ArtifactClass::ShadowOverhang,
                                        ArtifactClass::FalseShadow, ArtifactClass::MissingShadow})
            d.impossible.push_back({cls,
                                    "the scene has no shadow (the reference's shadowAlpha is "
                                    "\"none\")"});
        return d;
    }
    const std::string dark = fmt::format(
        "where the reference is darker than linear luminance {}, the test has no {} channel",
        kMinSignal, aov::kShadow);
    const std::string noAlpha = fmt::format(
        "no shadow alpha in (0, 1) to measure the darkening by, and the test has no {} channel",
        aov::kShadow);
    if (!test.shadowLayers && (!classifier.alphaValid() || !test.shadow))
        add(ArtifactClass::DoubleBlend,
            classifier.alphaValid()
                ? fmt::format("where the reference is darker than linear luminance {}, the test "
                              "has no {} channel",
                              kMinSignal, aov::kShadowLayers)
                : fmt::format("no shadow alpha in (0, 1) to estimate k with, and the test has no "
                              "{} channel",
                              aov::kShadowLayers));
    if (!test.shadow)
        for (const ArtifactClass cls : {ArtifactClass::ShadowOverhang, ArtifactClass::FalseShadow,
                                        ArtifactClass::MissingShadow})
            add(cls, classifier.alphaValid() ? dark : noAlpha);
    return d;
}

}  // namespace stencilref::compare::detail
