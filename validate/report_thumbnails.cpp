// The rows' thumbnails: small PNGs beside the row images, so that the page's list decodes a few
// kilobytes per row instead of the full images (a 4K report's list would otherwise decode
// hundreds of megabytes of pixels before it shows).

#include <algorithm>
#include <map>
#include <system_error>
#include <tuple>

#include "core/error.h"
#include "core/image.h"
#include "validate/report.h"

namespace stencilref::validate {

namespace {

namespace fs = std::filesystem;

/// How a block of pixels becomes one thumbnail pixel.
enum class Reduce {
    Average,    ///< photographs: the block's mean, in linear light
    Brightest,  ///< maps on black: each channel's largest value, so a lone failing pixel stays
};

Image shrink(const Image& image, int width, Reduce reduce) {
    const int height = std::max(
        1, static_cast<int>(static_cast<long long>(image.height()) * width / image.width()));
    Image out(width, height);
    for (int ty = 0; ty < height; ++ty) {
        const int y0 = static_cast<int>(static_cast<long long>(ty) * image.height() / height);
        const int y1 = std::max(
            y0 + 1, static_cast<int>(static_cast<long long>(ty + 1) * image.height() / height));
        for (int tx = 0; tx < width; ++tx) {
            const int x0 = static_cast<int>(static_cast<long long>(tx) * image.width() / width);
            const int x1 = std::max(
                x0 + 1, static_cast<int>(static_cast<long long>(tx + 1) * image.width() / width));
            for (std::size_t c = 0; c < 3; ++c) {
                double sum = 0.0;
                float top = 0.0f;
                for (int y = y0; y < y1; ++y)
                    for (int x = x0; x < x1; ++x) {
                        const float v = image.at(c, x, y);
                        sum += v;
                        top = std::max(top, v);
                    }
                out.at(c, tx, ty) = reduce == Reduce::Brightest
                                        ? top
                                        : static_cast<float>(sum / ((y1 - y0) * (x1 - x0)));
            }
        }
    }
    return out;
}

/// `X.png` → `X<suffix>` (the path as the report writes it, relative, with `/`).
std::string smallName(const std::string& png, const char* suffix) {
    const std::string ext = ".png";
    const std::string stem = png.size() > ext.size() && png.ends_with(ext)
                                 ? png.substr(0, png.size() - ext.size())
                                 : png;
    return stem + suffix;
}

/// A PNG path that stays inside the report folder: relative, without `..` (report.json may come
/// from elsewhere, through merge; a thumbnail is never written outside the folder).
bool inside(const std::string& png) {
    if (png.empty() || !png.ends_with(".png")) return false;
    const fs::path path(png);
    if (path.is_absolute() || path.has_root_name() || path.has_root_directory()) return false;
    return std::none_of(path.begin(), path.end(),
                        [](const fs::path& part) { return part == ".."; });
}

struct Made {
    std::string thumb, preview;  ///< empty: none
    int width = 0, height = 0;
};

class Thumbnailer {
public:
    explicit Thumbnailer(const fs::path& dir) : m_dir(dir) {}

    Made make(const std::string& png, Reduce reduce) {
        if (!inside(png)) return {};
        if (const auto it = m_made.find(png); it != m_made.end()) return it->second;
        Made made;
        std::error_code ec;
        const fs::path source = m_dir / png;
        if (fs::is_regular_file(source, ec)) {
            try {
                const ImageHeader header = readImageHeader(source);
                made.width = header.width;
                made.height = header.height;
                if (header.width > kThumbnailWidth) {
                    const Image image = readImage(source);
                    made.thumb = smallName(png, ".thumb.png");
                    writeImage(shrink(image, kThumbnailWidth, reduce), m_dir / made.thumb);
                    if (header.width > kPreviewWidth) {
                        made.preview = smallName(png, ".preview.png");
                        writeImage(shrink(image, kPreviewWidth, reduce), m_dir / made.preview);
                    }
                }
            } catch (const Error&) {
                made = {};  // an unreadable image: the page shows what it can
            }
        }
        m_made.emplace(png, made);
        return made;
    }

private:
    fs::path m_dir;
    std::map<std::string, Made> m_made;  ///< by PNG: a set's reference serves several rows
};

}  // namespace

void addThumbnails(Report& report, const fs::path& dir) {
    Thumbnailer thumbnailer(dir);
    for (Row& row : report.rows) {
        RowImages& im = row.images;
        const std::tuple<const std::string*, std::string*, std::string*> images[] = {
            {&im.reference, &im.thumbnails.reference, &im.previews.reference},
            {&im.test, &im.thumbnails.test, &im.previews.test},
            {&im.diff, &im.thumbnails.diff, &im.previews.diff},
            {&im.classes, &im.thumbnails.classes, &im.previews.classes},
        };
        bool sized = false;  // the size is the first image's that could be read
        for (const auto& [png, thumb, preview] : images) {
            const bool map = png == &im.diff || png == &im.classes;
            const Made made = thumbnailer.make(*png, map ? Reduce::Brightest : Reduce::Average);
            if (!made.thumb.empty()) *thumb = made.thumb;
            if (!made.preview.empty()) *preview = made.preview;
            if (!sized && made.width > 0) {
                im.width = made.width;
                im.height = made.height;
                sized = true;
            }
        }
    }
}

}  // namespace stencilref::validate
