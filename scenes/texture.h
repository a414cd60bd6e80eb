#pragma once
/// Textures and the one written-out copy of GL's sampling rules, which the ray tracer follows
/// and the rasterizer gets from GL with the same settings (no mipmaps).
///   uv (0, 0) is the bottom-left of the image (OBJ/GL convention), so image row 0 is v = 1.
///   Texel centres are at (i + 0.5) / N. Nearest: i = floor(u N). Bilinear: i0 = floor(u N - 0.5),
///   weight frac(u N - 0.5) towards i0 + 1. Wrap applies to texel indices: repeat = i mod N,
///   clamp = clamp(i, 0, N - 1) (GL_CLAMP_TO_EDGE).

#include <filesystem>
#include <vector>

#include <glm/glm.hpp>

namespace stencilref::scenes {

enum class Filter { Nearest, Bilinear };
enum class Wrap { Repeat, Clamp };

/// A linear-RGB float texture. texels[t * width + s]: row t = 0 is the BOTTOM row of the image
/// (v = 0 side), the order glTexImage2D expects; PNG files are sRGB and decoded to linear here.
struct Texture {
    std::filesystem::path path;
    int width = 0;
    int height = 0;
    std::vector<glm::vec3> texels;

    const glm::vec3& texel(int s, int t) const { return texels[std::size_t(t) * width + s]; }
};

/// Loads a texture file (PNG or anything OpenImageIO reads; 8-bit files are sRGB).
/// Throws stencilref::Error naming the file.
Texture loadTexture(const std::filesystem::path& path);

/// Samples `texture` at uv following the rules above.
glm::vec3 sampleTexture(const Texture& texture, Filter filter, Wrap wrap, glm::vec2 uv);

}  // namespace stencilref::scenes
