#pragma once
/// Private to raytrace/: what the renderer's shading needs beyond scenes/shading.h, the one
/// shading formula: its operations on OpenImageIO's simd::vfloat4 (four hits on SSE lanes) and
/// the hit point. Both instantiations, float and vfloat4, run the same IEEE single-precision
/// operations in the same order, so every lane rounds exactly as the float code (raytrace
/// builds with -ffp-contract=off: no FMA may fuse them).

#include <OpenImageIO/simd.h>

#include "scenes/shading.h"

namespace stencilref::scenes {

/// The shading formula's operations on four SSE lanes: sqrtps and maxps(x, 0), which give each
/// lane the bits of std::sqrt and std::max(0, x) (NaN and -0 give +0 alike).
template <>
struct FloatOps<OIIO::simd::vfloat4> {
    static OIIO::simd::vfloat4 squareRoot(const OIIO::simd::vfloat4& x) {
        return OIIO::simd::sqrt(x);
    }
    static OIIO::simd::vfloat4 clampToPositive(const OIIO::simd::vfloat4& x) {
        return OIIO::simd::max(x, OIIO::simd::vfloat4::Zero());
    }
};

}  // namespace stencilref::scenes

namespace stencilref::raytrace::detail {

/// org + t · dir, as the tile loop computes a hit point (glm's order, per component).
template <class F>
scenes::Vec3Of<F> pointOnRay(const scenes::Vec3Of<F>& org, const scenes::Vec3Of<F>& dir, F t) {
    return {org.x + t * dir.x, org.y + t * dir.y, org.z + t * dir.z};
}

}  // namespace stencilref::raytrace::detail
