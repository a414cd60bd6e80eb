#pragma once
/// Everything a pass sets besides the shader's uniforms, applied to GL in one call: the lecture's
/// DepthStencilState, culling, blending, which attachments are written, the clip distances, the
/// polygon offset and the depth range.

#include "core/aov.h"
#include "raster/detail/depth_stencil.h"

namespace stencilref::raster::detail {

/// The colour attachment that holds AOV `a` (Mirror..Z; 0 is the colour).
constexpr int attachmentOf(aov::Aov a) { return 1 + int(a); }
/// Bit i of a write mask is colour attachment i.
inline constexpr unsigned kWriteColour = 1u;
/// The write-mask bit of the attachment of AOV `a`.
constexpr unsigned aovBit(aov::Aov a) { return 1u << attachmentOf(a); }
/// Every AOV attachment, Mirror..Z.
inline constexpr unsigned kWriteAllAovs = ((1u << (aov::kSharedAovCount + 1)) - 1u) & ~kWriteColour;

/// Which faces a draw culls. Front faces are counter-clockwise in the scene; the reflection
/// matrix flips the winding, so the reflected pass names clockwise faces the fronts.
enum class Cull { None, BackCcwFront, BackCwFront };

/// How a draw combines with what is drawn already (only the attachment named is blended).
enum class Blend {
    None,
    ShadowDarken,  ///< colour: dst * (1 - alpha), black at alpha
    AddLayers,     ///< shadowLayers: dst + src, one per flattened fragment
    MirrorTerm,    ///< colour: dst * r + src * (1 - r), r the mirror's reflectance
};

/// Everything a draw sets, applied by applyRenderState.
struct RenderState {
    DepthStencilState depthStencil;
    Cull cull = Cull::BackCcwFront;
    Blend blend = Blend::None;
    float reflectance = 1.0f;  ///< MirrorTerm's r
    unsigned writeMask = kWriteColour | kWriteAllAovs;
    bool clipMirror = false;     ///< clip distance 0: the mirror's plane
    bool clipCaster = false;     ///< clip distance 1: the receiver's plane, for casters
    bool polygonOffset = false;  ///< pull flattened shadows towards the eye (no z-fighting)
    bool farDepth = false;       ///< glDepthRange(1, 1): every fragment at the far plane
};

/// Applies `state` to the current GL context. Blending and write masks are set for every
/// attachment, so no state of an earlier pass leaks into the next.
void applyRenderState(const RenderState& state);

}  // namespace stencilref::raster::detail
