// The one place GL's bottom-up read-back order meets the Image's top-down rows.

#include <cstddef>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "raster/detail/row_order.h"

namespace stencilref::raster::detail {
namespace {

TEST(RowOrder, VisitsTheTopRowFirstWithTheIndexOfGlsTopRow) {
    // A 3 x 2 image: GL stores the bottom row (y = 1) at indices 0..2, the top row at 3..5.
    std::vector<std::tuple<int, int, std::size_t>> visits;
    forEachPixelFlipped(3, 2, [&](int x, int y, std::size_t i) { visits.emplace_back(x, y, i); });
    const std::vector<std::tuple<int, int, std::size_t>> expected = {
        {0, 0, 3}, {1, 0, 4}, {2, 0, 5}, {0, 1, 0}, {1, 1, 1}, {2, 1, 2}};
    EXPECT_EQ(visits, expected);
}

TEST(RowOrder, FlippingTwiceGivesTheRowsBack) {
    // Rows of a 2 x 3 image in GL order; flipped into a top-down copy and back.
    const std::vector<int> gl = {10, 11, 20, 21, 30, 31};
    std::vector<int> topDown(gl.size()), again(gl.size());
    forEachPixelFlipped(2, 3, [&](int x, int y, std::size_t i) {
        topDown[std::size_t(y) * 2 + std::size_t(x)] = gl[i];
    });
    EXPECT_EQ(topDown, (std::vector<int>{30, 31, 20, 21, 10, 11}));
    forEachPixelFlipped(2, 3, [&](int x, int y, std::size_t i) {
        again[i] = topDown[std::size_t(y) * 2 + std::size_t(x)];
    });
    EXPECT_EQ(again, gl);
}

TEST(RowOrder, AnEmptyImageVisitsNothing) {
    int visits = 0;
    forEachPixelFlipped(0, 4, [&](int, int, std::size_t) { ++visits; });
    forEachPixelFlipped(4, 0, [&](int, int, std::size_t) { ++visits; });
    EXPECT_EQ(visits, 0);
}

}  // namespace
}  // namespace stencilref::raster::detail
