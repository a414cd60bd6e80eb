// glTF export and import. The export is read back with a reader of this file's own (nlohmann's
// JSON, a base64 decoder and the GLB chunk layout written out below), not tinygltf, and must
// hold the scene's triangles; hand-written glTF files check the import and its errors.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <glm/gtc/constants.hpp>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "scenes/gltf.h"
#include "scenes/scenes.h"

namespace stencilref::scenes {
namespace {

using nlohmann::json;

std::filesystem::path scenePath(const std::string& name) {
    return std::filesystem::path(STENCILREF_SOURCE_DIR) / "scenes" / name;
}

std::filesystem::path scratch(const std::string& name) {
    const auto dir = std::filesystem::path(STENCILREF_TEST_OUTPUT_DIR) / "gltf_test";
    std::filesystem::create_directories(dir);
    return dir / name;
}

void writeFile(const std::filesystem::path& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << bytes;
}

/// RFC 4648 base64, the alphabet of data URIs.
std::string decodeBase64(const std::string& text) {
    const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    unsigned bits = 0;
    int count = 0;
    for (const char c : text) {
        if (c == '=') break;
        const std::size_t v = alphabet.find(c);
        if (v == std::string::npos) continue;
        bits = (bits << 6) | unsigned(v);
        count += 6;
        if (count >= 8) {
            count -= 8;
            out += char((bits >> count) & 0xff);
        }
    }
    return out;
}

std::uint32_t readU32(const std::string& bytes, std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;  // little-endian, as this test's machines are
}

/// A glTF file read by hand: its JSON and its first buffer's bytes.
struct Gltf {
    json doc;
    std::string bin;

    /// The floats of accessor `a`, tightly packed (what export writes).
    std::vector<float> floats(int a) const {
        const json& acc = doc["accessors"][a];
        EXPECT_EQ(acc["componentType"], 5126);
        const json& view = doc["bufferViews"][acc["bufferView"].get<int>()];
        const std::size_t components = acc["type"] == "VEC3" ? 3 : acc["type"] == "VEC2" ? 2 : 1;
        std::vector<float> out(acc["count"].get<std::size_t>() * components);
        std::memcpy(out.data(),
                    bin.data() + view.value("byteOffset", 0) + acc.value("byteOffset", 0),
                    out.size() * sizeof(float));
        return out;
    }
    std::vector<std::uint32_t> indices(int a) const {
        const json& acc = doc["accessors"][a];
        EXPECT_EQ(acc["componentType"], 5125);
        const json& view = doc["bufferViews"][acc["bufferView"].get<int>()];
        std::vector<std::uint32_t> out(acc["count"].get<std::size_t>());
        std::memcpy(out.data(),
                    bin.data() + view.value("byteOffset", 0) + acc.value("byteOffset", 0),
                    out.size() * sizeof(std::uint32_t));
        return out;
    }
};

Gltf readGltf(const std::string& bytes) {
    Gltf g;
    if (bytes.compare(0, 4, "glTF") == 0) {
        // GLB: 12-byte header, then chunks of (length, type, data): JSON first, then BIN.
        EXPECT_EQ(readU32(bytes, 4), 2u);
        EXPECT_EQ(readU32(bytes, 8), bytes.size());
        const std::uint32_t jsonLength = readU32(bytes, 12);
        EXPECT_EQ(readU32(bytes, 16), 0x4E4F534Au);  // "JSON"
        g.doc = json::parse(bytes.substr(20, jsonLength));
        const std::size_t bin = 20 + jsonLength;
        EXPECT_EQ(readU32(bytes, bin + 4), 0x004E4942u);  // "BIN\0"
        g.bin = bytes.substr(bin + 8, readU32(bytes, bin));
    } else {
        g.doc = json::parse(bytes);
        const std::string uri = g.doc["buffers"][0]["uri"];
        const std::string prefix = "data:application/octet-stream;base64,";
        EXPECT_EQ(uri.compare(0, prefix.size(), prefix), 0);
        g.bin = decodeBase64(uri.substr(prefix.size()));
    }
    EXPECT_EQ(g.bin.size(), g.doc["buffers"][0]["byteLength"].get<std::size_t>());
    return g;
}

/// Every object's triangles, corner positions in order, as the export holds them.
void expectSameTriangles(const Scene& scene, const Gltf& g) {
    ASSERT_EQ(g.doc["meshes"].size(), scene.objects.size());
    std::size_t total = 0;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Mesh& mesh = scene.objects[i].mesh;
        const json& primitive = g.doc["meshes"][i]["primitives"][0];
        EXPECT_EQ(primitive.value("mode", 4), 4);
        const std::vector<float> positions = g.floats(primitive["attributes"]["POSITION"]);
        const std::vector<float> uvs = g.floats(primitive["attributes"]["TEXCOORD_0"]);
        const std::vector<std::uint32_t> indices = g.indices(primitive["indices"]);
        ASSERT_EQ(indices.size(), 3 * mesh.triangleCount()) << scene.objects[i].name;
        total += indices.size() / 3;
        for (std::size_t t = 0; t < mesh.triangleCount(); ++t)
            for (int k = 0; k < 3; ++k) {
                const glm::vec3& want = mesh.positions[mesh.triangles[t][k]];
                const std::size_t v = indices[3 * t + std::size_t(k)];
                for (int c = 0; c < 3; ++c)
                    ASSERT_NEAR(positions[3 * v + std::size_t(c)], want[c],
                                1e-6f * (1.0f + std::abs(want[c])))
                        << scene.objects[i].name << " triangle " << t;
                // glTF's v runs down the image: the scene's v turned over.
                const glm::vec2& uv = mesh.uvs[mesh.triangles[t][k]];
                ASSERT_NEAR(uvs[2 * v], uv.x, 1e-6f);
                ASSERT_NEAR(uvs[2 * v + 1], 1.0f - uv.y, 1e-6f * (1.0f + std::abs(uv.y)));
            }
    }
    EXPECT_EQ(total, scene.triangleCount());
}

TEST(GltfExport, BinaryHoldsTheTrianglesTheRenderersDrawTeapotIncluded) {
    const Scene scene = loadScene(scenePath("teapot.json"));
    const Gltf g = readGltf(exportScene(scene, ExportFormat::Glb));
    expectSameTriangles(scene, g);
}

TEST(GltfExport, TextHoldsTheDemoWithItsCameraLightsRolesAndTextures) {
    const Scene scene = loadScene(scenePath("demo.json"));
    const Gltf g = readGltf(exportScene(scene, ExportFormat::Gltf));
    expectSameTriangles(scene, g);

    // The camera: demo.json's 50° vertical fov at 640 × 480.
    const json& camera = g.doc["cameras"][0];
    EXPECT_EQ(camera["type"], "perspective");
    EXPECT_NEAR(camera["perspective"]["yfov"].get<double>(), 50.0 * glm::pi<double>() / 180.0,
                1e-6);
    EXPECT_DOUBLE_EQ(camera["perspective"]["aspectRatio"].get<double>(), 640.0 / 480.0);
    EXPECT_NEAR(camera["perspective"]["znear"].get<double>(), 0.05, 1e-7);
    EXPECT_NEAR(camera["perspective"]["zfar"].get<double>(), 1000.0, 1e-4);
    // Its node's translation (the matrix's last column) is the eye, (0, 2.5, -6).
    const json& node =
        g.doc["nodes"][g.doc["scenes"][0]["extras"]["stencilref"]["cameraNode"].get<int>()];
    EXPECT_NEAR(node["matrix"][12].get<double>(), 0.0, 1e-6);
    EXPECT_NEAR(node["matrix"][13].get<double>(), 2.5, 1e-6);
    EXPECT_NEAR(node["matrix"][14].get<double>(), -6.0, 1e-6);

    // The light through KHR_lights_punctual, at (2.5, 6, -3).
    EXPECT_NE(std::find(g.doc["extensionsUsed"].begin(), g.doc["extensionsUsed"].end(),
                        "KHR_lights_punctual"),
              g.doc["extensionsUsed"].end());
    const json& lights = g.doc["extensions"]["KHR_lights_punctual"]["lights"];
    ASSERT_EQ(lights.size(), 1u);
    EXPECT_EQ(lights[0]["type"], "point");
    bool placed = false;
    for (const json& n : g.doc["nodes"])
        if (n.contains("extensions") && n["extensions"].contains("KHR_lights_punctual")) {
            EXPECT_EQ(n["translation"], json::parse("[2.5, 6.0, -3.0]"));
            placed = true;
        }
    EXPECT_TRUE(placed);

    // Roles: ground receiver, mirror at 0.9, crate caster; the shadow's alpha 0.5; CornflowerBlue.
    const auto role = [&](int i) { return g.doc["nodes"][i]["extras"]["stencilref"]; };
    EXPECT_EQ(role(0)["receiver"], true);
    EXPECT_EQ(role(1)["mirror"], true);
    EXPECT_NEAR(role(1)["reflectance"].get<double>(), 0.9, 1e-7);
    EXPECT_EQ(role(2)["castsShadow"], true);
    EXPECT_EQ(role(2)["objectId"], 3);
    const json& extras = g.doc["scenes"][0]["extras"]["stencilref"];
    EXPECT_NEAR(extras["shadow"]["alpha"].get<double>(), 0.5, 0.0);
    EXPECT_EQ(extras["background8"], json::parse("[100, 149, 237]"));

    // grass: bilinear + repeat; crate: bilinear + clamp; both PNG images in the buffer.
    const json& materials = g.doc["materials"];
    const auto sampler = [&](const std::string& name) {
        for (const json& m : materials)
            if (m["name"] == name) {
                const int t = m["pbrMetallicRoughness"]["baseColorTexture"]["index"];
                return g.doc["samplers"][g.doc["textures"][t]["sampler"].get<int>()];
            }
        return json();
    };
    EXPECT_EQ(sampler("grass")["wrapS"], 10497);
    EXPECT_EQ(sampler("grass")["magFilter"], 9729);
    EXPECT_EQ(sampler("crate")["wrapT"], 33071);
    for (const json& image : g.doc["images"]) {
        EXPECT_EQ(image["mimeType"], "image/png");
        const json& view = g.doc["bufferViews"][image["bufferView"].get<int>()];
        EXPECT_EQ(g.bin.substr(view.value("byteOffset", 0), 8), "\x89PNG\r\n\x1a\n");
    }
}

TEST(GltfExport, ObjHoldsEveryTriangle) {
    const Scene scene = loadScene(scenePath("demo.json"));
    const std::string text = exportScene(scene, ExportFormat::Obj);
    std::size_t faces = 0;
    std::size_t vertices = 0;
    for (std::size_t at = 0; at < text.size();) {
        const std::size_t end = text.find('\n', at);
        if (text.compare(at, 2, "f ") == 0) ++faces;
        if (text.compare(at, 2, "v ") == 0) ++vertices;
        at = end + 1;
    }
    EXPECT_EQ(faces, scene.triangleCount());
    std::size_t sceneVertices = 0;
    for (const Object& o : scene.objects) sceneVertices += o.mesh.vertexCount();
    EXPECT_EQ(vertices, sceneVertices);
}

TEST(GltfExport, FormatComesFromTheExtension) {
    EXPECT_EQ(exportFormatFor("a/b.GLB"), ExportFormat::Glb);
    EXPECT_EQ(exportFormatFor("b.gltf"), ExportFormat::Gltf);
    EXPECT_EQ(exportFormatFor("b.obj"), ExportFormat::Obj);
    EXPECT_THROW(exportFormatFor("b.fbx"), Error);
}

/// A hand-written glTF: one quad, two triangles, TEXCOORD_0 in glTF's convention.
std::string quadGltf(const std::string& meshExtra = "", int mode = 4, int lastIndex = 3) {
    // Positions (0,0,0) (1,0,0) (1,1,0) (0,1,0); uvs (0,1) (1,1) (1,0) (0,0) (v down);
    // indices 0 1 2 0 2 3.
    std::vector<float> floats = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 1, 1, 1, 1, 0, 0, 0};
    std::vector<std::uint16_t> indices = {0, 1, 2, 0, 2, std::uint16_t(lastIndex)};
    std::string bin(reinterpret_cast<const char*>(floats.data()), floats.size() * 4);
    bin.append(reinterpret_cast<const char*>(indices.data()), indices.size() * 2);
    std::string b64;
    const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (std::size_t i = 0; i < bin.size(); i += 3) {
        unsigned v = unsigned(std::uint8_t(bin[i])) << 16;
        if (i + 1 < bin.size()) v |= unsigned(std::uint8_t(bin[i + 1])) << 8;
        if (i + 2 < bin.size()) v |= unsigned(std::uint8_t(bin[i + 2]));
        b64 += alphabet[(v >> 18) & 63];
        b64 += alphabet[(v >> 12) & 63];
        b64 += i + 1 < bin.size() ? alphabet[(v >> 6) & 63] : '=';
        b64 += i + 2 < bin.size() ? alphabet[v & 63] : '=';
    }
    return fmt::format(
        R"({{"asset": {{"version": "2.0"}},
  "buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{}"}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 48}},
                  {{"buffer": 0, "byteOffset": 48, "byteLength": 32}},
                  {{"buffer": 0, "byteOffset": 80, "byteLength": 12}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                  "min": [0, 0, 0], "max": [1, 1, 0]}},
                 {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"}},
                 {{"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}}],
  "meshes": [{{"name": "quad", "primitives": [{{"mode": {},
      "attributes": {{"POSITION": 0, "TEXCOORD_0": 1}}, "indices": 2}}]}}{}]}})",
        bin.size(), b64, mode, meshExtra);
}

TEST(GltfImport, ReadsAHandWrittenQuadWithFaceNormalsAndTheScenesUvConvention) {
    const auto path = scratch("quad.gltf");
    writeFile(path, quadGltf());
    const Mesh mesh = loadGltfMesh(path, {}, "scene.json", "/objects/0/mesh/file");
    ASSERT_EQ(mesh.triangleCount(), 2u);
    EXPECT_EQ(mesh.triangles[1], glm::uvec3(0, 2, 3));
    EXPECT_EQ(mesh.positions[2], glm::vec3(1, 1, 0));
    // Counter-clockwise seen from +z: the face normal is +z.
    EXPECT_EQ(mesh.normals[0], glm::vec3(0, 0, 1));
    // glTF (0, 1) is the image's bottom-left: the scene's (0, 0).
    EXPECT_EQ(mesh.uvs[0], glm::vec2(0, 0));
    EXPECT_EQ(mesh.uvs[2], glm::vec2(1, 1));
}

void expectImportError(const std::string& gltf, const GltfMeshSelector& selector,
                       const std::string& expected) {
    const auto path = scratch("bad.gltf");
    writeFile(path, gltf);
    try {
        loadGltfMesh(path, selector, "scene.json", "/objects/0/mesh/file");
        ADD_FAILURE() << "no error; expected " << expected;
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), "scene.json");
        EXPECT_EQ(e.location(), "/objects/0/mesh/file");
        EXPECT_NE(e.message().find(expected), std::string::npos) << e.message();
    }
}

TEST(GltfImport, BadFilesAreLocatedErrors) {
    expectImportError("{\"asset\": ", {}, "cannot parse");
    expectImportError(quadGltf(), {"lid"}, "no mesh named \"lid\" (meshes: \"quad\")");
    expectImportError(quadGltf(R"(, {"name": "other", "primitives": []})"), {},
                      "holds 2 meshes; name one");
    expectImportError(quadGltf("", 1), {}, "only triangles");
    expectImportError(quadGltf("", 4, 7), {}, "index 7 of 4 vertices");
    try {
        loadGltfMesh(scratch("missing.glb"), {}, "scene.json", "/objects/1/mesh/file");
        ADD_FAILURE();
    } catch (const Error& e) {
        EXPECT_NE(e.message().find("no such file"), std::string::npos);
    }
}

TEST(GltfImport, SceneFilesTakeGltfMeshesAndReportBadOnesAtTheirKey) {
    const auto quad = scratch("scene-quad.gltf");
    writeFile(quad, quadGltf());
    const std::string scene =
        R"({"format": 1, "camera": {"eye": [0, 0, -5], "target": [0, 0, 0]}, "objects": [
        {"name": "q", "mesh": {"type": "gltf", "file": "scene-quad.gltf", "mesh": "quad"},
         "transform": {"translate": [0, 0, 2]}}]})";
    const Scene s = parseScene(scene, scratch("scene.json"));
    ASSERT_EQ(s.objects.size(), 1u);
    EXPECT_EQ(s.objects[0].mesh.positions[2], glm::vec3(1, 1, 2));  // the transform applies
    try {
        parseScene(
            R"({"format": 1, "camera": {"eye": [0, 0, -5], "target": [0, 0, 0]}, "objects": [{"mesh": {"type": "gltf", "file": "nope.glb"}}]})",
            scratch("scene.json"));
        ADD_FAILURE();
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/objects/0/mesh/file");
    }
    try {
        parseScene(
            R"({"format": 1, "camera": {"eye": [0, 0, -5], "target": [0, 0, 0]}, "objects": [{"mesh": {"type": "gltf"}}]})",
            scratch("scene.json"));
        ADD_FAILURE();
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/objects/0/mesh");
        EXPECT_NE(e.message().find("needs a \"file\""), std::string::npos);
    }
}

TEST(GltfImport, AnExportReadsBackAsTheScenesOwnFloats) {
    const Scene scene = loadScene(scenePath("demo.json"));
    const auto path = scratch("demo.glb");
    writeFile(path, exportScene(scene, ExportFormat::Glb));
    for (const Object& o : scene.objects) {
        const Mesh mesh = loadGltfMesh(path, {o.name}, "scene.json", "/p");
        EXPECT_EQ(mesh.positions, o.mesh.positions);
        EXPECT_EQ(mesh.normals, o.mesh.normals);
        EXPECT_EQ(mesh.uvs, o.mesh.uvs);
        EXPECT_EQ(mesh.triangles, o.mesh.triangles);
    }
}

}  // namespace
}  // namespace stencilref::scenes
