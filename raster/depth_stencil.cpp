// The one place the lecture's DepthStencilState reaches GL.

#include "raster/detail/depth_stencil.h"

#include "raster/detail/gl.h"

namespace stencilref::raster {

const char* compareFunctionName(CompareFunction f) {
    switch (f) {
        case CompareFunction::Always:
            return "Always";
        case CompareFunction::Never:
            return "Never";
        case CompareFunction::Equal:
            return "Equal";
        case CompareFunction::NotEqual:
            return "NotEqual";
        case CompareFunction::Less:
            return "Less";
        case CompareFunction::LessEqual:
            return "LessEqual";
        case CompareFunction::Greater:
            return "Greater";
        case CompareFunction::GreaterEqual:
            return "GreaterEqual";
    }
    return "?";
}

const char* stencilOperationName(StencilOperation op) {
    switch (op) {
        case StencilOperation::Keep:
            return "Keep";
        case StencilOperation::Zero:
            return "Zero";
        case StencilOperation::Replace:
            return "Replace";
        case StencilOperation::Increment:
            return "Increment";
        case StencilOperation::IncrementSaturation:
            return "IncrementSaturation";
        case StencilOperation::Decrement:
            return "Decrement";
        case StencilOperation::DecrementSaturation:
            return "DecrementSaturation";
        case StencilOperation::Invert:
            return "Invert";
    }
    return "?";
}

namespace detail {
namespace {

GLenum toGl(CompareFunction f) {
    switch (f) {
        case CompareFunction::Always:
            return GL_ALWAYS;
        case CompareFunction::Never:
            return GL_NEVER;
        case CompareFunction::Equal:
            return GL_EQUAL;
        case CompareFunction::NotEqual:
            return GL_NOTEQUAL;
        case CompareFunction::Less:
            return GL_LESS;
        case CompareFunction::LessEqual:
            return GL_LEQUAL;
        case CompareFunction::Greater:
            return GL_GREATER;
        case CompareFunction::GreaterEqual:
            return GL_GEQUAL;
    }
    return GL_ALWAYS;
}

GLenum toGl(StencilOperation op) {
    switch (op) {
        case StencilOperation::Keep:
            return GL_KEEP;
        case StencilOperation::Zero:
            return GL_ZERO;
        case StencilOperation::Replace:
            return GL_REPLACE;
        case StencilOperation::Increment:
            return GL_INCR_WRAP;  // XNA's Increment wraps
        case StencilOperation::IncrementSaturation:
            return GL_INCR;
        case StencilOperation::Decrement:
            return GL_DECR_WRAP;
        case StencilOperation::DecrementSaturation:
            return GL_DECR;
        case StencilOperation::Invert:
            return GL_INVERT;
    }
    return GL_KEEP;
}

}  // namespace

void applyDepthStencilState(const DepthStencilState& s) {
    // GL skips the depth test AND depth writes when GL_DEPTH_TEST is off; a pass that only wants
    // to write depth keeps the test on with ALWAYS instead.
    if (s.DepthBufferEnable)
        glEnable(GL_DEPTH_TEST);
    else
        glDisable(GL_DEPTH_TEST);
    glDepthFunc(toGl(s.DepthBufferFunction));
    glDepthMask(s.DepthBufferWriteEnable ? GL_TRUE : GL_FALSE);

    if (s.StencilEnable)
        glEnable(GL_STENCIL_TEST);
    else
        glDisable(GL_STENCIL_TEST);
    // GL's glStencilFunc(func, ref, mask) passes when (ref & mask) func (value & mask): the
    // lecture's order, reference on the left.
    glStencilFunc(toGl(s.StencilFunction), s.ReferenceStencil, s.StencilMask);
    glStencilOp(toGl(s.StencilFail), toGl(s.StencilDepthBufferFail), toGl(s.StencilPass));
    glStencilMask(s.StencilWriteMask);
}

void clearTargets(const ClearValues& values, const int* scissor) {
    GLint drawBuffers = 1;
    glGetIntegerv(GL_MAX_DRAW_BUFFERS, &drawBuffers);
    for (GLint i = 0; i < drawBuffers; ++i)
        glColorMaski(GLuint(i), GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDepthMask(GL_TRUE);
    glStencilMask(0xFF);
    if (scissor) {
        glEnable(GL_SCISSOR_TEST);
        glScissor(scissor[0], scissor[1], scissor[2], scissor[3]);
    } else {
        glDisable(GL_SCISSOR_TEST);
    }
    glClearBufferfv(GL_COLOR, 0, values.colour);
    for (std::size_t i = 0; i < values.channels.size(); ++i) {
        const float v[4] = {values.channels[i], 0.0f, 0.0f, 0.0f};
        glClearBufferfv(GL_COLOR, GLint(i + 1), v);
    }
    glClearBufferfi(GL_DEPTH_STENCIL, 0, values.depth, values.stencil);
    glDisable(GL_SCISSOR_TEST);
}

}  // namespace detail
}  // namespace stencilref::raster
