// Texture loading (sRGB files decoded to linear once, here) and the GL sampling rules.

#include <cmath>
#include <memory>

#include <OpenImageIO/imageio.h>

#include "core/error.h"
#include "core/image.h"
#include "scenes/texture.h"

namespace stencilref::scenes {

Texture loadTexture(const std::filesystem::path& path) {
    const std::string name = path.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw Error(name, "texture file does not exist or is not a regular file");
    auto input = OIIO::ImageInput::open(name);
    if (!input) throw Error(name, "cannot read texture: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = input->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.width > 16384 || spec.height > 16384)
        throw Error(name, "texture size must be 1..16384 pixels a side");
    const int channels = spec.nchannels;
    std::vector<float> pixels(std::size_t(spec.width) * spec.height * channels);
    if (!input->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, pixels.data()))
        throw Error(name, "cannot decode texture: " + input->geterror());
    // Integer files (PNG) hold sRGB-encoded colour; float files are linear already.
    const bool srgb = !spec.format.is_floating_point();

    Texture texture;
    texture.path = path;
    texture.width = spec.width;
    texture.height = spec.height;
    texture.texels.resize(std::size_t(spec.width) * spec.height);
    for (int y = 0; y < spec.height; ++y) {
        // File row 0 is the top of the image (v = 1); texel row 0 is the bottom (v = 0).
        const int t = spec.height - 1 - y;
        for (int x = 0; x < spec.width; ++x) {
            const float* p = &pixels[(std::size_t(y) * spec.width + x) * channels];
            glm::vec3 c = channels >= 3 ? glm::vec3(p[0], p[1], p[2]) : glm::vec3(p[0]);
            if (srgb) c = {srgbToLinear(c.r), srgbToLinear(c.g), srgbToLinear(c.b)};
            if (!std::isfinite(c.r) || !std::isfinite(c.g) || !std::isfinite(c.b))
                throw Error(name, "texture has a non-finite texel");
            texture.texels[std::size_t(t) * spec.width + x] = c;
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
