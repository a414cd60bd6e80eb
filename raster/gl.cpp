// RAII owners for OSMesa and GL objects; every failure becomes a stencilref::Error with our text.

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <regex>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "core/error.h"
#include "raster/detail/gl.h"
#include "scenes/limits.h"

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

std::string takeGlErrors() {
    std::string errors;
    for (int i = 0; i < 16; ++i) {
        const GLenum e = glGetError();
        if (e == GL_NO_ERROR) break;
        if (!errors.empty()) errors += ", ";
        errors += fmt::format("{} (0x{:04x})", glErrorName(e), unsigned(e));
    }
    return errors;
}

void checkGlError(const std::string& where) {
    const std::string errors = takeGlErrors();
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

namespace {

/// The bytes of one pixel of each Framebuffer attachment: RGBA32F, R32F, DEPTH24_STENCIL8.
constexpr std::uint64_t kColourBytes = 16, kChannelBytes = 4, kDepthStencilBytes = 4;

std::uint64_t pixels(int width, int height) {
    return std::uint64_t(std::max(width, 0)) * std::uint64_t(std::max(height, 0));
}

}  // namespace

std::string describeFramebuffer(int width, int height, int extraChannels) {
    const std::uint64_t bytes =
        pixels(width, height) *
        (kColourBytes + kChannelBytes * std::uint64_t(std::max(extraChannels, 0)) +
         kDepthStencilBytes);
    const std::string channels =
        extraChannels > 0 ? fmt::format(" + {} x R32F", extraChannels) : std::string();
    return fmt::format("the {} x {} framebuffer (RGBA32F{} + DEPTH24_STENCIL8, {})", width, height,
                       channels, scenes::formatBytes(bytes));
}

std::string describeAttachment(int width, int height, int extraChannels, int index) {
    const std::uint64_t n = pixels(width, height);
    if (index == 0)
        return fmt::format("colour attachment 0 (RGBA32F, {})",
                           scenes::formatBytes(n * kColourBytes));
    if (index <= extraChannels)
        return fmt::format("colour attachment {} (R32F, {})", index,
                           scenes::formatBytes(n * kChannelBytes));
    return fmt::format("the depth-stencil attachment (DEPTH24_STENCIL8, {})",
                       scenes::formatBytes(n * kDepthStencilBytes));
}

std::string framebufferAllocationMessage(int width, int height, int extraChannels, int index,
                                         const std::string& glErrors) {
    return fmt::format("{} allocating {} of {}", glErrors,
                       describeAttachment(width, height, extraChannels, index),
                       describeFramebuffer(width, height, extraChannels));
}

std::string framebufferIncompleteMessage(int width, int height, int extraChannels, int index,
                                         const std::string& status) {
    const std::string framebuffer = describeFramebuffer(width, height, extraChannels);
    if (index < 0) return fmt::format("{} is incomplete: {}", framebuffer, status);
    return fmt::format("{} is incomplete: {}, {} was not allocated at {} x {}", framebuffer, status,
                       describeAttachment(width, height, extraChannels, index), width, height);
}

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
    // Each renderbuffer's storage is checked as it is allocated, so that an out-of-memory error
    // names the attachment that did not fit.
    const auto allocate = [&](int index, GLuint renderbuffer, GLenum format, GLenum attachment) {
        glBindRenderbuffer(GL_RENDERBUFFER, renderbuffer);
        glRenderbufferStorage(GL_RENDERBUFFER, format, width, height);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, renderbuffer);
        const std::string errors = takeGlErrors();
        if (errors.empty()) return;
        release();
        throw Error("raster",
                    framebufferAllocationMessage(width, height, extraChannels, index, errors));
    };
    glGenFramebuffers(1, &m_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, m_fbo);
    glGenRenderbuffers(1, &m_colour);
    m_extra.resize(std::size_t(extraChannels));
    if (extraChannels > 0) glGenRenderbuffers(extraChannels, m_extra.data());
    glGenRenderbuffers(1, &m_depthStencil);
    allocate(0, m_colour, GL_RGBA32F, GL_COLOR_ATTACHMENT0);
    for (int i = 0; i < extraChannels; ++i)
        allocate(1 + i, m_extra[std::size_t(i)], GL_R32F, GLenum(GL_COLOR_ATTACHMENT1 + i));
    allocate(1 + extraChannels, m_depthStencil, GL_DEPTH24_STENCIL8, GL_DEPTH_STENCIL_ATTACHMENT);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        const int index = findMissizedAttachment();
        release();
        throw Error("raster", framebufferIncompleteMessage(width, height, extraChannels, index,
                                                           framebufferStatusName(status)));
    }
    bind();
}

int Framebuffer::findMissizedAttachment() {
    std::vector<GLuint> renderbuffers{m_colour};
    renderbuffers.insert(renderbuffers.end(), m_extra.begin(), m_extra.end());
    renderbuffers.push_back(m_depthStencil);
    for (std::size_t i = 0; i < renderbuffers.size(); ++i) {
        GLint w = 0, h = 0;
        glBindRenderbuffer(GL_RENDERBUFFER, renderbuffers[i]);
        glGetRenderbufferParameteriv(GL_RENDERBUFFER, GL_RENDERBUFFER_WIDTH, &w);
        glGetRenderbufferParameteriv(GL_RENDERBUFFER, GL_RENDERBUFFER_HEIGHT, &h);
        if (w != m_width || h != m_height) return int(i);
    }
    return -1;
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
