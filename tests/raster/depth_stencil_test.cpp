// The lecture's stencil test, checked on GL against a small CPU model:
//   pass = (Ref & Mask) CompFunc (Value & Mask); the op of the outcome updates the value in the
//   bits of the write mask; XNA's Increment/Decrement wrap, the Saturation forms clamp.

#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "raster/detail/depth_stencil.h"
#include "raster/detail/gl.h"

namespace stencilref::raster {
namespace {

bool cpuCompare(CompareFunction f, int ref, int value) {
    switch (f) {
        case CompareFunction::Always:
            return true;
        case CompareFunction::Never:
            return false;
        case CompareFunction::Equal:
            return ref == value;
        case CompareFunction::NotEqual:
            return ref != value;
        case CompareFunction::Less:
            return ref < value;
        case CompareFunction::LessEqual:
            return ref <= value;
        case CompareFunction::Greater:
            return ref > value;
        case CompareFunction::GreaterEqual:
            return ref >= value;
    }
    return false;
}

int cpuOperation(StencilOperation op, int ref, int value) {
    switch (op) {
        case StencilOperation::Keep:
            return value;
        case StencilOperation::Zero:
            return 0;
        case StencilOperation::Replace:
            return ref;
        case StencilOperation::Increment:
            return (value + 1) & 0xFF;
        case StencilOperation::IncrementSaturation:
            return std::min(value + 1, 255);
        case StencilOperation::Decrement:
            return (value + 255) & 0xFF;
        case StencilOperation::DecrementSaturation:
            return std::max(value - 1, 0);
        case StencilOperation::Invert:
            return ~value & 0xFF;
    }
    return value;
}

/// The CPU model of one fragment: the new stencil value and whether the colour was written.
struct Outcome {
    int stencil;
    bool coloured;
};

Outcome cpuModel(const DepthStencilState& s, int value) {
    const bool stencilPass =
        cpuCompare(s.StencilFunction, s.ReferenceStencil & s.StencilMask, value & s.StencilMask);
    const bool depthPass = !s.DepthBufferEnable || s.DepthBufferFunction != CompareFunction::Never;
    StencilOperation op = !stencilPass ? s.StencilFail
                          : depthPass  ? s.StencilPass
                                       : s.StencilDepthBufferFail;
    const int written = cpuOperation(op, s.ReferenceStencil & 0xFF, value);
    const int w = s.StencilWriteMask;
    return {(value & ~w) | (written & w), stencilPass && depthPass};
}

constexpr const char* kQuadVertex = R"(#version 330 core
void main() {   // one triangle covering the viewport
    vec2 p = vec2((gl_VertexID == 1) ? 3.0 : -1.0, (gl_VertexID == 2) ? 3.0 : -1.0);
    gl_Position = vec4(p, 0.5, 1.0);
}
)";
constexpr const char* kWhiteFragment = R"(#version 330 core
layout(location = 0) out vec4 oColor;
void main() { oColor = vec4(1.0); }
)";

TEST(DepthStencilState, MatchesTheCpuModelForEveryFunctionOperationMaskAndReference) {
    detail::GlContext context;
    // One column per preset stencil value: 0 and 255 exercise the wrap-around.
    const std::vector<int> values = {0, 1, 127, 254, 255};
    detail::Framebuffer fb(int(values.size()), 1, 0);
    detail::Program program(kQuadVertex, kWhiteFragment, "quad");
    glUseProgram(program.id());
    const std::vector<int> refs = {0, 1, 254, 255};
    // (StencilMask, StencilWriteMask) pairs.
    const std::vector<std::pair<int, int>> masks = {{0xFF, 0xFF}, {0x0F, 0x3C}};
    int cases = 0;
    for (CompareFunction f : kAllCompareFunctions)
        for (std::size_t o = 0; o < kAllStencilOperations.size(); ++o)
            for (auto [mask, writeMask] : masks)
                for (bool depthFails : {false, true})
                    for (int ref : refs) {
                        DepthStencilState s;
                        s.StencilEnable = true;
                        s.StencilFunction = f;
                        s.ReferenceStencil = ref;
                        s.StencilMask = std::uint8_t(mask);
                        s.StencilWriteMask = std::uint8_t(writeMask);
                        // Every operation in each of the three slots over the loop.
                        s.StencilPass = kAllStencilOperations[o];
                        s.StencilFail = kAllStencilOperations[(o + 3) % 8];
                        s.StencilDepthBufferFail = kAllStencilOperations[(o + 5) % 8];
                        s.DepthBufferEnable = depthFails;
                        s.DepthBufferFunction =
                            depthFails ? CompareFunction::Never : CompareFunction::Always;
                        s.DepthBufferWriteEnable = false;

                        detail::ClearValues clear;
                        clear.colour[3] = 0.0f;
                        for (std::size_t x = 0; x < values.size(); ++x) {
                            clear.stencil = values[x];
                            const int scissor[4] = {int(x), 0, 1, 1};
                            detail::clearTargets(clear, scissor);
                        }
                        detail::applyDepthStencilState(s);
                        glDrawArrays(GL_TRIANGLES, 0, 3);
                        const std::vector<std::uint8_t> stencil = fb.readStencil();
                        const std::vector<float> colour = fb.readColour();
                        for (std::size_t x = 0; x < values.size(); ++x) {
                            const Outcome expected = cpuModel(s, values[x]);
                            const std::string what = fmt::format(
                                "{} ref {} mask {:#x} write {:#x} pass {} fail {} "
                                "zfail {} depth {} on value {}",
                                compareFunctionName(f), ref, mask, writeMask,
                                stencilOperationName(s.StencilPass),
                                stencilOperationName(s.StencilFail),
                                stencilOperationName(s.StencilDepthBufferFail),
                                depthFails ? "fails" : "off", values[x]);
                            ASSERT_EQ(int(stencil[x]), expected.stencil) << what;
                            ASSERT_EQ(colour[x * 4] == 1.0f, expected.coloured) << what;
                            ++cases;
                        }
                    }
    EXPECT_EQ(cases, 8 * 8 * 2 * 2 * 4 * 5);
}

TEST(DepthStencilState, ClearObeysTheWriteMasksSoTheyAreResetFirst) {
    detail::GlContext context;
    detail::Framebuffer fb(2, 2, 0);
    DepthStencilState s;
    s.StencilWriteMask = 0;  // would make glClear write no stencil bits
    s.DepthBufferWriteEnable = false;
    detail::applyDepthStencilState(s);
    detail::ClearValues clear;
    clear.stencil = 0xA5;
    detail::clearTargets(clear);
    for (std::uint8_t v : fb.readStencil()) EXPECT_EQ(v, 0xA5);
}

TEST(GlErrors, AreReportedWithTheirNameAndWhereTheyHappened) {
    detail::GlContext context;
    glEnable(0xDEAD);
    try {
        detail::checkGlError("the test's glEnable");
        FAIL() << "expected an error";
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("GL_INVALID_ENUM"), std::string::npos) << what;
        EXPECT_NE(what.find("the test's glEnable"), std::string::npos) << what;
    }
    EXPECT_NO_THROW(detail::checkGlError("nothing"));
}

TEST(GlErrors, AFramebufferLargerThanGlAllowsIsAClearError) {
    detail::GlContext context;
    try {
        detail::Framebuffer fb(1 << 20, 4, 7);
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("does not fit"), std::string::npos) << e.what();
    }
}

TEST(GlInfo, ParsesMesaAndLlvmVersions) {
    const GlInfo info =
        detail::parseGlInfo("llvmpipe (LLVM 15.0.6, 256 bits)", "4.5 (Core Profile) Mesa 22.3.6");
    EXPECT_EQ(info.mesaVersion, "22.3.6");
    EXPECT_EQ(info.llvmVersion, "15.0.6");
    EXPECT_EQ(detail::parseGlInfo("softpipe", "3.3 (Core Profile) Mesa 22.3.6").llvmVersion, "");
}

}  // namespace
}  // namespace stencilref::raster
