#pragma once
// Private to compare/: the advisory perceptual metric (compare/perceptual.cpp).

#include "compare/compare.h"
#include "core/image.h"

namespace stencilref::compare::detail {

/// Yee's metric through OpenImageIO (compare/perceptual.cpp).
PerceptualResult measurePerceptual(const Image& reference, const Image& test, int threads);

}  // namespace stencilref::compare::detail
