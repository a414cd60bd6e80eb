// The scene format (scenes/README.md): JSON → validated Scene. Every error names the file and the
// JSON pointer of the offending value, says what was expected and shows what was given.

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "core/error.h"
#include "core/image.h"
#include "core/json.h"
#include "core/suggest.h"
#include "scenes/gltf.h"
#include "scenes/limits.h"
#include "scenes/meshes.h"
#include "scenes/scenes.h"

namespace stencilref::scenes {
namespace {

using json = Json;

/// Reads values out of the document (JsonReader), counting the memory of what they build and
/// recording the files they name.
class Reader : public JsonReader {
public:
    Reader(std::string file, std::uint64_t memoryLimit, WrittenNumbers written)
        : JsonReader(std::move(file), std::move(written)), m_budget(memoryLimit) {}

    /// Reserves the estimated memory of what is about to be built (MemoryBudget::reserve).
    void reserve(std::uint64_t bytes, const std::string& pointer, const std::string& what) const {
        m_budget.reserve(bytes, file(), pointer, what);
    }

    /// An array of exactly n numbers in [lo, hi], described as `expected` in errors.
    std::vector<double> numbers(const json& value, const std::string& pointer, std::size_t n,
                                double lo, double hi, const std::string& expected,
                                bool nonZero = false) const {
        const std::string full = fmt::format("expected {} {}", n, expected);
        if (!value.is_array() || value.size() != n)
            fail(pointer, fmt::format("{}, got {}", full, shown(value, pointer)));
        std::vector<double> out;
        for (const json& e : value) {
            if (!e.is_number())
                fail(pointer, fmt::format("{}, got {}", full, shown(value, pointer)));
            const double x = e.get<double>();
            if (!std::isfinite(x) || x < lo || x > hi || (nonZero && x == 0.0))
                fail(pointer, fmt::format("{}, got {}", full, shown(value, pointer)));
            out.push_back(x);
        }
        return out;
    }

    glm::vec3 vec3(const json& value, const std::string& pointer, double lo, double hi,
                   const std::string& expected, bool nonZero = false) const {
        const auto v = numbers(value, pointer, 3, lo, hi, expected, nonZero);
        return {float(v[0]), float(v[1]), float(v[2])};
    }

    glm::vec3 point(const json& value, const std::string& pointer) const {
        return vec3(value, pointer, -kMaxCoordinate, kMaxCoordinate,
                    "numbers of magnitude at most " + formatNumber(kMaxCoordinate));
    }

    glm::vec3 colour(const json& value, const std::string& pointer) const {
        return vec3(
            value, pointer, 0.0, kMaxColour,
            fmt::format("non-negative numbers at most {} (linear RGB)", formatNumber(kMaxColour)));
    }

    std::string enumeration(const json& value, const std::string& pointer,
                            const std::vector<std::string>& valid, const std::string& what) const {
        if (!value.is_string())
            fail(pointer, fmt::format("expected a {} ({}), got {}", what, quotedList(valid),
                                      shown(value, pointer)));
        const std::string s = value.get<std::string>();
        if (std::find(valid.begin(), valid.end(), s) == valid.end())
            fail(pointer, fmt::format("unknown {} \"{}\" (valid: {})", what, s, quotedList(valid)));
        return s;
    }

    /// Records a file the scene reads besides itself (a texture, an OBJ mesh).
    void uses(const std::filesystem::path& path) const { m_files.push_back(path); }
    const std::vector<std::filesystem::path>& files() const { return m_files; }

private:
    mutable MemoryBudget m_budget;  ///< what the scene read so far takes
    mutable std::vector<std::filesystem::path> m_files;
};

Camera readCamera(const Reader& r, const json& j) {
    const std::string p = "/camera";
    r.object(j, p, {"eye", "target", "up", "fov_y_deg", "near", "far", "width", "height"},
             "the camera");
    if (!j.contains("eye")) r.fail(p, "the camera needs an \"eye\" position");
    if (!j.contains("target")) r.fail(p, "the camera needs a \"target\" position");
    Camera c;
    c.eye = r.point(j["eye"], jsonPointer(p, "eye"));
    c.target = r.point(j["target"], jsonPointer(p, "target"));
    if (j.contains("up")) c.up = r.point(j["up"], jsonPointer(p, "up"));
    // The renderers hold the camera in single precision: a value that rounds to a refused one
    // there is refused too, saying so, and every message quotes the numbers as written.
    double fovValue = c.fovYDeg;
    if (j.contains("fov_y_deg")) {
        const std::string q = jsonPointer(p, "fov_y_deg");
        const std::string expected = "a number of degrees in [1e-6, 180)";
        const double fov = r.number(j["fov_y_deg"], q, 1e-6, 180.0, expected);
        fovValue = fov;
        c.fovYDeg = float(fov);
        if (!(c.fovYDeg < 180.0f))
            r.fail(q, fmt::format("expected {}, got {}{}", expected, r.shown(j["fov_y_deg"], q),
                                  fov < 180.0 ? ", which is 180 in single precision" : ""));
    }
    double nearValue = c.nearClip, farValue = c.farClip;
    if (j.contains("near")) {
        nearValue = r.number(j["near"], jsonPointer(p, "near"), 1e-9, kMaxCoordinate,
                             fmt::format("a number in [1e-9, {}]", formatNumber(kMaxCoordinate)));
        c.nearClip = float(nearValue);
    }
    if (j.contains("far")) {
        farValue = r.number(j["far"], jsonPointer(p, "far"), 1e-9, 1e9, "a number in [1e-9, 1e9]");
        c.farClip = float(farValue);
    }
    if (j.contains("width"))
        c.width = r.integer(j["width"], jsonPointer(p, "width"), 1, kMaxImageSide);
    if (j.contains("height"))
        c.height = r.integer(j["height"], jsonPointer(p, "height"), 1, kMaxImageSide);
    if (!(c.farClip > c.nearClip)) {
        // Two numbers that differ as written but not in single precision: said so.
        const bool rounded = farValue > nearValue;
        if (!j.contains("far"))
            r.fail(jsonPointer(p, "near"),
                   fmt::format("expected a number less than far (the default {}), got {}{}",
                               formatNumber(c.farClip), r.shown(j["near"], jsonPointer(p, "near")),
                               rounded ? ", the same number as far in single precision" : ""));
        r.fail(jsonPointer(p, "far"),
               fmt::format("expected a number greater than near ({}), got {}{}",
                           j.contains("near") ? r.shown(j["near"], jsonPointer(p, "near"))
                                              : "the default " + formatNumber(c.nearClip),
                           r.shown(j["far"], jsonPointer(p, "far")),
                           rounded ? ", the same number as near in single precision" : ""));
    }
    // The ratio is blamed on the key the file gives (far when it gives both); the values are
    // the file's, not their float roundings.
    if (const auto problem = farNearRatioProblem(nearValue, farValue))
        r.fail(jsonPointer(p, j.contains("far") || !j.contains("near") ? "far" : "near"), *problem);
    // The pixel's angle is blamed on the field of view unless the file gives only the height.
    if (const auto problem = pixelAngleProblem(fovValue, c.height))
        r.fail(jsonPointer(
                   p, j.contains("fov_y_deg") || !j.contains("height") ? "fov_y_deg" : "height"),
               *problem);
    return c;
}

Light readLight(const Reader& r, const json& j, const std::string& p) {
    if (!j.is_object())
        r.fail(p, fmt::format("expected a light (a JSON object), got {}", r.shown(j, p)));
    if (!j.contains("type")) r.fail(p, "a light needs a \"type\" (\"point\" or \"directional\")");
    Light l;
    const std::string type =
        r.enumeration(j["type"], jsonPointer(p, "type"), {"point", "directional"}, "light type");
    if (type == "point") {
        r.object(j, p, {"type", "position", "color"}, "a point light");
        if (!j.contains("position")) r.fail(p, "a point light needs a \"position\"");
        l.type = LightType::Point;
        l.position = r.point(j["position"], jsonPointer(p, "position"));
    } else {
        r.object(j, p, {"type", "direction", "color"}, "a directional light");
        if (!j.contains("direction"))
            r.fail(p, "a directional light needs a \"direction\" (the way its light travels)");
        l.type = LightType::Directional;
        const glm::vec3 d = r.point(j["direction"], jsonPointer(p, "direction"));
        if (!(glm::length(d) > 1e-6f))
            r.fail(jsonPointer(p, "direction"),
                   fmt::format("expected a vector longer than 1e-6, got {}",
                               r.shown(j["direction"], jsonPointer(p, "direction"))));
        l.direction = glm::normalize(d);
    }
    if (j.contains("color")) l.color = r.colour(j["color"], jsonPointer(p, "color"));
    return l;
}

/// Loads textures once per path, so materials sharing one file share its texels.
class TextureCache {
public:
    std::shared_ptr<const Texture> get(const std::filesystem::path& path, const Reader& r,
                                       const std::string& pointer) {
        const std::string key = path.lexically_normal().string();
        if (auto it = m_textures.find(key); it != m_textures.end()) return it->second;
        r.uses(path);
        // Decoding takes one float plane per channel of the file (at least R, G, B, A) and then
        // the RGB texels: 28 bytes a pixel for an RGBA file, 4 more per further channel.
        // (A file that cannot be read is loadTexture's to report.)
        std::error_code ec;
        if (std::filesystem::is_regular_file(path, ec)) {
            ImageHeader header;
            try {
                header = readImageHeader(path, "texture");
            } catch (const Error& e) {
                r.fail(pointer, fmt::format("{}: {}", e.file(), e.message()));
            }
            const std::uint64_t planes = std::uint64_t(std::max(header.channels, 4));
            r.reserve(std::uint64_t(std::max(header.width, 0)) *
                          std::uint64_t(std::max(header.height, 0)) * (4u * planes + 12u),
                      pointer, fmt::format("the {}×{} texture", header.width, header.height));
        }
        std::shared_ptr<const Texture> texture;
        try {
            texture = std::make_shared<const Texture>(loadTexture(path));
        } catch (const Error& e) {
            r.fail(pointer, fmt::format("{}: {}", e.file(), e.message()));
        }
        m_textures.emplace(key, texture);
        return texture;
    }

private:
    std::map<std::string, std::shared_ptr<const Texture>> m_textures;
};

Material readMaterial(const Reader& r, const json& j, const std::string& name, const std::string& p,
                      const std::filesystem::path& base, TextureCache& cache) {
    r.object(j, p, {"albedo", "texture", "filter", "wrap"}, "a material");
    Material m;
    m.name = name;
    if (j.contains("texture")) {
        const std::string file = r.string(j["texture"], jsonPointer(p, "texture"));
        m.texture = cache.get(base / file, r, jsonPointer(p, "texture"));
        m.albedo = glm::vec3(1.0f);  // textured: the texture is the colour unless tinted
    }
    if (j.contains("albedo")) m.albedo = r.colour(j["albedo"], jsonPointer(p, "albedo"));
    if (j.contains("filter"))
        m.filter = r.enumeration(j["filter"], jsonPointer(p, "filter"), {"nearest", "bilinear"},
                                 "filter") == "nearest"
                       ? Filter::Nearest
                       : Filter::Bilinear;
    if (j.contains("wrap"))
        m.wrap = r.enumeration(j["wrap"], jsonPointer(p, "wrap"), {"repeat", "clamp"},
                               "wrap mode") == "repeat"
                     ? Wrap::Repeat
                     : Wrap::Clamp;
    return m;
}

/// Refuses a mesh with a coordinate beyond kMaxCoordinate, naming the key that put it there.
void checkMagnitude(const Reader& r, const Mesh& mesh, const std::string& pointer,
                    const char* what) {
    float largest = 0.0f;
    for (const glm::vec3& v : mesh.positions)
        largest = std::max({largest, std::abs(v.x), std::abs(v.y), std::abs(v.z)});
    if (!(largest <= float(kMaxCoordinate)))
        r.fail(pointer, fmt::format("{} reach a coordinate of magnitude {}; at most {} is allowed",
                                    what, formatNumber(largest), formatNumber(kMaxCoordinate)));
}

/// Reserves a mesh of `vertices` and `triangles` about to be built: twice, as the object-space
/// mesh and its world-space copy exist at once.
void reserveMesh(const Reader& r, const std::string& pointer, const char* what,
                 std::uint64_t vertices, std::uint64_t triangles) {
    r.reserve(2 * (vertices * kBytesPerVertex + triangles * kBytesPerTriangle), pointer,
              fmt::format("{} ({} vertices, {} triangles)", what, vertices, triangles));
}

/// Reads and checks a mesh's description and reserves its memory; returns what builds it, so
/// that every mesh of the scene is checked and reserved before the first is built.
std::function<Mesh()> readMesh(const Reader& r, const json& j, const std::string& p,
                               const std::filesystem::path& base) {
    if (!j.is_object())
        r.fail(p, fmt::format("expected a mesh (a JSON object), got {}", r.shown(j, p)));
    if (!j.contains("type"))
        r.fail(p,
               "a mesh needs a \"type\" (\"box\", \"quad\", \"grid\", \"sphere\", \"teapot\", "
               "\"obj\" or \"gltf\")");
    const std::string type =
        r.enumeration(j["type"], jsonPointer(p, "type"),
                      {"box", "quad", "grid", "sphere", "teapot", "obj", "gltf"}, "mesh type");
    const std::string sizeText = "positive numbers at most " + formatNumber(kMaxCoordinate);
    auto size2 = [&](const json& v, const std::string& q) {
        const auto s = r.numbers(v, q, 2, 0.0, kMaxCoordinate, sizeText, true);
        return glm::vec2(float(s[0]), float(s[1]));
    };
    if (type == "box") {
        r.object(j, p, {"type", "size"}, "a box mesh");
        glm::vec3 size(1.0f);
        if (j.contains("size"))
            size = r.vec3(j["size"], jsonPointer(p, "size"), 0.0, kMaxCoordinate, sizeText, true);
        return [size] { return makeBox(size); };
    }
    if (type == "quad") {
        r.object(j, p, {"type", "size"}, "a quad mesh");
        const glm::vec2 size =
            j.contains("size") ? size2(j["size"], jsonPointer(p, "size")) : glm::vec2(1.0f);
        return [size] { return makeQuad(size); };
    }
    if (type == "grid") {
        r.object(j, p, {"type", "size", "divisions"}, "a grid mesh");
        glm::ivec2 divisions(1);
        if (j.contains("divisions")) {
            const json& d = j["divisions"];
            const std::string q = jsonPointer(p, "divisions");
            if (!d.is_array() || d.size() != 2)
                r.fail(q, fmt::format("expected 2 integers in 1..{}, got {}", kMaxDivisions,
                                      r.shown(d, q)));
            divisions = {r.integer(d[0], q + "/0", 1, kMaxDivisions),
                         r.integer(d[1], q + "/1", 1, kMaxDivisions)};
        }
        reserveMesh(r, p, "the grid",
                    std::uint64_t(divisions.x + 1) * std::uint64_t(divisions.y + 1),
                    2 * std::uint64_t(divisions.x) * std::uint64_t(divisions.y));
        const glm::vec2 size =
            j.contains("size") ? size2(j["size"], jsonPointer(p, "size")) : glm::vec2(1.0f);
        return [size, divisions] { return makeGrid(size, divisions); };
    }
    if (type == "sphere") {
        r.object(j, p, {"type", "radius", "segments"}, "a sphere mesh");
        float radius = 1.0f;
        int segments = 32;
        if (j.contains("radius"))
            radius = float(
                r.number(j["radius"], jsonPointer(p, "radius"), 1e-9, kMaxCoordinate,
                         fmt::format("a number in [1e-9, {}]", formatNumber(kMaxCoordinate))));
        if (j.contains("segments"))
            segments = r.integer(j["segments"], jsonPointer(p, "segments"), 3, kMaxDivisions);
        const auto s = std::uint64_t(segments);
        reserveMesh(r, p, "the sphere", (s + 1) * (s / 2 + 1), 2 * s * (s / 2 + 1));
        return [radius, segments] { return makeSphere(radius, segments); };
    }
    if (type == "teapot") {
        r.object(j, p, {"type", "subdivisions"}, "a teapot mesh");
        int subdivisions = 8;
        if (j.contains("subdivisions"))
            subdivisions = r.integer(j["subdivisions"], jsonPointer(p, "subdivisions"), 1, 256);
        const auto n = std::uint64_t(subdivisions);
        reserveMesh(r, p, "the teapot", 32 * (n + 1) * (n + 1), 32 * 2 * n * n);
        return [subdivisions] { return makeTeapot(subdivisions); };
    }
    if (type == "gltf") {
        r.object(j, p, {"type", "file", "mesh"}, "a gltf mesh");
        if (!j.contains("file"))
            r.fail(p, "a gltf mesh needs a \"file\" (.gltf or .glb, relative to the scene file)");
        const std::filesystem::path file = base / r.string(j["file"], jsonPointer(p, "file"));
        GltfMeshSelector selector;
        if (j.contains("mesh")) selector.name = r.string(j["mesh"], jsonPointer(p, "mesh"));
        r.uses(file);
        // The file, tinygltf's copy of it and the mesh: within 8 bytes per byte of the file.
        std::error_code ec;
        const std::uintmax_t fileBytes = std::filesystem::file_size(file, ec);
        if (!ec) r.reserve(8 * std::uint64_t(fileBytes), jsonPointer(p, "file"), "the glTF mesh");
        return [file, selector, sceneFile = r.file(), pointer = jsonPointer(p, "file")] {
            return loadGltfMesh(file, selector, sceneFile, pointer);
        };
    }
    r.object(j, p, {"type", "path"}, "an obj mesh");
    if (!j.contains("path")) r.fail(p, "an obj mesh needs a \"path\" (relative to the scene file)");
    const std::filesystem::path obj = base / r.string(j["path"], jsonPointer(p, "path"));
    r.uses(obj);
    // The text, tinyobjloader's arrays and the mesh: well within 16 bytes per byte of the file
    // (a vertex line of ~30 bytes becomes 12 + 32 + 32 bytes).
    std::error_code ec;
    const std::uintmax_t fileBytes = std::filesystem::file_size(obj, ec);
    if (!ec) r.reserve(16 * std::uint64_t(fileBytes), jsonPointer(p, "path"), "the OBJ mesh");
    return [obj, file = r.file(), pointer = jsonPointer(p, "path")] {
        return loadObj(obj, file, pointer);
    };
}

Transform readTransform(const Reader& r, const json& j, const std::string& p) {
    r.object(j, p, {"scale", "rotate_deg", "translate"}, "a transform");
    Transform t;
    if (j.contains("scale")) {
        t.scale =
            r.vec3(j["scale"], jsonPointer(p, "scale"), -kMaxCoordinate, kMaxCoordinate,
                   "non-zero numbers of magnitude at most " + formatNumber(kMaxCoordinate), true);
        for (int i = 0; i < 3; ++i)
            if (std::abs(t.scale[i]) < 1e-6f)
                r.fail(jsonPointer(p, "scale"),
                       fmt::format("expected 3 numbers of magnitude at least 1e-6, got {}",
                                   r.shown(j["scale"], jsonPointer(p, "scale"))));
    }
    if (j.contains("rotate_deg"))
        t.rotateDeg = r.vec3(j["rotate_deg"], jsonPointer(p, "rotate_deg"), -1e5, 1e5,
                             "angles in degrees of magnitude at most 1e5");
    if (j.contains("translate")) t.translate = r.point(j["translate"], jsonPointer(p, "translate"));
    return t;
}

/// An object read and checked, its mesh not built yet.
struct PendingObject {
    Object object;
    std::function<Mesh()> buildMesh;
    Transform transform;
    std::string pointer;
    bool hasTransform = false;
    /// A glTF mesh without a transform is taken as stored (world space, as `export` writes it),
    /// so that a re-imported export has the scene's own floats.
    bool asStored = false;
};

PendingObject readObject(const Reader& r, const json& j, std::size_t index,
                         const std::filesystem::path& base,
                         const std::map<std::string, int>& materials) {
    const std::string p = jsonPointer("/objects", index);
    r.object(j, p, {"name", "mesh", "material", "transform", "mirror", "receiver", "casts_shadow"},
             "an object");
    Object o;
    o.name = j.contains("name") ? r.string(j["name"], jsonPointer(p, "name"))
                                : fmt::format("object{}", index);
    if (!j.contains("mesh")) r.fail(p, "an object needs a \"mesh\"");
    if (j.contains("material")) {
        const std::string name = r.string(j["material"], jsonPointer(p, "material"));
        auto it = materials.find(name);
        if (it == materials.end()) {
            std::vector<std::string> names;
            for (const auto& [n, unused] : materials) names.push_back(n);
            r.fail(jsonPointer(p, "material"),
                   fmt::format("undefined material \"{}\" (defined: {})", name, quotedList(names)));
        }
        o.material = it->second;
    }
    if (j.contains("mirror")) {
        const json& m = j["mirror"];
        const std::string q = jsonPointer(p, "mirror");
        if (m.is_boolean()) {
            o.mirror = m.get<bool>();
        } else {
            r.object(m, q, {"reflectance"}, "a mirror (true, false or {\"reflectance\": r})");
            o.mirror = true;
            if (m.contains("reflectance"))
                o.reflectance = float(r.number(m["reflectance"], jsonPointer(q, "reflectance"), 0.0,
                                               1.0, "a number in [0, 1]"));
        }
    }
    if (j.contains("receiver")) o.receiver = r.boolean(j["receiver"], jsonPointer(p, "receiver"));
    if (o.mirror && o.receiver) r.fail(p, "an object cannot be both a mirror and a receiver");
    o.castsShadow = !o.mirror && !o.receiver;
    if (j.contains("casts_shadow"))
        o.castsShadow = r.boolean(j["casts_shadow"], jsonPointer(p, "casts_shadow"));

    PendingObject pending{std::move(o),
                          readMesh(r, j["mesh"], jsonPointer(p, "mesh"), base),
                          {},
                          p,
                          j.contains("transform")};
    if (pending.hasTransform)
        pending.transform = readTransform(r, j["transform"], jsonPointer(p, "transform"));
    else
        pending.asStored = j["mesh"]["type"] == "gltf";
    return pending;
}

/// Builds the object's mesh, in world space, and completes the object.
Object buildObject(const Reader& r, PendingObject pending) {
    Object o = std::move(pending.object);
    const std::string& p = pending.pointer;
    o.mesh = pending.asStored ? pending.buildMesh()
                              : transformMesh(pending.buildMesh(), pending.transform.matrix());
    if (o.mesh.triangles.empty())
        r.fail(jsonPointer(p, "mesh"), "the mesh has no non-degenerate triangle");
    // Sizes, scales and OBJ coordinates are bounded one by one; what the transform makes of
    // them is bounded here, in world space.
    checkMagnitude(r, o.mesh,
                   pending.hasTransform ? jsonPointer(p, "transform") : jsonPointer(p, "mesh"),
                   "the transformed vertices (world space)");
    finishObject(o, r.file(), p);
    return o;
}

}  // namespace

Scene parseScene(std::string_view text, const std::filesystem::path& path,
                 const LoadOptions& options) {
    const std::string file = path.string();
    JsonDocument document = parseJson(text, file);
    const json& doc = document.value;
    std::vector<std::string> keys = {"format", "camera", "background", "ambient",
                                     "lights", "shadow", "materials",  "objects"};
    keys.insert(keys.end(), kExpectKeys.begin(), kExpectKeys.end());
    // Kept unread: their schema is validate's (validate::readExpectations).
    auto expect = std::make_shared<const JsonExcerpt>(excerptJson(document, file, kExpectKeys));
    const Reader r(file, options.memoryLimit, std::move(document.written));
    r.object(doc, "", keys, "the scene");
    if (doc.contains("format")) {
        const json& f = doc["format"];
        if (!f.is_number_integer() || f.get<long long>() != kFormatVersion)
            r.fail("/format",
                   fmt::format("unsupported format version {} (this stencilref reads format {})",
                               r.shown(f, "/format"), kFormatVersion));
    }
    const std::filesystem::path base = path.parent_path();
    Scene scene;
    scene.path = path;
    scene.contentHash = hashBytes(text);
    scene.expect = std::move(expect);
    if (!doc.contains("camera")) r.fail("", "the scene needs a \"camera\"");
    scene.camera = readCamera(r, doc["camera"]);
    if (doc.contains("background")) scene.background = r.colour(doc["background"], "/background");
    if (doc.contains("ambient")) scene.ambient = r.colour(doc["ambient"], "/ambient");

    if (doc.contains("lights")) {
        const json& lights = doc["lights"];
        if (!lights.is_array())
            r.fail("/lights",
                   fmt::format("expected an array of lights, got {}", r.shown(lights, "/lights")));
        for (std::size_t i = 0; i < lights.size(); ++i)
            scene.lights.push_back(readLight(r, lights[i], jsonPointer("/lights", i)));
    }
    if (doc.contains("shadow")) {
        const json& s = doc["shadow"];
        r.object(s, "/shadow", {"light", "alpha"}, "the shadow settings");
        ShadowSettings settings;
        if (s.contains("light"))
            settings.light = r.integer(s["light"], "/shadow/light", 0, 1 << 20);
        if (s.contains("alpha"))
            settings.alpha =
                float(r.number(s["alpha"], "/shadow/alpha", 0.0, 1.0, "a number in [0, 1]"));
        scene.shadow = settings;
    }

    scene.materials.push_back(defaultMaterial());
    std::map<std::string, int> materialIndex{{"default", 0}};
    if (doc.contains("materials")) {
        const json& materials = doc["materials"];
        if (!materials.is_object())
            r.fail("/materials", fmt::format("expected an object of named materials, got {}",
                                             r.shown(materials, "/materials")));
        TextureCache cache;
        // In the order of their names, not the file's: a material's index (in the AOVs, the
        // renderers' draws, `info`) does not depend on how the file orders them.
        std::map<std::string, const json*> byName;
        for (const auto& [name, value] : materials.items()) byName.emplace(name, &value);
        for (const auto& [name, value] : byName) {
            const std::string p = jsonPointer("/materials", name);
            Material m = readMaterial(r, *value, name, p, base, cache);
            if (name == "default") {
                scene.materials[0] = std::move(m);
            } else {
                materialIndex[name] = int(scene.materials.size());
                scene.materials.push_back(std::move(m));
            }
        }
    }
    if (!doc.contains("objects")) r.fail("", "the scene needs \"objects\" (an array)");
    const json& objects = doc["objects"];
    if (!objects.is_array())
        r.fail("/objects",
               fmt::format("expected an array of objects, got {}", r.shown(objects, "/objects")));
    // Every object is read, checked and its memory reserved before any mesh is built: a scene
    // over its memory limit is refused at once, not after minutes of building.
    std::vector<PendingObject> pending;
    for (std::size_t i = 0; i < objects.size(); ++i)
        pending.push_back(readObject(r, objects[i], i, base, materialIndex));
    for (PendingObject& object : pending)
        scene.objects.push_back(buildObject(r, std::move(object)));
    validateScene(scene, file);
    scene.files.push_back(path);
    scene.files.insert(scene.files.end(), r.files().begin(), r.files().end());
    return scene;
}

Scene loadScene(const std::filesystem::path& path, const LoadOptions& options) {
    const std::string file = path.string();
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(file, "no such file");
    if (std::filesystem::is_directory(path, ec)) throw Error(file, "is a folder, not a scene file");
    // A FIFO or a device would block or never end: only regular files, of a bounded size.
    if (!std::filesystem::is_regular_file(path, ec))
        throw Error(file, "not a regular file (a scene must be a file, not a device or a pipe)");
    const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
    if (ec) throw Error(file, "cannot read the file's size: " + ec.message());
    if (bytes > kMaxSceneFileBytes)
        throw Error(file, fmt::format("the scene file is {} bytes, at most {} are read", bytes,
                                      kMaxSceneFileBytes));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(file, "cannot open the file for reading");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw Error(file, "cannot read the file");
    return parseScene(text.str(), path, options);
}

}  // namespace stencilref::scenes
