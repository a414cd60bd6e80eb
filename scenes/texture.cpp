// Texture loading (sRGB files decoded to linear once, here) and the GL sampling rules.

#include <cmath>
#include <memory>

#include "core/error.h"
#include "core/image.h"
#include "scenes/limits.h"
#include "scenes/texture.h"

namespace stencilref::scenes {

Texture loadTexture(const std::filesystem::path& path) {
    const std::string name = path.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw Error(name, "texture file does not exist or is not a regular file");
    // readImage decodes integer files (PNG) from sRGB and keeps float files (EXR) linear.
    const Image image = readImage(path, kMaxImageSide, "texture");
    const std::span<const float> r = image.channel(0), g = image.channel(1), b = image.channel(2);

    Texture texture;
    texture.path = path;
    texture.width = image.width();
    texture.height = image.height();
    texture.texels.resize(image.pixelCount());
    const std::size_t width = std::size_t(image.width());
    for (std::size_t y = 0; y < std::size_t(image.height()); ++y) {
        // File row 0 is the top of the image (v = 1); texel row 0 is the bottom (v = 0).
        const std::size_t t = std::size_t(image.height()) - 1 - y;
        for (std::size_t x = 0; x < width; ++x) {
            const std::size_t i = y * width + x;
            const glm::vec3 c(r[i], g[i], b[i]);
            if (!std::isfinite(c.r) || !std::isfinite(c.g) || !std::isfinite(c.b))
                throw Error(name, "texture has a non-finite texel");
            texture.texels[t * width + x] = c;
        }
    }
    return texture;
}

namespace {

int wrapIndex(int i, int n, Wrap wrap) {
    if (wrap == Wrap::Clamp) return i < 0 ? 0 : (i >= n ? n - 1 : i);
    const int m = i % n;
    return m < 0 ? m + n : m;
}

/// floor() to int, saturated so that huge or non-finite coordinates stay defined.
int floorToInt(float x) {
    if (!(x > -1.0e9f)) return -1000000000;
    if (!(x < 1.0e9f)) return 1000000000;
    return int(std::floor(x));
}

}  // namespace

glm::vec3 sampleTexture(const Texture& texture, Filter filter, Wrap wrap, glm::vec2 uv) {
    const int w = texture.width;
    const int h = texture.height;
    const float u = uv.x * float(w);
    const float v = uv.y * float(h);
    if (filter == Filter::Nearest)
        return texture.texel(wrapIndex(floorToInt(u), w, wrap), wrapIndex(floorToInt(v), h, wrap));

    const float us = u - 0.5f;
    const float vs = v - 0.5f;
    const int i0 = floorToInt(us);
    const int j0 = floorToInt(vs);
    const float a = us - std::floor(us);
    const float b = vs - std::floor(vs);
    const int ia = wrapIndex(i0, w, wrap), ib = wrapIndex(i0 + 1, w, wrap);
    const int ja = wrapIndex(j0, h, wrap), jb = wrapIndex(j0 + 1, h, wrap);
    return (1.0f - a) * (1.0f - b) * texture.texel(ia, ja) +
           a * (1.0f - b) * texture.texel(ib, ja) + (1.0f - a) * b * texture.texel(ia, jb) +
           a * b * texture.texel(ib, jb);
}

}  // namespace stencilref::scenes
