// RenderState reaches GL here, and only here (depth and stencil through applyDepthStencilState).

#include "raster/detail/render_state.h"

#include "raster/detail/gl.h"

namespace stencilref::raster::detail {

void applyRenderState(const RenderState& s) {
    applyDepthStencilState(s.depthStencil);
    if (s.cull == Cull::None) {
        glDisable(GL_CULL_FACE);
    } else {
        glEnable(GL_CULL_FACE);
        glCullFace(GL_BACK);
        glFrontFace(s.cull == Cull::BackCwFront ? GL_CW : GL_CCW);
    }
    for (int i = 0; i <= aov::kSharedAovCount; ++i) {
        const GLboolean on = (s.writeMask >> i) & 1u ? GL_TRUE : GL_FALSE;
        // Colour: A stays 1 (never written by a blended draw).
        glColorMaski(GLuint(i), on, on, on, i == 0 && s.blend != Blend::None ? GL_FALSE : on);
        glDisablei(GL_BLEND, GLuint(i));
    }
    switch (s.blend) {
        case Blend::None:
            break;
        case Blend::ShadowDarken:  // black at alpha: dst * (1 - alpha)
            glEnablei(GL_BLEND, 0);
            glBlendEquation(GL_FUNC_ADD);
            glBlendFunc(GL_ZERO, GL_ONE_MINUS_SRC_ALPHA);
            break;
        case Blend::AddLayers:
            glEnablei(GL_BLEND, GLuint(attachmentOf(aov::Aov::ShadowLayers)));
            glBlendEquation(GL_FUNC_ADD);
            glBlendFunc(GL_ONE, GL_ONE);
            break;
        case Blend::MirrorTerm:
            glEnablei(GL_BLEND, 0);
            glBlendEquation(GL_FUNC_ADD);
            glBlendColor(0.0f, 0.0f, 0.0f, 1.0f - s.reflectance);
            glBlendFunc(GL_CONSTANT_ALPHA, GL_ONE_MINUS_CONSTANT_ALPHA);
            break;
    }
    if (s.clipMirror)
        glEnable(GL_CLIP_DISTANCE0);
    else
        glDisable(GL_CLIP_DISTANCE0);
    if (s.clipCaster)
        glEnable(GL_CLIP_DISTANCE1);
    else
        glDisable(GL_CLIP_DISTANCE1);
    if (s.polygonOffset) {
        // Pull the flattened polygons towards the eye: deterministic, in every variant.
        glEnable(GL_POLYGON_OFFSET_FILL);
        glPolygonOffset(-1.0f, -4.0f);
    } else {
        glDisable(GL_POLYGON_OFFSET_FILL);
    }
    glDepthRange(s.farDepth ? 1.0 : 0.0, 1.0);
}

}  // namespace stencilref::raster::detail
