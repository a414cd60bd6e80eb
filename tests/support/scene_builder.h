#pragma once
// Test support: scenes built in code (objects, materials), the pixels well inside a region of
// the AOVs, and the images a failing test looked at, written where a person can open them.

#include <filesystem>
#include <initializer_list>
#include <string>

#include <gtest/gtest.h>
#include <glm/glm.hpp>

#include "core/image.h"
#include "scenes/meshes.h"
#include "scenes/scenes.h"

namespace stencilref::testing {

/// Adds an object made of `mesh` moved by `transform`, with material index `material`.
inline scenes::Object& addObject(scenes::Scene& scene, const std::string& name,
                                 const scenes::Mesh& mesh, int material = 0,
                                 const scenes::Transform& transform = {}) {
    scenes::Object& o = scene.objects.emplace_back();
    o.name = name;
    o.mesh = scenes::transformMesh(mesh, transform.matrix());
    o.material = material;
    return o;
}

/// Adds an untextured material of `albedo`; returns its index.
inline int addMaterial(scenes::Scene& scene, glm::vec3 albedo) {
    scenes::Material m;
    m.name = "m" + std::to_string(scene.materials.size());
    m.albedo = albedo;
    scene.materials.push_back(m);
    return int(scene.materials.size()) - 1;
}

/// Whether pixel (x, y) lies well inside its region: each of `channels` has the same value at
/// its 8 neighbours as at the pixel (which must not be on the image's border).
inline bool isInterior(const Image& image, int x, int y,
                       std::initializer_list<const char*> channels) {
    for (const char* name : channels) {
        const auto c = *image.findChannel(name);
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
                if (image.at(c, x + dx, y + dy) != image.at(c, x, y)) return false;
    }
    return true;
}

/// Writes `image` as `<suite>.<test><suffix>.exr` and `.png` into the test-output folder when
/// the current test has failed.
inline void saveIfFailed(const Image& image, const std::string& suffix = "") {
    if (!::testing::Test::HasFailure()) return;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::filesystem::path dir(STENCILREF_TEST_OUTPUT_DIR);
    std::filesystem::create_directories(dir);
    const std::string stem = std::string(info->test_suite_name()) + "." + info->name() + suffix;
    writeImage(image, dir / (stem + ".exr"));
    writeImage(image, dir / (stem + ".png"));
}

}  // namespace stencilref::testing
