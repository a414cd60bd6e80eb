#pragma once
/// compare: says whether two images agree and, when the reference carries the AOVs of
/// docs/aov.md, why they do not. Generic metrics first (as idiff reports them, without its false
/// passes), then every failing pixel gets exactly one artifact class of the stencil technique,
/// and the classes decide the verdict (docs/compare.md).
///
/// Conventions: pixel (x, y) has row 0 at the top. Colour planes hold linear RGB; comparing in
/// sRGB encodes them first (R, G, B only; A and AOV channels are compared raw). Thresholds are in
/// units of 1/255 of the compared values, whichever the space. Error values in the result are in
/// the compared space with 1.0 as full scale. This module knows images and the AOV contract of
/// core/aov.h, never the renderers.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/deadline.h"
#include "core/error.h"
#include "core/image.h"

namespace stencilref::compare {

/// Where colour differences are measured.
enum class Space {
    Srgb,    ///< as a viewer sees them: linear R, G, B encoded with the sRGB transfer function
    Linear,  ///< the stored linear values
};

/// One AOV channel compared raw, besides the colour (`--channels objectId,Z:0.001`).
struct ChannelTolerance {
    std::string name;        ///< the EXR channel name, e.g. "objectId"
    double tolerance = 0.0;  ///< largest absolute difference that still agrees (0: exact)
};

/// The artifact classes, in the order they are decided. None marks a pixel that does not fail.
enum class ArtifactClass : std::uint8_t {
    None,
    Nonfinite,           ///< NaN or Inf in a compared channel (Z = +inf excepted)
    Edge,                ///< a discontinuity shifted by at most the edge radius
    MirrorLeak,          ///< reflected content outside the reference's mirrors
    ReflectionMismatch,  ///< wrong inside a mirror, but not a shadow of the same receiver
    DoubleBlend,         ///< a receiver's shadow blended k >= 2 times
    ShadowOverhang,      ///< shadow beyond a receiver
    FalseShadow,         ///< shadow where the reference is lit
    MissingShadow,       ///< lit where the reference is in shadow
    Other,               ///< every other failing pixel
};
/// The classes after None, in their order.
inline constexpr int kClassCount = 9;

/// The class's name in reports and JSON ("mirror_leak", ...); "none" for None.
const char* className(ArtifactClass cls);
/// The class's colour in the class map, sRGB 8-bit; None is black.
std::array<std::uint8_t, 3> classColour(ArtifactClass cls);

// The thresholds' documented defaults and ranges (docs/compare.md), named once: CompareConfig,
// compare()'s checks, the CLI's flags and the scene files' `thresholds` all read these.
/// CompareConfig::failThreshold's default (1/255 units; any non-negative number).
inline constexpr double kDefaultFailThreshold = 3.0;
/// CompareConfig::warnThreshold's default (1/255 units; any non-negative number).
inline constexpr double kDefaultWarnThreshold = 1.0;
/// The fail percentage without the diagnosis when none is given: any failing pixel fails.
inline constexpr double kDefaultFailPercent = 0.0;
/// The fail percentage with the diagnosis when none is given.
inline constexpr double kDefaultDiagnosedFailPercent = 0.1;
/// The largest percentage (fail percentage, edge budget): the whole image.
inline constexpr double kMaxPercent = 100.0;
/// CompareConfig::edgeRadius's default and largest value (pixels).
inline constexpr int kDefaultEdgeRadius = 1;
inline constexpr int kMaxEdgeRadius = 64;
/// CompareConfig::edgeBudget's default (percent).
inline constexpr double kDefaultEdgeBudget = 0.5;
/// The diff map's gain (makeDiffMap's scale) where the user gives none.
inline constexpr double kDefaultDiffScale = 10.0;
/// CompareConfig::subpixelBits's default: GL's minimum sub-pixel precision (GL_SUBPIXEL_BITS).
inline constexpr int kDefaultSubpixelBits = 4;
/// The largest CompareConfig::subpixelBits: beyond it the tolerance is nil anyway.
inline constexpr int kMaxSubpixelBits = 16;

/// How to compare. Defaults are the documented ones (docs/compare.md).
struct CompareConfig {
    Space space = Space::Srgb;
    /// A pixel fails when a compared colour channel differs by more than this (1/255 units).
    double failThreshold = kDefaultFailThreshold;
    /// A pixel warns when a compared colour channel differs by more than this (1/255 units);
    /// decided on its own, whether or not anything fails.
    double warnThreshold = kDefaultWarnThreshold;
    /// Share of the image (percent, 0..kMaxPercent) that may fail: without the diagnosis, all
    /// failing pixels together (default kDefaultFailPercent: any failing pixel fails, as idiff);
    /// with it, the classes without a budget of their own together (default
    /// kDefaultDiagnosedFailPercent). effectiveFailPercent gives the one that applies.
    std::optional<double> failPercent;
    /// Radius of the edge tolerance in pixels (Chebyshev distance), 0..kMaxEdgeRadius.
    int edgeRadius = kDefaultEdgeRadius;
    /// Share of the image (percent, 0..kMaxPercent) that `edge` pixels may cover.
    double edgeBudget = kDefaultEdgeBudget;
    /// The coarsest sub-pixel precision (GL_SUBPIXEL_BITS) the test's rasterizer may have:
    /// positions up to 2^-(bits+1) pixel off are tolerated as `edge` where the reference has
    /// detail finer than a pixel (docs/compare.md). Default GL's minimum; each bit more halves
    /// the tolerance; 0..kMaxSubpixelBits. nullopt: the precision the test declares (its
    /// `subpixelBits` metadata), else kDefaultSubpixelBits.
    std::optional<int> subpixelBits;
    /// Also compare A (raw, thresholds as for colour).
    bool compareAlpha = false;
    /// AOV channels compared raw; each must exist in both images.
    std::vector<ChannelTolerance> channels;
    /// Compare images from different scenes or with a different shadow alpha.
    bool force = false;
    /// Let a warning fail the verdict.
    bool warnAsError = false;
    /// Add Hector Yee's perceptual metric (OpenImageIO), advisory: never in the verdict.
    bool perceptual = false;
    /// Keep the class of every pixel in CompareResult::classMap (for makeClassMap).
    bool keepClassMap = false;
    /// How the images are named in messages and errors (the CLI passes the file names).
    std::string referenceName = "reference";
    std::string testName = "test";
    /// Worker threads; 0 = all cores. The result is the same whatever the count.
    int threads = 0;
    /// Checked between bands of rows and between the comparison's phases: once it has passed,
    /// the comparison throws OverTimeError naming the test image (testName). No pixel of a
    /// result depends on it.
    Deadline deadline;
};

/// The fail percentage that applies to a comparison with (`diagnosed`) or without the diagnosis:
/// the config's, else the default of that kind.
inline double effectiveFailPercent(const CompareConfig& config, bool diagnosed) {
    return config.failPercent.value_or(diagnosed ? kDefaultDiagnosedFailPercent
                                                 : kDefaultFailPercent);
}

/// An inclusive pixel rectangle, row 0 at the top.
struct BoundingBox {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// The largest difference of one compared value.
struct MaxError {
    double value = 0.0;      ///< |reference − test| in the compared space
    int x = 0, y = 0;        ///< its pixel (the first in row order when several tie)
    std::string channel;     ///< its channel ("G")
    double reference = 0.0;  ///< the reference's value there, in the compared space
    double test = 0.0;       ///< the test's value there, in the compared space
};

/// NaN and Inf values of one compared channel in each image.
struct NonfiniteCount {
    std::string channel;
    std::size_t reference = 0;
    std::size_t test = 0;
};

/// The generic metrics over the compared colour channels of the finite pixels.
struct Metrics {
    std::size_t pixels = 0;        ///< width × height
    std::size_t finitePixels = 0;  ///< pixels whose compared values are all finite
    double meanError = 0.0;        ///< mean |Δ| over finite pixels and colour channels
    double rmse = 0.0;             ///< root of the mean squared Δ, same values
    /// 20·log10(peak / rmse); nullopt when rmse is 0 (identical) or undefined.
    std::optional<double> psnr;
    double psnrPeak = 1.0;  ///< the peak value the PSNR is stated for (full scale)
    MaxError maxError;
    /// Per-pixel error (the largest |Δ| over the colour channels of the pixel), nearest rank.
    double p50 = 0.0, p95 = 0.0, p99 = 0.0;
    /// Pixels over the warn threshold, failing pixels included.
    std::size_t pixelsOverWarn = 0;
    /// Failing pixels: a colour channel over the fail threshold, an AOV channel over its
    /// tolerance, or a nonfinite compared value.
    std::size_t pixelsOverFail = 0;
    /// Pixels with a NaN or Inf among their compared values (in either image).
    std::size_t nonfinitePixels = 0;
    /// Per compared channel, those with a NaN or Inf in either image.
    std::vector<NonfiniteCount> nonfinite;
};

/// The comparison of one AOV channel asked for in CompareConfig::channels.
struct ChannelResult {
    std::string name;
    double tolerance = 0.0;
    double meanError = 0.0;  ///< over the pixels where both values are finite or equal
    MaxError maxError;
    std::size_t pixelsOverTolerance = 0;
};

/// One artifact class's share of the failing pixels.
struct ClassResult {
    ArtifactClass cls = ArtifactClass::Other;
    std::size_t pixels = 0;
    std::optional<BoundingBox> box;  ///< nullopt when the class has no pixel
};

/// A class the diagnosis could not decide, and why (a missing input).
struct NotDiagnosable {
    ArtifactClass cls = ArtifactClass::Other;
    std::string reason;
};

/// The blend count k of the double_blend pixels.
struct DoubleBlendReport {
    std::optional<double> alpha;  ///< the shadow alpha of the metadata
    bool kEstimated = false;      ///< whether k was estimated from luminance (0 < alpha < 1)
    std::string note;             ///< why it was not, when it was not
    std::map<int, std::size_t> histogram;  ///< k → double_blend pixels
    std::size_t fromLuminance = 0;         ///< pixels whose k came from linear luminance
    std::size_t fromShadowLayers = 0;      ///< pixels whose k came from the test's shadowLayers
};

/// Multiple shadow layers on receiver pixels, according to each image (the test must carry
/// `stencil`, both `shadowLayers`).
struct LayerReport {
    std::size_t receiverPixels = 0;     ///< pixels the test's stencil marks as a receiver's
    std::size_t referenceMultiple = 0;  ///< of those, reference shadowLayers >= 2
    std::size_t testMultiple = 0;       ///< of those, test shadowLayers >= 2
    std::size_t disagree = 0;           ///< of those, one says >= 2 and the other does not
    std::optional<BoundingBox> disagreeBox;
};

/// The technique's diagnosis (when the reference carries the AOVs).
struct Diagnosis {
    bool ran = false;  ///< false: the reference has no AOVs; classes are empty
    /// One entry per class in order (Nonfinite .. Other).
    std::array<ClassResult, kClassCount> classes{};
    std::vector<NotDiagnosable> notDiagnosable;
    /// Classes that cannot occur in the scene (mirror_leak without a mirror), and why: they are
    /// decided (none), not undiagnosable.
    std::vector<NotDiagnosable> impossible;
    /// `other` pixels that a class that could not be diagnosed might have explained: these have
    /// no budget.
    std::size_t undiagnosedPixels = 0;
    DoubleBlendReport doubleBlend;
    std::optional<LayerReport> layers;

    /// The entry of `cls` (not None).
    const ClassResult& of(ArtifactClass cls) const { return classes[std::size_t(cls) - 1]; }
};

/// The advisory perceptual metric.
struct PerceptualResult {
    std::size_t pixelsFailed = 0;  ///< pixels Yee's metric sees as different
    /// Pixels with a NaN or Inf in R, G or B of either image: not comparable, so not given to
    /// the metric (they fail the verdict as `nonfinite` pixels anyway).
    std::size_t nonfinitePixels = 0;
    double maxError = 0.0;
    int x = 0, y = 0;  ///< the worst pixel
};

/// What the image pair's metadata said.
struct ProvenanceReport {
    bool referenceKnown = false;  ///< the reference has stencilref metadata
    bool testKnown = false;
    std::optional<double> shadowAlpha;  ///< the reference's (nullopt: none or unknown)
    std::optional<int> referenceMaxDepth, testMaxDepth;
};

/// The verdict and its reason.
enum class Status { Pass, Warn, Fail };

/// "pass", "warn" or "fail".
const char* statusName(Status status);

/// Everything compare() found.
struct CompareResult {
    int width = 0, height = 0;
    Space space = Space::Srgb;
    /// The compared colour channels ("R", "G", "B", maybe "A").
    std::vector<std::string> colourChannels;
    Metrics metrics;
    std::vector<ChannelResult> channels;  ///< one per CompareConfig::channels entry
    Diagnosis diagnosis;
    ProvenanceReport provenance;
    /// The sub-pixel precision the tolerance used: CompareConfig::subpixelBits, else the
    /// test's declared one, else kDefaultSubpixelBits.
    int subpixelBits = kDefaultSubpixelBits;
    /// Facts about the inputs a user should know (unknown provenance, a different max depth).
    std::vector<std::string> notes;
    /// One line per set-up mistake that explains a test differing everywhere (flipped, ...).
    std::vector<std::string> hints;
    std::optional<PerceptualResult> perceptual;
    Status status = Status::Pass;
    std::string reason;  ///< one sentence: why the verdict is what it is
    /// The class of every pixel (row-major, row 0 at the top) when CompareConfig::keepClassMap.
    std::vector<ArtifactClass> classMap;

    /// The exit code of the verdict: 0 pass or warn, 1 fail (a warning fails with warnAsError).
    int exitCode() const { return status == Status::Fail ? 1 : 0; }
};

/// A pair refused for a difference that CompareConfig::force lets through (another scene,
/// another shadow alpha): the message says what differs and that it is refused unless forced;
/// the caller names its own way of forcing (the CLI its flag).
class ForceableError : public Error {
public:
    using Error::Error;
};

/// What the comparison checks of an image before its pixels.
struct ImageInfo {
    int width = 0, height = 0;
    std::vector<std::string> channels;            ///< names, R, G, B, A first
    std::map<std::string, std::string> metadata;  ///< the `stencilref:` keys
};

/// The header of `image`.
ImageInfo headerOf(const Image& image);

/// Whether a reference with these channels carries the AOVs the diagnosis needs.
bool canDiagnose(const std::vector<std::string>& referenceChannels);

/// Compares `test` against `reference`. The images must have the same size and every compared
/// channel; their metadata must agree on the sampling (and on scene and shadow alpha unless
/// `force`). Throws stencilref::Error naming the image (config's names) otherwise. "The images
/// differ" is a result, never an error.
CompareResult compare(const Image& reference, const Image& test, const CompareConfig& config);

/// The classes that, each on its own, fail the verdict of `result` (made with `config`): a class
/// without a budget with any pixel, `edge` beyond the edge budget, and each of
/// `reflection_mismatch`, `missing_shadow` and `other` beyond the fail percentage by itself. In
/// class order; empty without a diagnosis.
std::vector<ArtifactClass> failingClasses(const CompareResult& result, const CompareConfig& config);

/// The pixels of `reflection_mismatch`, `missing_shadow` and `other` (less the undiagnosed ones),
/// which share one budget, the fail percentage: the verdict fails when they exceed it together,
/// even when none of them does alone. 0 without a diagnosis.
std::size_t sharedBudgetPixels(const CompareResult& result);
/// Whether sharedBudgetPixels exceeds the fail percentage of `config`: the verdict fails then.
bool sharedBudgetFails(const CompareResult& result, const CompareConfig& config);
/// The classes of the shared budget that have pixels, each with its part of sharedBudgetPixels
/// (`other` less the undiagnosed pixels), in class order; empty without a diagnosis.
std::vector<std::pair<ArtifactClass, std::size_t>> sharedBudgetClasses(const CompareResult& result);
/// Those classes in words, as the reasons name them: "reflection_mismatch" for one,
/// "reflection_mismatch (40) and other (8)" for more (never a class without pixels).
std::string sharedBudgetWords(const CompareResult& result);
/// A count of pixels in words: "1 pixel", "2 pixels".
std::string pixelCount(std::size_t n);

/// The generic comparison of a pair fed in bands of rows, top to bottom, so that neither image is
/// held whole: what compare() gives for a reference without the AOVs, less the hints and the
/// perceptual metric, which need whole images (findHints gives the hints). The same bytes as
/// compare() whatever the band height.
class BandComparison {
public:
    /// Checks the pair as compare() does (size, asked channels, metadata). Throws
    /// stencilref::Error naming the image.
    BandComparison(const ImageInfo& reference, const ImageInfo& test, const CompareConfig& config);
    ~BandComparison();
    BandComparison(const BandComparison&) = delete;
    BandComparison& operator=(const BandComparison&) = delete;

    /// Compares the first `rows` rows of two bands that hold rows y, y + 1, ... of each image
    /// (with the channels of their headers, as ImageReader::makeBand makes them).
    void addRows(const Image& reference, const Image& test, int y, int rows);
    /// The result, once every row was added.
    CompareResult finish();

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

/// How compareFiles reads a pair of image files.
struct FileReadOptions {
    /// The most pixels on a side of either image; a larger one is refused before it is read.
    int maxSide = std::numeric_limits<int>::max();
    /// Rows per band when the pair is compared as it is read (about 4 MB per RGBA band at 3840
    /// wide). The result is the same whatever the height.
    int bandRows = 64;
    /// Read both images whole and keep them in the result, for the maps (makeDiffMap,
    /// makeClassMap) the caller draws after the comparison.
    bool keepImages = false;
};

/// The comparison of two image files and what was read of them.
struct FileComparison {
    CompareResult result;
    ImageInfo reference, test;  ///< the files' headers
    /// Whether the pair was compared in bands of rows as it was read (neither held whole).
    bool inBands = false;
    /// Both images, whole, when FileReadOptions::keepImages.
    std::optional<Image> referenceImage, testImage;
};

/// Whether a comparison with `config` reads channel `name` of an image file: R, G, B, A, the
/// AOVs of docs/aov.md, the virtual images and the channels asked for. compareFiles reads no
/// other channel (a file's other channels cost neither time to convert nor memory).
bool readsChannel(const std::string& name, const CompareConfig& config);

/// `path` read whole, with only the channels a comparison with `config` reads (readsChannel), as
/// compareFiles reads a file it holds whole; `role` names the file in errors ("the image under
/// test"). Throws stencilref::Error.
Image readForComparison(const std::filesystem::path& path, const CompareConfig& config, int maxSide,
                        const char* role);

/// Reads and compares two image files (EXR or PNG, as readImage reads them), the one way every
/// caller compares files. Without the diagnosis (the reference lacks the AOVs), the perceptual
/// metric or kept images, no pixel is needed twice: the pair is compared in bands as it is read
/// (BandComparison), keeping whole only what findHints reads (R, G, B and hintsReadChannel), so
/// that failing pixels get their hints without a second read; otherwise each is read whole, one
/// after the other, and compared by compare(). Either way each file is read once, only its
/// channels that readsChannel accepts, and the result is the same. Throws stencilref::Error
/// naming the file.
FileComparison compareFiles(const std::filesystem::path& reference,
                            const std::filesystem::path& test, const CompareConfig& config,
                            const FileReadOptions& options = {});

/// Whether any pixel fails, so that a set-up mistake may explain it: compare() then adds the
/// hints; a BandComparison's user may call findHints and setHints.
bool wantsHints(const Metrics& metrics);

/// Sets the hints of `result` (decided without them); a failing verdict's reason then begins
/// with `set-up mismatch: ` and the first hint, the classes following as secondary.
void setHints(CompareResult& result, std::vector<std::string> hints);

/// One line per set-up mistake that makes the test match the reference far better when
/// corrected: flipped vertically, linear stored as sRGB or the reverse, half a pixel off,
/// another field of view or aspect ratio, undecoded textures, another shadow blend. compare()
/// adds them whenever a pixel fails.
std::vector<std::string> findHints(const Image& reference, const Image& test,
                                   const CompareConfig& config);
/// Whether findHints reads channel `name` of the reference besides R, G, B (the AOVs that say
/// where the mirrors and shadows are, where the reference has them); of the test it reads only
/// R, G, B.
bool hintsReadChannel(const std::string& name);

/// |reference − test| × scale as a heat map (black, red, yellow, white as the difference grows
/// to 1), the largest over the compared colour channels, in the config's space; nonfinite pixels
/// are magenta.
DisplayImage makeDiffMap(const Image& reference, const Image& test, const CompareConfig& config,
                         double scale);

/// Each pixel in the colour of its class (classColour); passing pixels show the reference's
/// luminance, dimmed, so the classes can be placed. `result` must hold a classMap.
DisplayImage makeClassMap(const Image& reference, const CompareResult& result);

}  // namespace stencilref::compare
