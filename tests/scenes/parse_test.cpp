// The scene format: what it accepts, and the exact message of every kind of bad input.

#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/image.h"
#include "core/json.h"
#include "scenes/limits.h"
#include "scenes/scenes.h"
#include "tests/support/expect_error.h"

namespace stencilref::scenes {
namespace {

using nlohmann::json;

json validScene() {
    return json::parse(R"({
      "format": 1,
      "camera": {"eye": [0, 2.5, -6], "target": [0, 0.8, 0.5], "width": 64, "height": 48},
      "lights": [{"type": "point", "position": [2, 6, -2]},
                 {"type": "directional", "direction": [0, -2, 0], "color": [0.2, 0.2, 0.2]}],
      "shadow": {"light": 0, "alpha": 0.5},
      "materials": {"grass": {"albedo": [0.2, 0.6, 0.2]}, "red": {"albedo": [0.8, 0.1, 0.1]}},
      "objects": [
        {"name": "ground", "mesh": {"type": "grid", "size": [10, 10], "divisions": [4, 4]},
         "material": "grass", "receiver": true},
        {"name": "mirror", "mesh": {"type": "quad", "size": [4, 3]},
         "transform": {"rotate_deg": [0, 180, 0], "translate": [0, 1.5, 3]},
         "mirror": {"reflectance": 0.9}},
        {"name": "crate", "mesh": {"type": "box", "size": [1, 1, 1]}, "material": "red",
         "transform": {"translate": [0, 0.5, 0]}}
      ]
    })");
}

Scene parse(const json& j) { return parseScene(j.dump(), "demo.json"); }

/// Parses `j` and expects an Error at `pointer` whose message is `message`.
void expectError(const json& j, const std::string& pointer, const std::string& message) {
    stencilref::testing::expectErrorAt([&] { parse(j); }, "demo.json", pointer, message);
}

TEST(SceneFormat, ParsesTheExampleWithRolesPlanesAndMaterials) {
    const Scene s = parse(validScene());
    ASSERT_EQ(s.objects.size(), 3u);
    EXPECT_EQ(s.camera.width, 64);
    EXPECT_FLOAT_EQ(s.camera.fovYDeg, 50.0f);  // default
    EXPECT_FLOAT_EQ(s.camera.nearClip, 0.05f);
    EXPECT_FLOAT_EQ(s.camera.farClip, 1000.0f);
    EXPECT_TRUE(s.objects[0].receiver);
    EXPECT_FALSE(s.objects[0].castsShadow);
    EXPECT_TRUE(s.objects[1].mirror);
    EXPECT_FLOAT_EQ(s.objects[1].reflectance, 0.9f);
    EXPECT_FALSE(s.objects[1].castsShadow);
    EXPECT_TRUE(s.objects[2].castsShadow);
    EXPECT_EQ(s.materials[std::size_t(s.objects[2].material)].name, "red");
    EXPECT_EQ(s.materials[std::size_t(s.objects[1].material)].name, "default");
    // The grid's front is +y; the quad turned 180° about y at z = 3 faces -z: plane -z + 3 = 0.
    EXPECT_NEAR(glm::distance(s.objects[0].plane, glm::vec4(0, 1, 0, 0)), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::distance(s.objects[1].plane, glm::vec4(0, 0, -1, 3)), 0.0f, 1e-5f);
    // The directional light's direction is normalised; its default colour is white.
    EXPECT_NEAR(glm::distance(s.lights[1].direction, glm::vec3(0, -1, 0)), 0.0f, 1e-6f);
    EXPECT_EQ(s.lights[0].color, glm::vec3(1.0f));
    EXPECT_EQ(s.contentHash.size(), 16u);
    // Defaults: CornflowerBlue (sRGB 100, 149, 237) in linear RGB, ambient 0.2.
    EXPECT_NEAR(s.background.r, std::pow((100 / 255.0 + 0.055) / 1.055, 2.4), 1e-5);
    EXPECT_NEAR(s.background.b, std::pow((237 / 255.0 + 0.055) / 1.055, 2.4), 1e-5);
    EXPECT_EQ(s.ambient, glm::vec3(0.2f));
}

TEST(SceneFormat, FormatAbsentMeansCurrentAndOtherVersionsAreRefused) {
    json j = validScene();
    j.erase("format");
    EXPECT_NO_THROW(parse(j));
    j["format"] = 2;
    expectError(j, "/format", "unsupported format version 2 (this stencilref reads format 1)");
}

TEST(SceneFormat, MalformedJsonGivesLineAndColumn) {
    try {
        parseScene("{\n  \"camera\": {\n    \"eye\": [0, 1,, 2]\n  }\n}", "bad.json");
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), "bad.json");
        EXPECT_EQ(e.location(), "line 3, column 18") << e.what();
        EXPECT_EQ(e.message().rfind("malformed JSON: ", 0), 0u) << e.what();
    }
}

TEST(SceneFormat, UnknownKeysSuggestTheNearestValidOne) {
    json j = validScene();
    j["objects"][2]["transfrom"] = j["objects"][2]["transform"];
    expectError(j, "/objects/2/transfrom",
                "unknown key \"transfrom\" in an object (did you mean \"transform\"?)");
    j = validScene();
    j["camera"]["zoom"] = 2;
    expectError(j, "/camera/zoom",
                "unknown key \"zoom\" in the camera (valid keys: \"eye\", \"target\", \"up\", "
                "\"fov_y_deg\", \"near\", \"far\", \"width\" or \"height\")");
}

TEST(SceneFormat, BoxSizeMustBeThreePositiveNumbers) {
    json j = validScene();
    j["objects"][2]["mesh"]["size"] = {1, -2, 1};
    expectError(j, "/objects/2/mesh/size", "expected 3 positive numbers at most 1e6, got [1,-2,1]");
    j["objects"][2]["mesh"]["size"] = {1, 2};
    expectError(j, "/objects/2/mesh/size", "expected 3 positive numbers at most 1e6, got [1,2]");
    j["objects"][2]["mesh"]["size"] = "big";
    expectError(j, "/objects/2/mesh/size", "expected 3 positive numbers at most 1e6, got \"big\"");
}

TEST(SceneFormat, WrongTypesAreNamed) {
    json j = validScene();
    j["objects"][0]["receiver"] = "yes";
    expectError(j, "/objects/0/receiver", "expected true or false, got \"yes\"");
    j = validScene();
    j["camera"]["width"] = 64.5;
    expectError(j, "/camera/width", "expected an integer in 1..16384, got 64.5");
    j = validScene();
    j["objects"] = json::object();
    expectError(j, "/objects", "expected an array of objects, got {}");
}

TEST(SceneFormat, AbsurdAndOverflowingNumbersAreRefused) {
    json j = validScene();
    j["objects"][2]["transform"]["translate"] = {0, 1e30, 0};
    expectError(j, "/objects/2/transform/translate",
                "expected 3 numbers of magnitude at most 1e6, got [0,1e+30,0]");
    j = validScene();
    j["objects"][2]["transform"]["scale"] = {1, 0, 1};
    expectError(j, "/objects/2/transform/scale",
                "expected 3 non-zero numbers of magnitude at most 1e6, got [1,0,1]");
    // JSON has no NaN; a number too large for a double is malformed JSON.
    try {
        parseScene(R"({"camera": {"eye": [1e999, 0, 0]}})", "x.json");
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.message().rfind("malformed JSON: number overflow", 0), 0u) << e.what();
    }
}

TEST(SceneFormat, CameraWidthAndHeightMustBeOneTo16384) {
    json j = validScene();
    j["camera"]["width"] = 0;
    expectError(j, "/camera/width", "expected an integer in 1..16384, got 0");
    j["camera"]["width"] = 16385;
    expectError(j, "/camera/width", "expected an integer in 1..16384, got 16385");
    j = validScene();
    j["camera"]["height"] = -3;
    expectError(j, "/camera/height", "expected an integer in 1..16384, got -3");
}

TEST(SceneFormat, DegenerateCamerasAreRefused) {
    json j = validScene();
    j["camera"]["target"] = j["camera"]["eye"];
    expectError(j, "/camera/target", "the camera's target must differ from its eye");
    j = validScene();
    j["camera"]["up"] = {0, 0, 1};
    j["camera"]["target"] = {0, 2.5, 0};  // view along +z, up along +z
    expectError(j, "/camera/up", "up must not be parallel to the view direction (target - eye)");
    j = validScene();
    j["camera"]["fov_y_deg"] = 180;
    expectError(j, "/camera/fov_y_deg", "expected a number of degrees in [1e-6, 180), got 180");
    j["camera"]["fov_y_deg"] = 0;
    expectError(j, "/camera/fov_y_deg", "expected a number of degrees in [1e-6, 180), got 0");
    j = validScene();
    j["camera"]["near"] = 10;
    j["camera"]["far"] = 5;
    expectError(j, "/camera/far", "expected a number greater than near (10), got 5");
}

/// Parses a scene file's `text`, its numbers written as they stand there, and expects an Error
/// at `pointer` whose message is `message`.
void expectTextError(const std::string& text, const std::string& pointer,
                     const std::string& message) {
    stencilref::testing::expectErrorAt([&] { parseScene(text, "written.json"); }, "written.json",
                                       pointer, message);
}

/// A scene file with `camera` inside the camera object and `rest` after the objects.
std::string writtenScene(const std::string& camera, const std::string& objects = "",
                         const std::string& rest = "") {
    return R"({"camera": {"eye": [0, 1, -5], "target": [0, 0, 0], "width": 8, "height": 8)" +
           (camera.empty() ? "" : ", " + camera) + R"(},
        "lights": [{"type": "point", "position": [0, 5, 0]}],
        "objects": [{"name": "crate", "mesh": {"type": "box")" +
           (objects.empty() ? "" : ", " + objects) + "}}]" + (rest.empty() ? "" : ", " + rest) +
           "}";
}

TEST(SceneFormat, MessagesQuoteNumbersAsTheFileWroteThem) {
    // Just below 180, but 180 in the single precision the renderers hold: said so, and the
    // value shown is the one written, not "180".
    expectTextError(writtenScene(R"("fov_y_deg": 179.999999)"), "/camera/fov_y_deg",
                    "expected a number of degrees in [1e-6, 180), got 179.999999, which is 180 "
                    "in single precision");
    expectTextError(writtenScene(R"("fov_y_deg": 180.0000001)"), "/camera/fov_y_deg",
                    "expected a number of degrees in [1e-6, 180), got 180.0000001");
    expectTextError(writtenScene(R"("fov_y_deg": 1e-7)"), "/camera/fov_y_deg",
                    "expected a number of degrees in [1e-6, 180), got 1e-7");
    // The largest float below 180 is 179.99998474...: accepted.
    EXPECT_NO_THROW(parseScene(writtenScene(R"("fov_y_deg": 179.99998)"), "written.json"));
    expectTextError(writtenScene(R"("near": 1e-10)"), "/camera/near",
                    "expected a number in [1e-9, 1e6], got 1e-10");
    expectTextError(writtenScene(R"("near": 1, "far": 1.00000001)"), "/camera/far",
                    "expected a number greater than near (1), got 1.00000001, the same number as "
                    "near in single precision");
    expectTextError(writtenScene(R"("near": 1.0E3)"), "/camera/near",
                    "expected a number less than far (the default 1000), got 1.0E3");
    expectTextError(writtenScene(R"("far": 0.01)"), "/camera/far",
                    "expected a number greater than near (the default 0.05), got 0.01");
    expectTextError(writtenScene("", "", R"("shadow": {"light": 0, "alpha": 1.0000001})"),
                    "/shadow/alpha", "expected a number in [0, 1], got 1.0000001");
    // Inside arrays, every number as written: "-2.50" and "1E0", not -2.5 and 1.0.
    expectTextError(writtenScene("", R"("size": [1, -2.50, 1E0])"), "/objects/0/mesh/size",
                    "expected 3 positive numbers at most 1e6, got [1,-2.50,1E0]");
    expectTextError(R"({"camera": {"eye": [0, 1, -5], "target": [0, 0, 0]}, "objects": [
                        {"mesh": {"type": "box"}, "transform": {"scale": [1e-7, 1, 1]}}]})",
                    "/objects/0/transform/scale",
                    "expected 3 numbers of magnitude at least 1e-6, got [1e-7,1,1]");
    expectTextError(
        R"({"camera": {"eye": [0, 1, -5], "target": [0, 0, 0]}, "objects": [],
            "lights": [{"type": "directional", "direction": [1e-7, 0, -0.0]}]})",
        "/lights/0/direction", "expected a vector longer than 1e-6, got [1e-7,0,-0.0]");
    expectTextError(R"({"camera": {"eye": [0, 1, -5], "target": [0, 0, 0], "width": 64.50}})",
                    "/camera/width", "expected an integer in 1..16384, got 64.50");
}

TEST(SceneFormat, DuplicateKeysAreRefusedAtTheirEscapedPointer) {
    expectTextError(R"({"camera": {"eye": [0, 1, -5], "a/b~": 1, "a/b~": 2}})", "/camera/a~1b~0",
                    "duplicate key \"a/b~\": each key may appear once in an object");
    try {
        parseScene(R"({"objects": [], "materials": {"x\n\u001b": {}, "x\n\u001b": {}}})",
                   "dup.json");
        ADD_FAILURE() << "a duplicate key was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/materials/x\n\x1b");
        EXPECT_STREQ(e.what(),
                     "dup.json: /materials/x\\n\\x1b: duplicate key \"x\\n\\u001b\": each key "
                     "may appear once in an object");
    }
}

TEST(SceneFormat, FarOverNearPastTheDepthBuffersRangeIsRefusedAtTheKeyTheFileGives) {
    ASSERT_EQ(kMaxFarNearRatio, 3e4);
    // Both given: far is blamed (as for far <= near); 1e9 / 1e-9 = 1e18, 1e9 / 3e4 = 33333.3,
    // 1e-9 * 3e4 = 3e-5.
    json j = validScene();
    j["camera"]["near"] = 1e-9;
    j["camera"]["far"] = 1e9;
    expectError(j, "/camera/far",
                "far / near is 1e+18, more than 30000: the rasterizer's 24-bit depth buffer "
                "cannot order surfaces over that range; expected far / near at most 30000 "
                "(near >= 33333.3 for this far, or far <= 3e-05 for this near)");
    // Only near given, far the default 1000: near is blamed.
    j = validScene();
    j["camera"]["near"] = 1e-9;
    expectError(j, "/camera/near",
                "far / near is 1e+12, more than 30000: the rasterizer's 24-bit depth buffer "
                "cannot order surfaces over that range; expected far / near at most 30000 "
                "(near >= 0.0333333 for this far, or far <= 3e-05 for this near)");
    // Only far given, near the default 0.05: far is blamed; 1e9 / 0.05 = 2e10, 0.05 * 3e4 = 1500.
    j = validScene();
    j["camera"]["far"] = 1e9;
    expectError(j, "/camera/far",
                "far / near is 2e+10, more than 30000: the rasterizer's 24-bit depth buffer "
                "cannot order surfaces over that range; expected far / near at most 30000 "
                "(near >= 33333.3 for this far, or far <= 1500 for this near)");
    // Just past the bound is refused; at the bound, and the defaults (2e4), are accepted.
    j = validScene();
    j["camera"]["near"] = 0.0333;
    j["camera"]["far"] = 1000;
    EXPECT_THROW(parse(j), Error);
    j["camera"]["near"] = 0.05;
    j["camera"]["far"] = 1500;
    EXPECT_NO_THROW(parse(j));
    j["camera"]["near"] = 1e-9;
    j["camera"]["far"] = 3e-5;
    EXPECT_NO_THROW(parse(j));
    EXPECT_NO_THROW(parse(validScene()));
}

TEST(SceneFormat, AFieldOfViewWhosePixelsSpanTooSmallAnAngleIsRefused) {
    ASSERT_EQ(kMinPixelAngle, 1e-5);
    // 0.01 degrees over 48 rows: 2 tan(0.005°) / 48 = 3.6361e-6 radians a pixel. The smallest
    // field of view for 48 rows is 2 atan(24e-5) = 0.027502°; the most rows for 0.01° are
    // floor(2 tan(0.005°) / 1e-5) = 17.
    json j = validScene();
    j["camera"]["fov_y_deg"] = 0.01;
    expectError(j, "/camera/fov_y_deg",
                "a pixel spans 3.6361e-06 radians (2 tan(fov_y_deg / 2) / height), less than "
                "1e-5: the renderers' float rays and vertices cannot place its content alike; "
                "expected fov_y_deg >= 0.027502 for this height (48), or height <= 17 for this "
                "fov_y_deg");
    // Too small for any height: no height is offered. 2 tan(5e-7°) / 48 = 3.6361e-10.
    j["camera"]["fov_y_deg"] = 1e-6;
    expectError(j, "/camera/fov_y_deg",
                "a pixel spans 3.6361e-10 radians (2 tan(fov_y_deg / 2) / height), less than "
                "1e-5: the renderers' float rays and vertices cannot place its content alike; "
                "expected fov_y_deg >= 0.027502 for this height (48)");
    // Only the height given (fov the default 50°): the height is blamed. 2 tan(25°) / 16384 =
    // 5.69e-5 admits it; 0.1° over 16384 rows is 1.06526e-7.
    j = validScene();
    j["camera"]["height"] = 16384;
    EXPECT_NO_THROW(parse(j));
    j["camera"]["fov_y_deg"] = 0.1;
    expectError(j, "/camera/fov_y_deg",
                "a pixel spans 1.06526e-07 radians (2 tan(fov_y_deg / 2) / height), less than "
                "1e-5: the renderers' float rays and vertices cannot place its content alike; "
                "expected fov_y_deg >= 9.36643 for this height (16384), or height <= 174 for "
                "this fov_y_deg");
    // At the bound it is accepted, just below refused.
    j = validScene();
    j["camera"]["fov_y_deg"] = 0.027502;
    EXPECT_NO_THROW(parse(j));
    j["camera"]["fov_y_deg"] = 0.0275;
    EXPECT_THROW(parse(j), Error);
}

TEST(ValidateScene, APixelAngleBelowTheBoundIsRefusedInASceneBuiltInCode) {
    Scene scene = parse(validScene());
    scene.camera.fovYDeg = 0.01f;
    try {
        validateScene(scene, "built in code");
        ADD_FAILURE() << "0.01 degrees over 48 rows was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/camera/fov_y_deg");
        EXPECT_EQ(e.message().rfind("a pixel spans 3.6361e-06 radians", 0), 0u) << e.message();
    }
}

TEST(ValidateScene, FarOverNearPastTheBoundIsRefusedInASceneBuiltInCode) {
    Scene scene = parse(validScene());
    scene.camera.nearClip = 1e-9f;  // far 1000: 1e12
    try {
        validateScene(scene, "built in code");
        ADD_FAILURE() << "far / near = 1e12 was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/camera/far");
        EXPECT_EQ(e.message(),
                  "far / near is 1e+12, more than 30000: the rasterizer's 24-bit depth buffer "
                  "cannot order surfaces over that range; expected far / near at most 30000 "
                  "(near >= 0.0333333 for this far, or far <= 3e-05 for this near)");
    }
}

TEST(SceneFormat, UnknownEnumerationsListTheValidValues) {
    json j = validScene();
    j["objects"][2]["mesh"]["type"] = "cube";
    expectError(j, "/objects/2/mesh/type",
                "unknown mesh type \"cube\" (valid: \"box\", \"quad\", \"grid\", \"sphere\", "
                "\"teapot\", \"obj\" or \"gltf\")");
    j = validScene();
    j["lights"][0]["type"] = "spot";
    expectError(j, "/lights/0/type",
                "unknown light type \"spot\" (valid: \"point\" or \"directional\")");
    j = validScene();
    j["materials"]["red"]["filter"] = "trilinear";
    expectError(j, "/materials/red/filter",
                "unknown filter \"trilinear\" (valid: \"nearest\" or \"bilinear\")");
    j = validScene();
    j["materials"]["red"]["wrap"] = "mirror";
    expectError(j, "/materials/red/wrap",
                "unknown wrap mode \"mirror\" (valid: \"repeat\" or \"clamp\")");
}

TEST(SceneFormat, UndefinedMaterialListsTheDefinedOnes) {
    json j = validScene();
    j["objects"][2]["material"] = "wood";
    expectError(j, "/objects/2/material",
                "undefined material \"wood\" (defined: \"default\", \"grass\" or \"red\")");
}

TEST(SceneFormat, MirrorAndReceiverAtOnceIsRefused) {
    json j = validScene();
    j["objects"][0]["mirror"] = true;
    expectError(j, "/objects/0", "an object cannot be both a mirror and a receiver");
}

TEST(SceneFormat, NonPlanarMirrorsAndReceiversAreRefused) {
    json j = validScene();
    j["objects"][1]["mesh"] = {{"type", "box"}, {"size", {1, 1, 1}}};
    try {
        parse(j);
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/objects/1");
        EXPECT_EQ(e.message().rfind("a mirror must be planar", 0), 0u) << e.what();
    }
    j = validScene();
    j["objects"][0]["mesh"] = {{"type", "sphere"}, {"radius", 1}};
    try {
        parse(j);
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/objects/0");
        EXPECT_EQ(e.message().rfind("a receiver must be planar", 0), 0u) << e.what();
    }
}

TEST(SceneFormat, ZeroAreaMirrorIsRefused) {
    json j = validScene();
    // Scaled to (almost) nothing along y: every triangle is degenerate and dropped.
    j["objects"][1]["transform"]["scale"] = {1, 1e-6, 1};
    j["objects"][1]["mesh"]["size"] = {4, 1e-6};
    try {
        parse(j);
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.location().rfind("/objects/1", 0), 0u) << e.what();
    }
}

TEST(SceneFormat, ShadowLightMustExistAndAlphaLieInZeroOne) {
    json j = validScene();
    j["shadow"]["light"] = 2;
    expectError(j, "/shadow/light", "expected a light index in 0..1, got 2");
    j["lights"] = json::array();
    j["shadow"]["light"] = 0;
    expectError(j, "/shadow/light", "light 0 does not exist: the scene has no lights");
    j = validScene();
    j["shadow"]["alpha"] = 1.5;
    expectError(j, "/shadow/alpha", "expected a number in [0, 1], got 1.5");
}

TEST(SceneFormat, ShadowLightInAReceiverPlaneIsRefused) {
    json j = validScene();
    j["lights"][0]["position"] = {3, 0, 1};  // on the ground plane y = 0
    expectError(j, "/shadow/light",
                "the shadow light 0 lies in the plane of receiver 'ground' (/objects/0): it can "
                "cast no shadow there");
    j = validScene();
    j["shadow"]["light"] = 1;
    j["lights"][1]["direction"] = {1, 0, 0};  // parallel to the ground
    expectError(j, "/shadow/light",
                "the shadow light 1 is parallel to the plane of receiver 'ground' (/objects/0): "
                "it can cast no shadow there");
}

TEST(SceneFormat, MissingRequiredPartsAreNamed) {
    json j = validScene();
    j.erase("camera");
    expectError(j, "/", "the scene needs a \"camera\"");
    j = validScene();
    j["objects"][2].erase("mesh");
    expectError(j, "/objects/2", "an object needs a \"mesh\"");
    j = validScene();
    j["lights"][0].erase("position");
    expectError(j, "/lights/0", "a point light needs a \"position\"");
}

TEST(SceneFormat, MissingTextureAndMeshFilesNameTheirPointer) {
    json j = validScene();
    j["materials"]["red"]["texture"] = "textures/none.png";
    try {
        parse(j);
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/materials/red/texture");
        EXPECT_NE(e.message().find("none.png"), std::string::npos) << e.what();
        EXPECT_NE(e.message().find("does not exist"), std::string::npos) << e.what();
    }
    j = validScene();
    j["objects"][2]["mesh"] = {{"type", "obj"}, {"path", "meshes/none.obj"}};
    try {
        parse(j);
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/objects/2/mesh/path");
        EXPECT_NE(e.message().find("none.obj"), std::string::npos) << e.what();
    }
}

TEST(SceneFormat, CastsShadowDefaultsAndCanBeSet) {
    json j = validScene();
    j["objects"][2]["casts_shadow"] = false;
    j["objects"][0]["casts_shadow"] = true;
    const Scene s = parse(j);
    EXPECT_FALSE(s.objects[2].castsShadow);
    EXPECT_TRUE(s.objects[0].castsShadow);
}

TEST(SceneFile, MissingFileAndFolderAreReported) {
    EXPECT_THROW(loadScene("no/such/scene.json"), Error);
    try {
        loadScene(STENCILREF_SOURCE_DIR);
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.message(), "is a folder, not a scene file");
    }
}

TEST(SceneFile, EveryBundledSceneLoads) {
    int count = 0;
    for (const auto& entry : std::filesystem::directory_iterator(
             std::filesystem::path(STENCILREF_SOURCE_DIR) / "scenes")) {
        if (entry.path().extension() != ".json") continue;
        SCOPED_TRACE(entry.path().string());
        const Scene s = loadScene(entry.path());
        EXPECT_FALSE(s.objects.empty());
        ++count;
    }
    EXPECT_GE(count, 3);
}

TEST(SceneFormat, DuplicateKeysAreRefusedAtTheirPointer) {
    const std::string camera =
        R"("camera": {"eye": [0, 2, -6], "target": [0, 0, 0], "width": 8, "width": 9})";
    const std::string text = "{\"format\": 1, " + camera + R"(, "objects": []})";
    try {
        parseScene(text, "dup.json");
        ADD_FAILURE() << "a duplicate key was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/camera/width");
        EXPECT_EQ(e.message(), "duplicate key \"width\": each key may appear once in an object");
    }
    // The same key in two different objects is fine, and so is the pointer inside arrays.
    const std::string nested = R"({"objects": [{"name": "a", "mesh": {"type": "box"}},
        {"name": "b", "mesh": {"type": "box", "type": "quad"}}], "camera": {}})";
    try {
        parseScene(nested, "dup.json");
        ADD_FAILURE() << "a duplicate key was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/objects/1/mesh/type");
    }
}

TEST(SceneFormat, DeepNestingIsRefusedWithoutRecursingIntoIt) {
    // 100,000 levels: the value must never be built, dumped or destroyed recursively.
    const std::size_t depth = 100000;
    std::string text = R"({"format": 1, "camera": )";
    text += std::string(depth, '[') + std::string(depth, ']') + "}";
    try {
        parseScene(text, "deep.json");
        ADD_FAILURE() << "a deeply nested file was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.message(), fmt::format("JSON nested deeper than {} levels", kMaxJsonDepth));
        // The pointer names the array that is one level too deep: /camera/0/0/...
        std::string expected = "/camera";
        for (int i = 1; i < kMaxJsonDepth; ++i) expected += "/0";
        EXPECT_EQ(e.location(), expected);
    }
    std::string ok = R"({"format": 1, "camera": {"eye": [0, 2, -6], "target": [0, 0, 0]},
        "objects": [], "lights": [)";
    ok += std::string(kMaxJsonDepth - 2, '[') + std::string(kMaxJsonDepth - 2, ']') + "]}";
    try {
        parseScene(ok, "deep.json");
        ADD_FAILURE() << "an array was accepted as a light";
    } catch (const Error& e) {
        // Deep enough to be a wrong light, not too deep to be read.
        EXPECT_EQ(e.location(), "/lights/0") << e.what();
    }
}

TEST(SceneFormat, LargeValuesAreShownShortInMessages) {
    json j = validScene();
    j["camera"]["eye"] = json::array();
    for (int i = 0; i < 100000; ++i) j["camera"]["eye"].push_back(i);
    try {
        parse(j);
        ADD_FAILURE() << "a 100000-number eye was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/camera/eye");
        EXPECT_LE(e.message().size(), 120u) << e.message();
        EXPECT_NE(e.message().find("[0,1,2,3,4,5,6,7,..."), std::string::npos) << e.message();
    }
}

TEST(SceneFile, OnlyRegularFilesOfBoundedSizeAreRead) {
    EXPECT_THROW(loadScene("/dev/zero"), Error);
    try {
        loadScene("/dev/null");
        ADD_FAILURE() << "/dev/null was read as a scene";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), "/dev/null");
        EXPECT_EQ(e.message(),
                  "not a regular file (a scene must be a file, not a device or a pipe)");
    }
    const std::filesystem::path big =
        std::filesystem::path(STENCILREF_TEST_OUTPUT_DIR) / "too-big.json";
    std::filesystem::create_directories(big.parent_path());
    {
        std::ofstream out(big, std::ios::binary);
        out << "{\"format\": 1}";
    }
    std::filesystem::resize_file(big, kMaxSceneFileBytes + 1);
    try {
        loadScene(big);
        ADD_FAILURE() << "an oversized scene file was read";
    } catch (const Error& e) {
        EXPECT_EQ(e.message(), fmt::format("the scene file is {} bytes, at most {} are read",
                                           kMaxSceneFileBytes + 1, kMaxSceneFileBytes));
    }
    std::filesystem::remove(big);
}

TEST(SceneFormat, WorldCoordinatesAreBoundedAfterTheTransform) {
    json j = validScene();
    j["objects"][2]["mesh"]["size"] = {1e5, 1, 1};
    j["objects"][2]["transform"]["scale"] = {1e5, 1, 1};
    expectError(j, "/objects/2/transform",
                "the transformed vertices (world space) reach a coordinate of magnitude 5e9; "
                "at most 1e6 is allowed");
}

TEST(SceneFormat, HugeObjVerticesAreBlamedOnTheMeshFile) {
    const std::filesystem::path dir = std::filesystem::path(STENCILREF_TEST_OUTPUT_DIR) / "huge";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "huge.obj") << "v 0 0 0\nv 1e38 0 0\nv 0 1 0\nf 1 2 3\n";
    json j = validScene();
    j["objects"][2]["mesh"] = {{"type", "obj"}, {"path", "huge.obj"}};
    try {
        parseScene(j.dump(), dir / "scene.json");
        ADD_FAILURE() << "a vertex at 1e38 was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/objects/2/mesh/path") << e.what();
        EXPECT_NE(e.message().find("line 2: coordinate '1e38' is beyond the limit"),
                  std::string::npos)
            << e.message();
    }
}

TEST(SceneFormat, AMirrorInAReceiversPlaneIsRefusedWhereTheyOverlap) {
    json j = validScene();
    // The mirror laid flat on the ground, facing up: both in the plane y = 0.
    j["objects"][1]["transform"] = {{"rotate_deg", {-90, 0, 0}}, {"translate", {0, 0, 2}}};
    expectError(j, "/objects/1",
                "mirror 'mirror' lies in the plane of receiver 'ground' (/objects/0) where they "
                "overlap: the rasterizer would show either by depth fighting");
    // Facing down, it is still the same plane.
    j["objects"][1]["transform"]["rotate_deg"] = {90, 0, 0};
    expectError(j, "/objects/1",
                "mirror 'mirror' lies in the plane of receiver 'ground' (/objects/0) where they "
                "overlap: the rasterizer would show either by depth fighting");
    // In the same plane but beside the 10 × 10 ground, or just above it: accepted.
    j["objects"][1]["transform"] = {{"rotate_deg", {-90, 0, 0}}, {"translate", {0, 0, 20}}};
    EXPECT_NO_THROW(parse(j));
    j["objects"][1]["transform"] = {{"rotate_deg", {-90, 0, 0}}, {"translate", {0, 0.01, 2}}};
    EXPECT_NO_THROW(parse(j));
}

TEST(SceneBudget, MeshesAreRefusedBeforeTheyAreBuiltWhenTheScenePassesItsMemoryLimit) {
    json j = validScene();
    j["objects"][0]["mesh"]["divisions"] = {100, 100};  // 10201 vertices, 20000 triangles
    // Twice (object and world space) 10201 × 32 + 20000 × 12 bytes = 1,132,864 bytes.
    LoadOptions options;
    options.memoryLimit = 1132864;
    EXPECT_NO_THROW(parseScene(j.dump(), "demo.json", options));
    options.memoryLimit = 1132863;
    try {
        parseScene(j.dump(), "demo.json", options);
        ADD_FAILURE() << "a grid over the memory limit was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/objects/0/mesh");
        EXPECT_EQ(e.message(),
                  "the grid (10201 vertices, 20000 triangles) needs about 1.1 MiB; "
                  "with the 0 bytes the scene holds before it, that exceeds the "
                  "memory limit of 1132863 bytes (1.1 MiB)");
    }
}

TEST(SceneBudget, TheLimitIsForTheWholeScene) {
    json j = validScene();
    j["objects"][0]["mesh"]["divisions"] = {100, 100};
    j["objects"][2]["mesh"] = {{"type", "grid"}, {"divisions", {100, 100}}};
    LoadOptions options;
    options.memoryLimit = 2 * 1132864 - 1;  // each grid fits, both do not
    try {
        parseScene(j.dump(), "demo.json", options);
        ADD_FAILURE() << "two grids over the memory limit were accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/objects/2/mesh");
        EXPECT_NE(e.message().find("with the 1.1 MiB the scene holds before it"), std::string::npos)
            << e.message();
    }
}

TEST(SceneBudget, TexturesAreMeasuredFromTheirHeaderBeforeDecoding) {
    const std::filesystem::path crate =
        std::filesystem::path(STENCILREF_SOURCE_DIR) / "scenes" / "textures" / "crate.png";
    const ImageHeader header = readImageHeader(crate);
    const std::uint64_t bytes = std::uint64_t(header.width) * std::uint64_t(header.height) * 28;
    json j = validScene();
    j["objects"] = json::array({j["objects"][0]});
    j["objects"][0]["mesh"]["divisions"] = {1, 1};  // 2 × (4 × 32 + 2 × 12) = 304 bytes
    j["materials"]["grass"]["texture"] = "textures/crate.png";
    const std::filesystem::path scene =
        std::filesystem::path(STENCILREF_SOURCE_DIR) / "scenes" / "budget.json";
    LoadOptions options;
    options.memoryLimit = bytes + 304;
    EXPECT_NO_THROW(parseScene(j.dump(), scene, options));
    options.memoryLimit = bytes - 1;
    try {
        parseScene(j.dump(), scene, options);
        ADD_FAILURE() << "a texture over the memory limit was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/materials/grass/texture");
        EXPECT_EQ(e.message().rfind(
                      fmt::format("the {}×{} texture needs about", header.width, header.height), 0),
                  0u)
            << e.message();
    }
}

TEST(SceneBudget, ATextureOfAThousandChannelsIsRefusedByItsEstimateBeforeAnyPlane) {
    // An EXR header that declares 1000 float channels at 512×512: 1000 planes of 1 MiB, about
    // 1 GiB decoded, over a limit of 256 MiB. The file holds the pixels of 8×8 only (its header
    // is patched), so a reader that got past the estimate would allocate the planes and then
    // fail on the missing pixels: the message must be the estimate's.
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("stencilref-scenes-test-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    Image image(8, 8);
    for (int c = 0; c < 996; ++c) image.addChannel(fmt::format("c{:03}", c));
    const std::filesystem::path texture = dir / "channels.exr";
    writeImage(image, texture);
    std::string bytes;
    {
        std::ifstream in(texture, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    // dataWindow and displayWindow are box2i values: xMin, yMin, xMax, yMax, little-endian int32.
    for (const std::string name : {"dataWindow", "displayWindow"}) {
        const std::string key = name + '\0' + "box2i" + '\0';
        const std::size_t at = bytes.find(key);
        ASSERT_NE(at, std::string::npos) << name;
        const std::int32_t window[4] = {0, 0, 511, 511};
        std::memcpy(bytes.data() + at + key.size() + 4, window, sizeof window);
    }
    std::ofstream(texture, std::ios::binary | std::ios::trunc) << bytes;
    ASSERT_EQ(readImageHeader(texture).channels, 1000);

    json j = validScene();
    j["materials"]["grass"] = {{"texture", "channels.exr"}};
    LoadOptions options;
    options.memoryLimit = 256ull << 20;
    try {
        parseScene(j.dump(), dir / "scene.json", options);
        ADD_FAILURE() << "a 1000-channel texture over the memory limit was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/materials/grass/texture");
        // 512 × 512 × (1000 planes × 4 bytes + 12 bytes of RGB texel) = 1,051,721,728 bytes.
        EXPECT_EQ(e.message().rfind("the 512×512 texture needs about 1003.0 MiB;", 0), 0u)
            << e.message();
        EXPECT_NE(e.message().find("memory limit of 256 MiB"), std::string::npos) << e.message();
    }
    std::filesystem::remove_all(dir);
}

TEST(SceneBudget, DefaultLimitIsThreeQuartersOfThePhysicalMemory) {
    const auto physical =
        std::uint64_t(::sysconf(_SC_PHYS_PAGES)) * std::uint64_t(::sysconf(_SC_PAGESIZE));
    const auto page = std::uint64_t(::sysconf(_SC_PAGESIZE));
    EXPECT_LE(defaultMemoryLimit(), physical / 4 * 3 + 4 * page);
    EXPECT_GE(defaultMemoryLimit(), physical / 4 * 3 - 4 * page);
    EXPECT_EQ(formatBytes(640), "640 bytes");
    EXPECT_EQ(formatBytes(1536), "1.5 KiB");
    EXPECT_EQ(formatBytes(3u << 20), "3.0 MiB");
    EXPECT_EQ(formatBytes(std::uint64_t(3) << 29), "1.5 GiB");
}

TEST(ValidateScene, SceneBuiltInCodeNeedsOneNormalAndUvPerVertex) {
    Scene scene = parse(validScene());
    Mesh& mesh = scene.objects[2].mesh;
    mesh.normals.pop_back();
    try {
        validateScene(scene, "built in code");
        ADD_FAILURE() << "a mesh with a missing normal was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), "built in code");
        EXPECT_EQ(e.location(), "/objects/2/mesh");
        EXPECT_EQ(e.message(), fmt::format("expected one normal and one uv per vertex: {} "
                                           "positions, {} normals, {} uvs",
                                           mesh.positions.size(), mesh.positions.size() - 1,
                                           mesh.positions.size()));
    }
}

TEST(ValidateScene, TriangleIndexBeyondTheVerticesIsRefused) {
    Scene scene = parse(validScene());
    Mesh& mesh = scene.objects[0].mesh;
    const auto n = unsigned(mesh.positions.size());
    mesh.triangles.back().y = n;  // one past the last vertex
    try {
        validateScene(scene, "built in code");
        ADD_FAILURE() << "an out-of-range vertex index was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/objects/0/mesh");
        EXPECT_EQ(e.message(), fmt::format("triangle {} indexes vertex {}, the mesh has {}",
                                           mesh.triangles.size() - 1, n, n));
    }
}

TEST(RenderLimits, AcceptTheirBoundsAndNameTheSettingOutsideThem) {
    EXPECT_NO_THROW(checkRenderLimits({1, 0, 0}));
    EXPECT_NO_THROW(checkRenderLimits({kMaxSpp, kMaxMirrorDepth, 64}));
    const auto message = [](const RenderLimits& limits) {
        try {
            checkRenderLimits(limits);
        } catch (const Error& e) {
            EXPECT_EQ(e.file(), "");
            return e.message();
        }
        return std::string("no error");
    };
    EXPECT_EQ(message({0, 1, 0}), "samples per pixel must be in 1..4096, got 0");
    EXPECT_EQ(message({kMaxSpp + 1, 1, 0}), "samples per pixel must be in 1..4096, got 4097");
    EXPECT_EQ(message({1, -1, 0}), "the mirror depth must be in 0..64, got -1");
    EXPECT_EQ(message({1, 65, 0}), "the mirror depth must be in 0..64, got 65");
    EXPECT_EQ(message({1, 1, -2}), "the thread count must be in 0..256, got -2");
    EXPECT_EQ(message({1, 1, 257}), "the thread count must be in 0..256, got 257");
    EXPECT_NO_THROW(checkRenderLimits({1, 1, kMaxThreads}));
}

TEST(RenderLimits, AFrameOverTheMemoryLimitIsRefusedWithItsEstimate) {
    // 1000 × 500 pixels of 64 bytes: 32,000,000 bytes = 30.5 MiB.
    EXPECT_NO_THROW(checkFrameMemory(1000, 500, 64, 32'000'000, "the frame"));
    try {
        checkFrameMemory(1000, 500, 64, 31'999'999, "the frame");
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(e.message().find("the frame of 1000×500 pixels need about 30.5 MiB"),
                  std::string::npos)
            << e.message();
        EXPECT_NE(e.message().find("over the memory limit of 31999999 bytes (30.5 MiB)"),
                  std::string::npos)
            << e.message();
    }
    // The largest frame, 16384² with 30 planes, does not overflow the arithmetic.
    EXPECT_THROW(checkFrameMemory(kMaxImageSide, kMaxImageSide, 240, 1ull << 30, "f"), Error);
}

TEST(SceneExpectationKeys, TopLevelTyposSuggestThem) {
    json j = validScene();
    j["expectation"] = json::array();
    expectError(j, "/expectation",
                "unknown key \"expectation\" in the scene (did you mean \"expectations\"?)");
    j = validScene();
    j["threshold"] = json::object();
    expectError(j, "/threshold",
                "unknown key \"threshold\" in the scene (did you mean \"thresholds\"?)");
}

TEST(SceneExpectationKeys, AreKeptUnreadWithTheirNumbersAsWritten) {
    // Values validate would refuse: the scenes library does not read them (their schema is
    // validate's), it keeps them, in the file's order, with the numbers as the file wrote them.
    const std::string text = R"({
      "camera": {"eye": [0, 2.5, -6], "target": [0, 0.8, 0.5], "width": 16, "height": 12},
      "objects": [{"mesh": {"type": "box", "size": [1.50, 1, 1]}}],
      "thresholds": {"fail": -1.50},
      "expect": {"naive": "nope", "stencil": "pass"}
    })";
    const Scene scene = parseScene(text, "v.json");
    ASSERT_NE(scene.expect, nullptr);
    EXPECT_EQ(scene.expect->file, "v.json");
    EXPECT_EQ(scene.expect->pointer, "");
    EXPECT_EQ(scene.expect->value.dump(),
              R"({"thresholds":{"fail":-1.5},"expect":{"naive":"nope","stencil":"pass"}})");
    // Only the excerpt's own numbers: not the mesh's 1.50.
    EXPECT_EQ(scene.expect->written, (WrittenNumbers{{"/thresholds/fail", "-1.50"}}));

    const Scene none = parse(validScene());
    ASSERT_NE(none.expect, nullptr);
    EXPECT_TRUE(none.expect->value.empty());
    EXPECT_TRUE(none.expect->written.empty());
}

TEST(SceneHash, IsFnv1a64) {
    // Published FNV-1a 64 test vectors.
    EXPECT_EQ(hashBytes(""), "cbf29ce484222325");
    EXPECT_EQ(hashBytes("a"), "af63dc4c8601ec8c");
    EXPECT_EQ(hashBytes("foobar"), "85944171f73967e8");
}

}  // namespace
}  // namespace stencilref::scenes
