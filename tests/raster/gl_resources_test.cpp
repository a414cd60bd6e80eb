// The rasterizer's GL resources: when GL cannot allocate or upload one, the error says what was
// too big (the framebuffer's size and attachment, the texture's file, material and size, the
// mesh's object). Sizes are worked out here from the formats: RGBA32F 16 bytes a pixel, R32F 4,
// DEPTH24_STENCIL8 4, an RGB32F texel 12, a vertex 32 (position, normal, uv), a triangle 12.

#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <glm/glm.hpp>

#include "core/error.h"
#include "raster/detail/gl.h"
#include "raster/detail/gpu_scene.h"
#include "raster/raster.h"
#include "scenes/meshes.h"
#include "scenes/scenes.h"
#include "tests/support/scene_builder.h"

namespace stencilref::raster {
namespace {

// 640 x 480 = 307200 pixels; with 7 R32F targets a pixel takes 16 + 7 * 4 + 4 = 48 bytes, so the
// framebuffer takes 14745600 bytes = 14.06 MiB; one R32F target 1228800 bytes = 1.17 MiB.
TEST(GlResourceErrors, AnAttachmentThatCannotBeAllocatedIsNamedWithTheFramebuffersSize) {
    EXPECT_EQ(detail::framebufferAllocationMessage(640, 480, 7, 3, "GL_OUT_OF_MEMORY (0x0505)"),
              "GL_OUT_OF_MEMORY (0x0505) allocating colour attachment 3 (R32F, 1.2 MiB) of the "
              "640 x 480 framebuffer (RGBA32F + 7 x R32F + DEPTH24_STENCIL8, 14.1 MiB)");
    // 16384² = 2^28 pixels: 48 bytes each is 12 GiB, the depth-stencil buffer's 4 bytes 1 GiB.
    EXPECT_EQ(
        detail::framebufferAllocationMessage(16384, 16384, 7, 8, "GL_OUT_OF_MEMORY (0x0505)"),
        "GL_OUT_OF_MEMORY (0x0505) allocating the depth-stencil attachment (DEPTH24_STENCIL8, "
        "1.0 GiB) of the 16384 x 16384 framebuffer (RGBA32F + 7 x R32F + DEPTH24_STENCIL8, "
        "12.0 GiB)");
    // Without extra targets, 2 x 1 pixels of 20 bytes; attachment 0 is RGBA32F, 32 bytes.
    EXPECT_EQ(detail::framebufferAllocationMessage(2, 1, 0, 0, "GL_OUT_OF_MEMORY (0x0505)"),
              "GL_OUT_OF_MEMORY (0x0505) allocating colour attachment 0 (RGBA32F, 32 bytes) of "
              "the 2 x 1 framebuffer (RGBA32F + DEPTH24_STENCIL8, 40 bytes)");
}

TEST(GlResourceErrors, AnIncompleteFramebufferGivesItsSizeAndTheAttachmentAtFault) {
    // RGBA32F at 640 x 480: 4915200 bytes = 4.69 MiB.
    EXPECT_EQ(detail::framebufferIncompleteMessage(640, 480, 7, 0,
                                                   "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT"),
              "the 640 x 480 framebuffer (RGBA32F + 7 x R32F + DEPTH24_STENCIL8, 14.1 MiB) is "
              "incomplete: GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT, colour attachment 0 (RGBA32F, "
              "4.7 MiB) was not allocated at 640 x 480");
    EXPECT_EQ(detail::framebufferIncompleteMessage(640, 480, 7, -1, "GL_FRAMEBUFFER_UNSUPPORTED"),
              "the 640 x 480 framebuffer (RGBA32F + 7 x R32F + DEPTH24_STENCIL8, 14.1 MiB) is "
              "incomplete: GL_FRAMEBUFFER_UNSUPPORTED");
}

TEST(GlResourceErrors, AFramebufferThatFitsIsMadeWithoutError) {
    detail::GlContext context;
    EXPECT_NO_THROW(detail::Framebuffer(64, 48, 7));
}

TEST(GlResourceErrors, ATextureGlRefusesIsNamedByFileMaterialAndSize) {
    // Forced for real: a texture wider than GL_MAX_TEXTURE_SIZE makes glTexImage2D fail with
    // GL_INVALID_VALUE (the scene parser refuses textures past 16384 pixels; code need not).
    constexpr int kWidth = 1 << 16;
    {
        detail::GlContext context;
        int maxSize = 0;
        glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
        ASSERT_LT(maxSize, kWidth);
    }
    scenes::Scene scene;
    scene.camera.width = 16;
    scene.camera.height = 12;
    auto texture = std::make_shared<scenes::Texture>();
    texture->path = "textures/wide.png";
    texture->width = kWidth;
    texture->height = 1;
    texture->texels.assign(std::size_t(kWidth), glm::vec3(0.5f));
    scenes::Material material;
    material.name = "banner";
    material.texture = texture;
    scene.materials.push_back(material);
    testing::addObject(scene, "wall", scenes::makeQuad({2.0f, 2.0f}), 0);
    scenes::finishObject(scene.objects[0], "test-scene", "/objects/0");
    try {
        Rasterizer rasterizer(scene);
        FAIL() << "the texture was uploaded";
    } catch (const Error& e) {
        // 65536 texels of 12 bytes: 786432 bytes = 768 KiB.
        EXPECT_EQ(e.message(),
                  "GL_INVALID_VALUE (0x0501) uploading the texture 'textures/wide.png' of "
                  "material 'banner' (65536 x 1 RGB32F texels, 768.0 KiB)");
    }
}

TEST(GlResourceErrors, AMeshThatCannotBeUploadedIsNamedByObjectAndSize) {
    scenes::Scene scene;
    scenes::Object& box = testing::addObject(scene, "crate", scenes::makeBox({1, 1, 1}));
    // A box: 6 faces of 4 corners (flat normals) and 2 triangles: 24 * 32 + 12 * 12 = 912 bytes.
    ASSERT_EQ(box.mesh.vertexCount(), 24u);
    ASSERT_EQ(box.mesh.triangleCount(), 12u);
    EXPECT_EQ(detail::meshUploadMessage(box, "GL_OUT_OF_MEMORY (0x0505)"),
              "GL_OUT_OF_MEMORY (0x0505) uploading the mesh of object 'crate' (24 vertices, 12 "
              "triangles, 912 bytes)");
}

}  // namespace
}  // namespace stencilref::raster
