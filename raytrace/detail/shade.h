#pragma once
/// Private to raytrace/: the renderer's shading of a stream's hits with the one shading formula
/// of scenes/shading.h, instantiated for float (textured hits, one by one) and for
/// OpenImageIO's simd::vfloat4 (the others, four at a time on SSE lanes). Both instantiations
/// run the same IEEE single-precision operations in the same order, so every lane rounds
/// exactly as the float code (raytrace builds with -ffp-contract=off: no FMA may fuse them).

#include <vector>

#include <OpenImageIO/simd.h>

#include "raytrace/detail/tile_loop.h"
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

/// The shading of one scene's hits.
class HitShader {
public:
    explicit HitShader(const TracerState& state);

    /// Sets lit[i] = the lit colour (no shadow) of each hit i of rayhits[0, n) along paths[i]:
    /// untextured hits four at a time, textured ones one by one. A hit on a perfect mirror
    /// (reflectance 1) with reflections left (depth < maxDepth) is not shaded: only its
    /// reflection shows (the colours are finite and non-negative, so 0 · lit is +0).
    void shadeHits(const RTCRayHit* rayhits, const Path* paths, int n, int maxDepth,
                   float (*lit)[4]) const;

private:
    /// What shadeHits reads of an object, by geometry id.
    struct ShadeObject {
        bool simd;           ///< untextured: shaded four at a time
        bool perfectMirror;  ///< a mirror of reflectance 1
        const glm::uvec3* triangles;
        const glm::vec3* normals;
        std::size_t normalCount;
        float albedo[4];  ///< r, g, b, 0: one 16-byte load
    };

    /// The lit colour of hit `rh` along `path`, one hit (textured objects).
    glm::vec3 shadeOne(const RTCRayHit& rh, const Path& path) const;

    const TracerState& m_state;
    const scenes::Scene& m_scene;
    std::vector<ShadeObject> m_objects;
};

}  // namespace stencilref::raytrace::detail
