#pragma once
// Private to compare/: what compare/compare.cpp gives the other passes besides the
// public API: the row-parallel loop every pass uses, the reference's AOV planes and virtual
// images, and which classes fail the verdict without a budget.

#include <functional>
#include <vector>

#include "compare/compare.h"
#include "compare/detail/pixels.h"
#include "core/image.h"

namespace stencilref::compare::detail {

/// Whether `cls` fails the verdict without a budget of its own (docs/compare.md, the verdict).
bool hasNoBudget(ArtifactClass cls);

/// Runs `body(y)` for every row y in [0, height) on up to `threads` workers (0 = all cores).
/// Rows are independent, so results combined afterwards in row order do not depend on the
/// thread count.
void forEachRow(int height, int threads, const std::function<void(int)>& body);

/// Reference AOV planes the diagnosis reads (null where the image lacks the channel).
struct AovPlanes {
    const float* mirror = nullptr;
    const float* bounces = nullptr;
    const float* objectId = nullptr;
    const float* receiver = nullptr;
    const float* shadow = nullptr;
    const float* shadowLayers = nullptr;
    const float* z = nullptr;
    const float* stencil = nullptr;
};

/// The AOV planes `image` has.
AovPlanes aovPlanes(const Image& image);

/// The mirror object ids of the `virtual<id>.R/G/B` channels of `image`, ascending, each with
/// all three planes.
struct VirtualImage {
    int mirrorId = 0;
    ColourPlanes planes;
};
std::vector<VirtualImage> virtualImages(const Image& image);

}  // namespace stencilref::compare::detail
