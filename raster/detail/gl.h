#pragma once
/// The small RAII owners around OSMesa and GL used by the rasterizer (and its tests).
///
/// GL entry points: libOSMesa.so exports every GL function of the core profile directly, so we
/// compile against the prototypes of <GL/glext.h> (GL_GLEXT_PROTOTYPES). Nothing links
/// libOSMesa: raster/gl_forwarders.cpp defines each function called, forwarding to the
/// library's own, which is loaded on the first call (raster/detail/osmesa_library.h). The context
/// is OpenGL 3.3 core (the most softpipe offers) and renders into our own framebuffer objects,
/// never OSMesa's 8-bit buffer.

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <cstdint>
#include <string>
#include <vector>

#include "raster/raster.h"

namespace stencilref::raster::detail {

/// Every pending GL error by name and code ("GL_OUT_OF_MEMORY (0x0505)", joined by ", "), which
/// clears them; empty when there is none.
std::string takeGlErrors();

/// Throws stencilref::Error naming `where` and every pending GL error (GL_INVALID_ENUM, ...).
void checkGlError(const std::string& where);

/// An OpenGL 3.3 core OSMesa context, current on the creating thread while it lives.
class GlContext {
public:
    /// Sets LP_NUM_THREADS when threads > 0 (Mesa reads it once per process, at the first
    /// context), creates the context and makes it current. Throws stencilref::Error.
    explicit GlContext(int threads = 0);
    ~GlContext();
    GlContext(const GlContext&) = delete;
    GlContext& operator=(const GlContext&) = delete;

    /// Makes this context current on the calling thread again.
    void makeCurrent();
    const GlInfo& info() const { return m_info; }

private:
    OSMesaContext m_context = nullptr;
    std::vector<std::uint8_t> m_dummyBuffer;  ///< OSMesa needs a buffer to make a context current
    GlInfo m_info;
    unsigned m_vao = 0;  ///< core profile: a vertex array object must be bound to draw
};

/// Parses "Mesa 22.3.6" out of GL_VERSION and "LLVM 15.0.6" out of GL_RENDERER.
GlInfo parseGlInfo(const std::string& renderer, const std::string& version);

/// A linked GLSL program. Throws stencilref::Error with the compiler's log.
class Program {
public:
    Program(const char* vertexSource, const char* fragmentSource, const std::string& name);
    ~Program();
    Program(const Program&) = delete;
    Program& operator=(const Program&) = delete;

    unsigned id() const { return m_id; }
    /// The uniform's location (-1 when the compiler removed it).
    int uniform(const char* name) const;

private:
    unsigned m_id = 0;
};

/// "the 640 x 480 framebuffer (RGBA32F + 7 x R32F + DEPTH24_STENCIL8, 22.3 MiB)": a
/// Framebuffer's size, attachments and memory, for messages.
std::string describeFramebuffer(int width, int height, int extraChannels);
/// "colour attachment 3 (R32F, 1.2 MiB)", "the depth-stencil attachment (DEPTH24_STENCIL8, 1.2
/// MiB)": attachment `index` of a Framebuffer (0 the RGBA32F colour, 1..extraChannels the R32F
/// ones, extraChannels + 1 the depth-stencil renderbuffer), for messages.
std::string describeAttachment(int width, int height, int extraChannels, int index);
/// The message of GL errors `glErrors` (takeGlErrors) while allocating attachment `index` of a
/// Framebuffer: the errors, the attachment and the framebuffer with their sizes.
std::string framebufferAllocationMessage(int width, int height, int extraChannels, int index,
                                         const std::string& glErrors);
/// The message of a Framebuffer that GL finds incomplete with `status`
/// ("GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT"): the framebuffer with its size, and attachment
/// `index` when one is known to be at fault (-1: none is).
std::string framebufferIncompleteMessage(int width, int height, int extraChannels, int index,
                                         const std::string& status);

/// A framebuffer object: one RGBA32F colour attachment (index 0), `extraChannels` R32F
/// attachments (1..n) and a DEPTH24_STENCIL8 renderbuffer. Throws stencilref::Error when
/// larger than GL allows, when GL cannot allocate an attachment, or when incomplete; the
/// message names the framebuffer's size and the attachment.
class Framebuffer {
public:
    Framebuffer(int width, int height, int extraChannels);
    ~Framebuffer();
    Framebuffer(const Framebuffer&) = delete;
    Framebuffer& operator=(const Framebuffer&) = delete;

    int width() const { return m_width; }
    int height() const { return m_height; }
    int attachmentCount() const { return 1 + int(m_extra.size()); }
    /// Binds it for drawing and reading, all attachments as draw buffers, viewport set.
    void bind();
    /// RGBA float of attachment 0, GL's row order (row 0 at the BOTTOM).
    std::vector<float> readColour();
    /// Attachment `index` >= 1 as floats, row 0 at the bottom.
    std::vector<float> readChannel(int index);
    /// The stencil values, row 0 at the bottom.
    std::vector<std::uint8_t> readStencil();

private:
    void release();
    /// The index (describeAttachment's) of the first attachment whose renderbuffer is not
    /// m_width x m_height, or -1.
    int findMissizedAttachment();

    int m_width;
    int m_height;
    unsigned m_fbo = 0;
    unsigned m_colour = 0;
    std::vector<unsigned> m_extra;
    unsigned m_depthStencil = 0;
};

}  // namespace stencilref::raster::detail
