// The schema of a scene's expectation keys (`expect`, `thresholds`, `reference`, `expectations`),
// kept unread by the scenes library and read by validate::readExpectations: their structure, the
// pointers of their errors, and how thresholds merge.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "scenes/scenes.h"
#include "tests/support/expect_error.h"
#include "validate/expectations.h"

namespace stencilref::validate {
namespace {

using nlohmann::json;

/// A scene's expectations as the suite reads them: the scene parsed, then its expectation keys.
struct Parsed {
    std::vector<ExpectationSet> expectations;
};

json baseScene() {
    return json::parse(R"({
      "camera": {"eye": [0, 2.5, -6], "target": [0, 0.8, 0.5], "width": 16, "height": 12},
      "objects": [{"name": "crate", "mesh": {"type": "box"}}]
    })");
}

Parsed parseText(const std::string& text) {
    return {readExpectations(scenes::parseScene(text, "v.json"))};
}
Parsed parse(const json& j) { return parseText(j.dump()); }

void expectError(const json& j, const std::string& pointer, const std::string& message) {
    stencilref::testing::expectErrorAt([&] { parse(j); }, "v.json", pointer, message);
}

TEST(SceneExpectations, AbsentMeansTheSceneExpectsNothing) {
    EXPECT_TRUE(parse(baseScene()).expectations.empty());
}

TEST(SceneExpectations, TopLevelFormKeepsTheFilesOrderAndPointers) {
    // Written as text: the variants are out of alphabetical order on purpose.
    const std::string text = R"({
      "camera": {"eye": [0, 2.5, -6], "target": [0, 0.8, 0.5], "width": 16, "height": 12},
      "objects": [{"mesh": {"type": "box"}}],
      "expect": {"stencil": "pass", "naive": ["mirror_leak", "double_blend"],
                 "no-clip-plane": ["reflection_mismatch"]},
      "reference": {"max_depth": 1},
      "thresholds": {"fail": 4, "edge_radius": 2}
    })";
    const Parsed s = parseText(text);
    ASSERT_EQ(s.expectations.size(), 1u);
    const ExpectationSet& set = s.expectations[0];
    EXPECT_EQ(set.pointer, "");
    EXPECT_EQ(set.reference.maxDepth, 1);
    EXPECT_EQ(set.thresholds.fail, 4.0);
    EXPECT_EQ(set.thresholds.edgeRadius, 2);
    EXPECT_FALSE(set.thresholds.warn.has_value());
    EXPECT_FALSE(set.thresholds.failPercent.has_value());
    EXPECT_FALSE(set.thresholds.edgeBudget.has_value());
    ASSERT_EQ(set.expect.size(), 3u);
    EXPECT_EQ(set.expect[0].variant, "stencil");
    EXPECT_TRUE(set.expect[0].pass);
    EXPECT_TRUE(set.expect[0].classes.empty());
    EXPECT_EQ(set.expect[0].pointer, "/expect/stencil");
    EXPECT_EQ(set.expect[1].variant, "naive");
    EXPECT_FALSE(set.expect[1].pass);
    EXPECT_EQ(set.expect[1].classes, (std::vector<std::string>{"mirror_leak", "double_blend"}));
    EXPECT_EQ(set.expect[1].pointer, "/expect/naive");
    EXPECT_EQ(set.expect[2].variant, "no-clip-plane");
    EXPECT_EQ(set.expect[2].pointer, "/expect/no-clip-plane");
}

TEST(SceneExpectations, SetsKeepTheirOrderAndMergeThresholdsKeyByKey) {
    const std::string text = R"({
      "camera": {"eye": [0, 2.5, -6], "target": [0, 0.8, 0.5], "width": 16, "height": 12},
      "objects": [{"mesh": {"type": "box"}}],
      "thresholds": {"fail": 4, "fail_percent": 0.2, "edge_budget": 1},
      "expectations": [
        {"reference": {"max_depth": 1}, "expect": {"stencil": "pass"}},
        {"thresholds": {"fail_percent": 0.5, "warn": 2},
         "expect": {"stencil": ["reflection_mismatch"], "no-cull-flip": "pass"}}
      ]
    })";
    const Parsed s = parseText(text);
    ASSERT_EQ(s.expectations.size(), 2u);
    const ExpectationSet& a = s.expectations[0];
    EXPECT_EQ(a.pointer, "/expectations/0");
    EXPECT_EQ(a.reference.maxDepth, 1);
    EXPECT_EQ(a.thresholds.fail, 4.0);
    EXPECT_EQ(a.thresholds.failPercent, 0.2);
    EXPECT_EQ(a.thresholds.edgeBudget, 1.0);
    EXPECT_FALSE(a.thresholds.warn.has_value());
    ASSERT_EQ(a.expect.size(), 1u);
    EXPECT_EQ(a.expect[0].pointer, "/expectations/0/expect/stencil");
    const ExpectationSet& b = s.expectations[1];
    EXPECT_FALSE(b.reference.maxDepth.has_value());
    EXPECT_EQ(b.thresholds.fail, 4.0);         // the top level's
    EXPECT_EQ(b.thresholds.failPercent, 0.5);  // the set's over the top level's
    EXPECT_EQ(b.thresholds.edgeBudget, 1.0);
    EXPECT_EQ(b.thresholds.warn, 2.0);  // the set's own
    EXPECT_FALSE(b.thresholds.edgeRadius.has_value());
    ASSERT_EQ(b.expect.size(), 2u);
    EXPECT_EQ(b.expect[0].variant, "stencil");
    EXPECT_EQ(b.expect[0].classes, std::vector<std::string>{"reflection_mismatch"});
    EXPECT_EQ(b.expect[1].variant, "no-cull-flip");
    EXPECT_EQ(b.expect[1].pointer, "/expectations/1/expect/no-cull-flip");
}

TEST(SceneExpectations, ExpectationsExcludeTopLevelExpectAndReference) {
    json j = baseScene();
    j["expectations"] = json::array({{{"expect", {{"stencil", "pass"}}}}});
    j["expect"] = {{"stencil", "pass"}};
    expectError(j, "/expect",
                "a top-level \"expect\" cannot be combined with \"expectations\" (give each "
                "expectation set its own)");
    j.erase("expect");
    j["reference"] = {{"max_depth", 1}};
    expectError(j, "/reference",
                "a top-level \"reference\" cannot be combined with \"expectations\" (give each "
                "expectation set its own)");
    // Top-level thresholds are the sets' defaults: allowed beside them.
    j.erase("reference");
    j["thresholds"] = {{"fail", 5}};
    EXPECT_EQ(parse(j).expectations.at(0).thresholds.fail, 5.0);
}

TEST(SceneExpectations, ReferenceAndThresholdsWithoutExpectationsAreRefused) {
    json j = baseScene();
    j["thresholds"] = {{"fail", 5}};
    expectError(j, "/thresholds",
                "\"thresholds\" applies to expectations, and the scene has no \"expect\" or "
                "\"expectations\"");
    j = baseScene();
    j["reference"] = {{"max_depth", 1}};
    expectError(j, "/reference",
                "\"reference\" applies to expectations, and the scene has no \"expect\" or "
                "\"expectations\"");
}

TEST(SceneExpectations, ExpectValuesArePassOrANonEmptyListOfNames) {
    json j = baseScene();
    j["expect"] = {{"stencil", "fail"}};
    const std::string expected =
        "expected \"pass\" or a non-empty list of the artifact classes that must fail it, got ";
    expectError(j, "/expect/stencil", expected + "\"fail\"");
    j["expect"] = {{"stencil", json::array()}};
    expectError(j, "/expect/stencil", expected + "[]");
    j["expect"] = {{"stencil", true}};
    expectError(j, "/expect/stencil", expected + "true");
    j["expect"] = {{"naive", {"mirror_leak", 3}}};
    expectError(j, "/expect/naive/1", "expected a non-empty string, got 3");
    j["expect"] = {{"naive", {"mirror_leak", "double_blend", "mirror_leak"}}};
    expectError(j, "/expect/naive/2", "class \"mirror_leak\" is listed twice");
    j["expect"] = json::object();
    expectError(j, "/expect", "an \"expect\" block needs at least one variant");
    j["expect"] = json::array({"stencil"});
    expectError(j, "/expect",
                "expected the expectations of variants (a JSON object such as {\"stencil\": "
                "\"pass\"}), got [\"stencil\"]");
    j["expect"] = {{"", "pass"}};
    expectError(j, "/expect/", "a variant name must not be empty");
}

TEST(SceneExpectations, VariantNamesAreEscapedInPointers) {
    json j = baseScene();
    j["expect"] = {{"a/b", "pass"}};
    EXPECT_EQ(parse(j).expectations.at(0).expect.at(0).pointer, "/expect/a~1b");
}

TEST(SceneExpectations, ADuplicateVariantIsRefused) {
    const std::string text = R"({
      "camera": {"eye": [0, 2.5, -6], "target": [0, 0.8, 0.5], "width": 16, "height": 12},
      "objects": [{"mesh": {"type": "box"}}],
      "expect": {"stencil": "pass", "stencil": ["edge"]}
    })";
    try {
        parseText(text);
        ADD_FAILURE() << "expected an error";
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/expect/stencil") << e.what();
    }
}

TEST(SceneExpectations, ADuplicateClassFarDownALongListIsFoundAtItsPointer) {
    // 100 000 distinct names (the structure is checked here, not the vocabulary), then the
    // fourth one again: found, at its index, in linear time.
    constexpr std::size_t kNames = 100000;
    json list = json::array();
    for (std::size_t i = 0; i < kNames; ++i) list.push_back("class" + std::to_string(i));
    list.push_back("class3");
    json j = baseScene();
    j["expect"] = {{"stencil", "pass"}, {"naive", list}};
    expectError(j, "/expect/naive/" + std::to_string(kNames), "class \"class3\" is listed twice");
    // Without the repeat, every name is kept, in order.
    list.erase(list.size() - 1);
    j["expect"]["naive"] = list;
    const Parsed s = parse(j);
    // nlohmann::json orders the keys: "naive" before "stencil".
    const VariantExpectation& naive = s.expectations.at(0).expect.at(0);
    ASSERT_EQ(naive.variant, "naive");
    ASSERT_EQ(naive.classes.size(), kNames);
    EXPECT_EQ(naive.classes.front(), "class0");
    EXPECT_EQ(naive.classes.back(), "class" + std::to_string(kNames - 1));
}

TEST(SceneExpectations, MessagesQuoteNumbersAsTheFileWroteThem) {
    const std::string text = R"({
      "camera": {"eye": [0, 2.5, -6], "target": [0, 0.8, 0.5], "width": 16, "height": 12},
      "objects": [{"mesh": {"type": "box"}}],
      "expectations": [{"expect": {"stencil": "pass"}, "thresholds": {"fail_percent": 100.50}}]
    })";
    try {
        parseText(text);
        ADD_FAILURE() << "expected an error";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), "v.json");
        EXPECT_EQ(e.location(), "/expectations/0/thresholds/fail_percent") << e.what();
        EXPECT_EQ(e.message(), "expected a percentage in [0, 100], got 100.50") << e.what();
    }
}

TEST(SceneExpectations, ASceneBuiltInCodeExpectsNothing) {
    EXPECT_TRUE(readExpectations(scenes::Scene{}).empty());
}

TEST(SceneExpectations, ThresholdsAreCheckedAsCompareChecksThem) {
    json j = baseScene();
    j["expect"] = {{"stencil", "pass"}};
    j["thresholds"] = {{"fail", -1}};
    expectError(j, "/thresholds/fail", "expected a non-negative number (1/255 units), got -1");
    j["thresholds"] = {{"warn", "1"}};
    expectError(j, "/thresholds/warn", "expected a non-negative number (1/255 units), got \"1\"");
    j["thresholds"] = {{"fail_percent", 101}};
    expectError(j, "/thresholds/fail_percent", "expected a percentage in [0, 100], got 101");
    j["thresholds"] = {{"edge_budget", -0.5}};
    expectError(j, "/thresholds/edge_budget", "expected a percentage in [0, 100], got -0.5");
    j["thresholds"] = {{"edge_radius", 65}};
    expectError(j, "/thresholds/edge_radius", "expected an integer in 0..64, got 65");
    j["thresholds"] = {{"edge_radius", 1.5}};
    expectError(j, "/thresholds/edge_radius", "expected an integer in 0..64, got 1.5");
    j["thresholds"] = {{"fial", 3}};
    expectError(j, "/thresholds/fial",
                "unknown key \"fial\" in the thresholds (did you mean \"fail\"?)");
    j["thresholds"] = {{"fail_percent", 0}, {"edge_budget", 100}, {"edge_radius", 0}};
    EXPECT_EQ(parse(j).expectations.at(0).thresholds.edgeBudget, 100.0);
}

TEST(SceneExpectations, ReferenceTakesOnlyAMaxDepthIn0To64) {
    json j = baseScene();
    j["expect"] = {{"stencil", "pass"}};
    j["reference"] = {{"max_depth", 65}};
    expectError(j, "/reference/max_depth", "expected an integer in 0..64, got 65");
    j["reference"] = {{"max_detph", 1}};
    expectError(j, "/reference/max_detph",
                "unknown key \"max_detph\" in the reference settings (did you mean "
                "\"max_depth\"?)");
    j["reference"] = {{"spp", 4}};
    expectError(j, "/reference/spp",
                "unknown key \"spp\" in the reference settings (valid keys: \"max_depth\")");
    j["reference"] = {{"max_depth", 0}};
    EXPECT_EQ(parse(j).expectations.at(0).reference.maxDepth, 0);
}

TEST(SceneExpectations, SetsAreCheckedAtTheirPointers) {
    json j = baseScene();
    j["expectations"] = json::array();
    expectError(j, "/expectations", "expected a non-empty array of expectation sets, got []");
    j["expectations"] = {{{"reference", {{"max_depth", 1}}}}};
    expectError(j, "/expectations/0", "an expectation set needs an \"expect\" block");
    j["expectations"] = {{{"expect", {{"stencil", "pass"}}}}, {{"expct", {{"stencil", "pass"}}}}};
    expectError(j, "/expectations/1/expct",
                "unknown key \"expct\" in an expectation set (did you mean \"expect\"?)");
    j["expectations"] = {{{"expect", {{"stencil", "pass"}}}},
                         {{"expect", {{"stencil", "pass"}}}, {"thresholds", {{"warn", -2}}}}};
    expectError(j, "/expectations/1/thresholds/warn",
                "expected a non-negative number (1/255 units), got -2");
    j["expectations"] = {{{"expect", {{"naive", "nope"}}}}};
    expectError(j, "/expectations/0/expect/naive",
                "expected \"pass\" or a non-empty list of the artifact classes that must fail "
                "it, got \"nope\"");
}

}  // namespace
}  // namespace stencilref::validate
