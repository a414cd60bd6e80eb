#pragma once
/// GL reads pixels back bottom row first; an Image's row 0 is the top. This is the one place the
/// two orders meet.

#include <cstddef>

namespace stencilref::raster::detail {

/// Calls `visit(x, y, i)` for every pixel (x, y) of a width x height image, row 0 at the top,
/// with i = (height - 1 - y) * width + x the same pixel's index in GL's read-back order. Rows go
/// top to bottom, pixels left to right.
template <class Visit>
void forEachPixelFlipped(int width, int height, Visit&& visit) {
    for (int y = 0; y < height; ++y) {
        const std::size_t row = std::size_t(height - 1 - y) * std::size_t(width);
        for (int x = 0; x < width; ++x) visit(x, y, row + std::size_t(x));
    }
}

}  // namespace stencilref::raster::detail
