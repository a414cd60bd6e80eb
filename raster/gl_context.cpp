// RAII owners for OSMesa and GL objects; every failure becomes a stencilref::Error with our text.

#include <cstdlib>
#include <regex>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "core/error.h"
#include "raster/detail/gl.h"

namespace stencilref::raster::detail {
namespace {

const char* glErrorName(GLenum e) {
    switch (e) {
        case GL_INVALID_ENUM:
            return "GL_INVALID_ENUM";
        case GL_INVALID_VALUE:
            return "GL_INVALID_VALUE";
        case GL_INVALID_OPERATION:
            return "GL_INVALID_OPERATION";
        case GL_INVALID_FRAMEBUFFER_OPERATION:
            return "GL_INVALID_FRAMEBUFFER_OPERATION";
        case GL_OUT_OF_MEMORY:
            return "GL_OUT_OF_MEMORY";
        default:
            return "unknown GL error";
    }
}

std::string glString(GLenum name) {
    const GLubyte* s = glGetString(name);
    return s ? reinterpret_cast<const char*>(s) : "";
}

const char* framebufferStatusName(GLenum status) {
    switch (status) {
        case GL_FRAMEBUFFER_UNDEFINED:
            return "GL_FRAMEBUFFER_UNDEFINED";
        case GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT:
            return "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT";
        case GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT:
            return "GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT";
        case GL_FRAMEBUFFER_UNSUPPORTED:
            return "GL_FRAMEBUFFER_UNSUPPORTED";
        case GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE:
            return "GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE";
        default:
            return "an unknown framebuffer status";
    }
}

}  // namespace

void checkGlError(const std::string& where) {
    std::string errors;
    for (int i = 0; i < 16; ++i) {
        const GLenum e = glGetError();
        if (e == GL_NO_ERROR) break;
        if (!errors.empty()) errors += ", ";
        errors += fmt::format("{} (0x{:04x})", glErrorName(e), unsigned(e));
    }
    if (!errors.empty())
        throw Error("raster", fmt::format("OpenGL error after {}: {}", where, errors));
}

GlInfo parseGlInfo(const std::string& renderer, const std::string& version) {
    GlInfo info;
    info.renderer = renderer;
    info.version = version;
    std::smatch m;
    static const std::regex mesa(R"(Mesa ([0-9]+(\.[0-9]+)*(-[A-Za-z0-9]+)?))");
    if (std::regex_search(version, m, mesa)) info.mesaVersion = m[1];
    static const std::regex llvm(R"(LLVM ([0-9]+(\.[0-9]+)*))");
    if (std::regex_search(renderer, m, llvm)) info.llvmVersion = m[1];
    return info;
}

GlContext::GlContext(int threads) {
    // Mesa 22.3's OSMesa dereferences a null screen (a segfault) when GALLIUM_DRIVER names a
    // driver it lacks, so the variable is checked here first.
    if (const char* driver = std::getenv("GALLIUM_DRIVER"); driver && *driver) {
        const std::string name = driver;
        if (name != "llvmpipe" && name != "softpipe")
            throw Error("raster", fmt::format("GALLIUM_DRIVER={}: OSMesa offers only llvmpipe "
                                              "and softpipe (unset it for llvmpipe)",
                                              name));
    }
    if (threads > 0) setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 1);
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           0,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    m_context = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!m_context) {
        const char* driver = std::getenv("GALLIUM_DRIVER");
        throw Error("raster", fmt::format("could not create an OpenGL 3.3 core context with OSMesa "
                                          "(GALLIUM_DRIVER={}); is libosmesa6 installed and the "
                                          "driver one of llvmpipe, softpipe?",
                                          driver ? driver : "unset"));
    }
    // The window buffer is never drawn into (we render into framebuffer objects), but OSMesa
    // needs one to make the context current.
    constexpr int kDummySize = 4;
    m_dummyBuffer.assign(std::size_t(kDummySize) * kDummySize * 4, 0);
    makeCurrent();
    m_info = parseGlInfo(glString(GL_RENDERER), glString(GL_VERSION));
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    if (major * 10 + minor < 33) {
        OSMesaDestroyContext(m_context);
        m_context = nullptr;
        throw Error("raster", fmt::format("OSMesa gave OpenGL {}.{} ({}), 3.3 core is needed",
                                          major, minor, m_info.renderer));
    }
    glGenVertexArrays(1, &m_vao);
    glBindVertexArray(m_vao);
    checkGlError("creating the context");
}

GlContext::~GlContext() {
    if (!m_context) return;
    makeCurrent();
    glDeleteVertexArrays(1, &m_vao);
    OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
    OSMesaDestroyContext(m_context);
}

void GlContext::makeCurrent() {
    constexpr int kDummySize = 4;
    if (!OSMesaMakeCurrent(m_context, m_dummyBuffer.data(), GL_UNSIGNED_BYTE, kDummySize,
                           kDummySize))
        throw Error("raster", "OSMesaMakeCurrent failed");
}

namespace {

unsigned compileShader(GLenum type, const char* source, const std::string& name) {
    const GLuint shader = glCreateShader(type);
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        GLint length = 0;
        glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
        std::string log(std::size_t(std::max(length, 1)), '\0');
        glGetShaderInfoLog(shader, length, nullptr, log.data());
        glDeleteShader(shader);
        throw Error("raster",
                    fmt::format("the {} {} shader does not compile: {}", name,
                                type == GL_VERTEX_SHADER ? "vertex" : "fragment", log.c_str()));
    }
    return shader;
}

}  // namespace

Program::Program(const char* vertexSource, const char* fragmentSource, const std::string& name) {
    const GLuint vs = compileShader(GL_VERTEX_SHADER, vertexSource, name);
    GLuint fs = 0;
    try {
        fs = compileShader(GL_FRAGMENT_SHADER, fragmentSource, name);
    } catch (...) {
        glDeleteShader(vs);
        throw;
    }
    m_id = glCreateProgram();
    glAttachShader(m_id, vs);
    glAttachShader(m_id, fs);
    glLinkProgram(m_id);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(m_id, GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint length = 0;
        glGetProgramiv(m_id, GL_INFO_LOG_LENGTH, &length);
        std::string log(std::size_t(std::max(length, 1)), '\0');
        glGetProgramInfoLog(m_id, length, nullptr, log.data());
        glDeleteProgram(m_id);
        throw Error("raster", fmt::format("the {} program does not link: {}", name, log.c_str()));
    }
    checkGlError("building the " + name + " program");
}

Program::~Program() { glDeleteProgram(m_id); }

int Program::uniform(const char* name) const { return glGetUniformLocation(m_id, name); }

Framebuffer::Framebuffer(int width, int height, int extraChannels)
    : m_width(width), m_height(height) {
    GLint maxSize = 0, maxAttachments = 0, maxDrawBuffers = 0;
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &maxSize);
    glGetIntegerv(GL_MAX_COLOR_ATTACHMENTS, &maxAttachments);
    glGetIntegerv(GL_MAX_DRAW_BUFFERS, &maxDrawBuffers);
    if (width < 1 || height < 1 || width > maxSize || height > maxSize)
        throw Error("raster", fmt::format("an image of {} x {} pixels does not fit this GL "
                                          "(renderbuffers up to {} x {})",
                                          width, height, maxSize, maxSize));
    if (1 + extraChannels > std::min(maxAttachments, maxDrawBuffers))
        throw Error("raster",
                    fmt::format("{} colour attachments are needed, this GL has {}",
                                1 + extraChannels, std::min(maxAttachments, maxDrawBuffers)));
    glGenFramebuffers(1, &m_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, m_fbo);
    glGenRenderbuffers(1, &m_colour);
    glBindRenderbuffer(GL_RENDERBUFFER, m_colour);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA32F, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m_colour);
    m_extra.resize(std::size_t(extraChannels));
    if (extraChannels > 0) glGenRenderbuffers(extraChannels, m_extra.data());
    for (int i = 0; i < extraChannels; ++i) {
        glBindRenderbuffer(GL_RENDERBUFFER, m_extra[std::size_t(i)]);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_R32F, width, height);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GLenum(GL_COLOR_ATTACHMENT1 + i), GL_RENDERBUFFER,
                                  m_extra[std::size_t(i)]);
    }
    glGenRenderbuffers(1, &m_depthStencil);
    glBindRenderbuffer(GL_RENDERBUFFER, m_depthStencil);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                              m_depthStencil);
    try {
        checkGlError(fmt::format("allocating a {} x {} framebuffer", width, height));
    } catch (...) {
        release();
        throw;
    }
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        release();
        throw Error("raster", fmt::format("the RGBA32F + {} x R32F + DEPTH24_STENCIL8 framebuffer "
                                          "is incomplete: {}",
                                          extraChannels, framebufferStatusName(status)));
    }
    bind();
}

Framebuffer::~Framebuffer() { release(); }

void Framebuffer::release() {
    if (!m_fbo) return;
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteRenderbuffers(1, &m_depthStencil);
    if (!m_extra.empty()) glDeleteRenderbuffers(GLsizei(m_extra.size()), m_extra.data());
    glDeleteRenderbuffers(1, &m_colour);
    glDeleteFramebuffers(1, &m_fbo);
    m_fbo = 0;
}

void Framebuffer::bind() {
    glBindFramebuffer(GL_FRAMEBUFFER, m_fbo);
    std::vector<GLenum> buffers;
    for (int i = 0; i < attachmentCount(); ++i) buffers.push_back(GLenum(GL_COLOR_ATTACHMENT0 + i));
    glDrawBuffers(GLsizei(buffers.size()), buffers.data());
    glViewport(0, 0, m_width, m_height);
}

std::vector<float> Framebuffer::readColour() {
    std::vector<float> data(std::size_t(m_width) * m_height * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, m_width, m_height, GL_RGBA, GL_FLOAT, data.data());
    checkGlError("reading back the colour");
    return data;
}

std::vector<float> Framebuffer::readChannel(int index) {
    std::vector<float> data(std::size_t(m_width) * m_height);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GLenum(GL_COLOR_ATTACHMENT0 + index));
    glReadPixels(0, 0, m_width, m_height, GL_RED, GL_FLOAT, data.data());
    checkGlError(fmt::format("reading back colour attachment {}", index));
    return data;
}

std::vector<std::uint8_t> Framebuffer::readStencil() {
    std::vector<std::uint8_t> data(std::size_t(m_width) * m_height);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, m_width, m_height, GL_STENCIL_INDEX, GL_UNSIGNED_BYTE, data.data());
    checkGlError("reading back the stencil");
    return data;
}

}  // namespace stencilref::raster::detail
