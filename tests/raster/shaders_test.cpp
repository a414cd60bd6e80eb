// The GLSL files are embedded with the C++ constants that size their arrays injected.

#include <string>

#include <gtest/gtest.h>

#include "core/error.h"
#include "raster/detail/gl.h"
#include "raster/detail/shaders.h"

namespace stencilref::raster::detail {
namespace {

TEST(ShaderConstants, AreDefinedRightAfterTheVersionLine) {
    // 16 lights; 6 AOVs per draw: mirror, bounces, objectId, receiver, shadow, shadowLayers.
    EXPECT_EQ(injectShaderConstants("#version 330 core\nuniform vec4 v[MAX_LIGHTS];\n"),
              "#version 330 core\n#define MAX_LIGHTS 16\n#define DRAW_AOV_COUNT 6\n#line 2\n"
              "uniform vec4 v[MAX_LIGHTS];\n");
}

TEST(ShaderConstants, SizeTheSurfaceShadersArraysInsteadOfLiterals) {
    const std::string fragment = surfaceFragmentShader();
    EXPECT_EQ(fragment.rfind("#version 330 core\n#define MAX_LIGHTS 16\n", 0), 0u);
    EXPECT_NE(fragment.find("uLightVector[MAX_LIGHTS]"), std::string::npos);
    EXPECT_NE(fragment.find("uLightColor[MAX_LIGHTS]"), std::string::npos);
    EXPECT_NE(fragment.find("uAov[DRAW_AOV_COUNT]"), std::string::npos);
    EXPECT_EQ(fragment.find("[16]"), std::string::npos);
    EXPECT_EQ(fragment.find("[6]"), std::string::npos);
    EXPECT_EQ(surfaceVertexShader().rfind("#version 330 core\n#define MAX_LIGHTS 16\n", 0), 0u);
}

TEST(ShaderConstants, TheSurfaceProgramCompilesAndLinks) {
    GlContext context;
    EXPECT_NO_THROW(
        Program(surfaceVertexShader().c_str(), surfaceFragmentShader().c_str(), "surface"));
}

TEST(ShaderConstants, CompilerMessagesCountTheLinesOfTheGlslFile) {
    // Line 3 of the file is wrong; the injected lines must not shift the number reported.
    GlContext context;
    const std::string vertex = injectShaderConstants(
        "#version 330 core\nvoid main() {\n    gl_Position = undeclared;\n}\n");
    const std::string fragment =
        injectShaderConstants("#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n");
    try {
        Program program(vertex.c_str(), fragment.c_str(), "broken");
        FAIL() << "expected a compile error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("0:3("), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace stencilref::raster::detail
