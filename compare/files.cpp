// compareFiles: the policy of reading a pair of image files in bands or whole, in one place, so
// that the CLI, validate and the fuzz harness compare files by the same path.

#include <optional>
#include <stdexcept>

#include "compare/compare.h"
#include "core/image.h"

namespace stencilref::compare {

namespace {

ImageInfo headerOf(const ImageReader& reader) {
    return {reader.width(), reader.height(), reader.channelNames(), reader.metadata()};
}

}  // namespace

FileComparison compareFiles(const std::filesystem::path& reference,
                            const std::filesystem::path& test, const CompareConfig& config,
                            const FileReadOptions& options) {
    FileComparison out;
    {
        ImageReader refReader(reference, options.maxSide, "image");
        ImageReader testReader(test, options.maxSide, "image");
        out.reference = headerOf(refReader);
        out.test = headerOf(testReader);
        out.inBands =
            !canDiagnose(out.reference.channels) && !config.perceptual && !options.keepImages;
        if (out.inBands) {
            BandComparison bands(out.reference, out.test, config);
            Image refBand = refReader.makeBand(options.bandRows);
            Image testBand = testReader.makeBand(options.bandRows);
            for (int y = 0; y < out.reference.height;) {
                const int rows = refReader.readRows(y, refBand);
                // Both heights were checked equal: a reader that stops early is a bug of ours,
                // not bad input (the fuzz harness reports it as a finding).
                if (testReader.readRows(y, testBand) != rows)
                    throw std::logic_error("the two readers gave different row counts");
                bands.addRows(refBand, testBand, y, rows);
                y += rows;
            }
            out.result = bands.finish();
        }
    }
    if (out.inBands) {
        // Pixels fail: worth reading both whole once more for the hints.
        if (wantsHints(out.result.metrics))
            setHints(out.result, findHints(readImage(reference, options.maxSide, "image"),
                                           readImage(test, options.maxSide, "image"), config));
        return out;
    }
    // One after the other: OpenEXR already decodes each file on every core, and reading both at
    // once would hold two files' decoding buffers at the same time.
    Image referenceImage = readImage(reference, options.maxSide, "image");
    Image testImage = readImage(test, options.maxSide, "image");
    out.result = compare(referenceImage, testImage, config);
    if (options.keepImages) {
        out.referenceImage = std::move(referenceImage);
        out.testImage = std::move(testImage);
    }
    return out;
}

}  // namespace stencilref::compare
