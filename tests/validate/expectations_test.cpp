// The vocabulary of scene expectations: variant names from the rasterizer's protection table,
// class names from compare, errors at the value's JSON pointer with a "did you mean".

#include <filesystem>

#include <gtest/gtest.h>

#include "core/error.h"
#include "scenes/scenes.h"
#include "tests/support/expect_error.h"
#include "validate/expectations.h"

namespace stencilref::validate {
namespace {

scenes::Scene sceneWith(const std::string& expect) {
    return scenes::parseScene(R"({
      "camera": {"eye": [0, 2.5, -6], "target": [0, 0.8, 0.5], "width": 16, "height": 12},
      "objects": [{"mesh": {"type": "box"}}],
      )" + expect + "}",
                              "v.json");
}

/// The suite's check: the scene's expectations read, then their names checked.
void check(const scenes::Scene& scene) {
    checkExpectations(readExpectations(scene), scene.path.string());
}

void expectError(const std::string& expect, const std::string& pointer,
                 const std::string& message) {
    const scenes::Scene scene = sceneWith(expect);
    stencilref::testing::expectErrorAt([&] { check(scene); }, "v.json", pointer, message);
}

TEST(ExpectationNames, VariantsAreStencilNaiveAndTheSevenToggles) {
    EXPECT_EQ(variantNames(),
              (std::vector<std::string>{"stencil", "naive", "no-mirror-stencil", "no-clip-plane",
                                        "no-cull-flip", "no-depth-reset", "no-shadow-stencil",
                                        "no-receiver-stencil", "no-caster-clip"}));
}

TEST(ExpectationNames, ClassesAreComparesNine) {
    EXPECT_EQ(classNames(),
              (std::vector<std::string>{"nonfinite", "edge", "mirror_leak", "reflection_mismatch",
                                        "double_blend", "shadow_overhang", "false_shadow",
                                        "missing_shadow", "other"}));
}

TEST(ExpectationNames, EveryVariantAndEveryClassIsAccepted) {
    std::string expect = R"("expect": {)";
    std::string list;
    for (const std::string& c : classNames()) list += (list.empty() ? "\"" : ", \"") + c + "\"";
    bool first = true;
    for (const std::string& v : variantNames()) {
        expect += (first ? "\"" : ", \"") + v + "\": [" + list + "]";
        first = false;
    }
    expect += "}";
    EXPECT_NO_THROW(check(sceneWith(expect)));
    EXPECT_NO_THROW(check(sceneWith(R"("expect": {"stencil": "pass"})")));
}

TEST(ExpectationNames, AnUnknownVariantSuggestsTheNearestOne) {
    expectError(R"("expect": {"stencil": "pass", "no-clip-plain": ["reflection_mismatch"]})",
                "/expect/no-clip-plain",
                "unknown variant \"no-clip-plain\" (did you mean \"no-clip-plane\"?)");
    expectError(R"("expect": {"wireframe": "pass"})", "/expect/wireframe",
                "unknown variant \"wireframe\" (valid variants: \"stencil\", \"naive\", "
                "\"no-mirror-stencil\", \"no-clip-plane\", \"no-cull-flip\", \"no-depth-reset\", "
                "\"no-shadow-stencil\", \"no-receiver-stencil\" or \"no-caster-clip\")");
    // Comma-joined variants (raster::variantName of several toggles) are not one variant.
    expectError(R"("expect": {"no-clip-plane,no-cull-flip": "pass"})",
                "/expect/no-clip-plane,no-cull-flip",
                "unknown variant \"no-clip-plane,no-cull-flip\" (valid variants: \"stencil\", "
                "\"naive\", \"no-mirror-stencil\", \"no-clip-plane\", \"no-cull-flip\", "
                "\"no-depth-reset\", \"no-shadow-stencil\", \"no-receiver-stencil\" or "
                "\"no-caster-clip\")");
}

TEST(ExpectationNames, AnUnknownClassIsNamedAtItsIndex) {
    expectError(R"("expect": {"naive": ["mirror_leak", "double_blnd"]})", "/expect/naive/1",
                "unknown artifact class \"double_blnd\" (did you mean \"double_blend\"?)");
    expectError(R"("expect": {"naive": ["mirror-leak"]})", "/expect/naive/0",
                "unknown artifact class \"mirror-leak\" (did you mean \"mirror_leak\"?)");
    expectError(R"("expect": {"naive": ["ghosting"]})", "/expect/naive/0",
                "unknown artifact class \"ghosting\" (valid classes: \"nonfinite\", \"edge\", "
                "\"mirror_leak\", \"reflection_mismatch\", \"double_blend\", \"shadow_overhang\", "
                "\"false_shadow\", \"missing_shadow\" or \"other\")");
}

TEST(ExpectationNames, SetsAreCheckedAtTheirOwnPointers) {
    expectError(R"("expectations": [{"expect": {"stencil": "pass"}},
                                     {"reference": {"max_depth": 1},
                                      "expect": {"stencil": ["reflection_mismatc"]}}])",
                "/expectations/1/expect/stencil/0",
                "unknown artifact class \"reflection_mismatc\" (did you mean "
                "\"reflection_mismatch\"?)");
    expectError(R"("expectations": [{"expect": {"stencl": "pass"}}])",
                "/expectations/0/expect/stencl",
                "unknown variant \"stencl\" (did you mean \"stencil\"?)");
}

TEST(ExpectationNames, EveryBundledSceneUsesTheVocabulary) {
    int withExpectations = 0;
    for (const auto& entry : std::filesystem::directory_iterator(
             std::filesystem::path(STENCILREF_SOURCE_DIR) / "scenes")) {
        if (entry.path().extension() != ".json") continue;
        SCOPED_TRACE(entry.path().string());
        const scenes::Scene scene = scenes::loadScene(entry.path());
        EXPECT_NO_THROW(check(scene));
        if (!readExpectations(scene).empty()) ++withExpectations;
    }
    EXPECT_GE(withExpectations, 14);
}

}  // namespace
}  // namespace stencilref::validate
