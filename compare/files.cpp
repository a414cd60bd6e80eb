// compareFiles: the policy of reading a pair of image files in bands or whole, in one place, so
// that the CLI, validate and the fuzz harness compare files by the same path.

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "compare/compare.h"
#include "core/aov.h"
#include "core/image.h"

namespace stencilref::compare {

namespace {

ImageInfo headerOf(const ImageReader& reader) {
    return {reader.width(), reader.height(), reader.channelNames(), reader.metadata()};
}

/// Opens `path`, to read only what a comparison with `config` reads of it.
void openFor(std::optional<ImageReader>& reader, const std::filesystem::path& path,
             const CompareConfig& config, const FileReadOptions& options) {
    reader.emplace(path, options.maxSide, "image");
    reader->keepChannels([&](const std::string& name) { return readsChannel(name, config); });
}

Image readWhole(ImageReader& reader) {
    Image image = reader.makeBand(reader.height());
    reader.readRows(0, image);
    image.metadata() = reader.metadata();
    return image;
}

/// The channels of an image that findHints reads, held whole while the pair is read in bands:
/// a pair whose pixels fail gets its hints without reading the files again.
class HintCopy {
public:
    HintCopy(const ImageReader& reader, bool reference) : m_image(reader.width(), reader.height()) {
        for (const std::string& name : reader.channelNames())
            if (name != "R" && name != "G" && name != "B" && name != "A" && reference &&
                hintsReadChannel(name))
                m_image.addChannel(name);
        m_image.metadata() = reader.metadata();
    }

    /// Copies the first `rows` rows of `band` (rows y, y + 1, ... of the image).
    void add(const Image& band, int y, int rows) {
        const std::size_t width = std::size_t(m_image.width());
        const std::size_t count = std::size_t(rows) * width, at = std::size_t(y) * width;
        for (std::size_t c = 0; c < m_image.channelNames().size(); ++c) {
            if (c == 3) continue;  // A: findHints compares R, G, B
            const std::span<const float> from = band.channel(m_image.channelNames()[c]);
            std::copy_n(from.begin(), count, m_image.channel(c).begin() + std::ptrdiff_t(at));
        }
    }

    const Image& image() const { return m_image; }

private:
    Image m_image;
};

}  // namespace

bool readsChannel(const std::string& name, const CompareConfig& config) {
    if (name == "R" || name == "G" || name == "B" || name == "A") return true;
    for (const aov::AovChannel& a : aov::kAovTable)
        if (name == a.name) return true;
    if (aov::looksLikeVirtualChannel(name)) return true;
    return std::any_of(config.channels.begin(), config.channels.end(),
                       [&](const ChannelTolerance& ch) { return ch.name == name; });
}

Image readForComparison(const std::filesystem::path& path, const CompareConfig& config, int maxSide,
                        const char* role) {
    ImageReader reader(path, maxSide, role);
    reader.keepChannels([&](const std::string& name) { return readsChannel(name, config); });
    return readWhole(reader);
}

FileComparison compareFiles(const std::filesystem::path& reference,
                            const std::filesystem::path& test, const CompareConfig& config,
                            const FileReadOptions& options) {
    FileComparison out;
    std::optional<ImageReader> refReader, testReader;
    openFor(refReader, reference, config, options);
    openFor(testReader, test, config, options);
    out.reference = headerOf(*refReader);
    out.test = headerOf(*testReader);
    out.inBands = !canDiagnose(out.reference.channels) && !config.perceptual && !options.keepImages;
    if (out.inBands) {
        BandComparison bands(out.reference, out.test, config);
        Image refBand = refReader->makeBand(options.bandRows);
        Image testBand = testReader->makeBand(options.bandRows);
        HintCopy refCopy(*refReader, true), testCopy(*testReader, false);
        for (int y = 0; y < out.reference.height;) {
            config.deadline.check(config.testName);
            const int rows = refReader->readRows(y, refBand);
            // Both heights were checked equal: a reader that stops early is a bug of ours,
            // not bad input (the fuzz harness reports it as a finding).
            if (testReader->readRows(y, testBand) != rows)
                throw std::logic_error("the two readers gave different row counts");
            bands.addRows(refBand, testBand, y, rows);
            refCopy.add(refBand, y, rows);
            testCopy.add(testBand, y, rows);
            y += rows;
        }
        out.result = bands.finish();
        if (wantsHints(out.result.metrics)) {
            config.deadline.check(config.testName);
            setHints(out.result, findHints(refCopy.image(), testCopy.image(), config));
        }
        return out;
    }
    // One after the other: OpenEXR already decodes each file on every core, and reading both at
    // once would hold two files' decoding buffers at the same time.
    Image referenceImage = readWhole(*refReader);
    refReader.reset();
    config.deadline.check(config.testName);
    Image testImage = readWhole(*testReader);
    testReader.reset();
    out.result = compare(referenceImage, testImage, config);
    if (options.keepImages) {
        out.referenceImage = std::move(referenceImage);
        out.testImage = std::move(testImage);
    }
    return out;
}

}  // namespace stencilref::compare
