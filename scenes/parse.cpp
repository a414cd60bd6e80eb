// The scene format (scenes/README.md): JSON → validated Scene. Every error names the file and the
// JSON pointer of the offending value, says what was expected and shows what was given.

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/image.h"
#include "core/suggest.h"
#include "scenes/gltf.h"
#include "scenes/limits.h"
#include "scenes/meshes.h"
#include "scenes/scenes.h"

namespace stencilref::scenes {
namespace {

using nlohmann::json;

// Bounds on "absurd" values: far beyond any sensible scene, well inside float range.

std::string escapePointerToken(const std::string& key) {
    std::string escaped;
    for (char c : key) escaped += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
    return escaped;
}

/// pointer + "/" + key, with key escaped as RFC 6901 requires ("~" → "~0", "/" → "~1").
std::string at(const std::string& pointer, const std::string& key) {
    return pointer + "/" + escapePointerToken(key);
}
std::string at(const std::string& pointer, std::size_t index) {
    return pointer + "/" + std::to_string(index);
}

/// The text of every floating-point number of the file as it was written ("1e-7", "179.999999",
/// "2.50"), by its JSON pointer: messages quote what the user wrote, not a rendering of the
/// double it became.
using WrittenNumbers = std::map<std::string, std::string>;

constexpr std::size_t kShownValues = 8;  ///< of an array or object, the rest is "..."
constexpr std::size_t kShownChars = 60;

/// Appends `value` (at `pointer`) as JSON, its floating-point numbers as written, stopping soon
/// after `out` holds kShownChars: never the dump of a whole large array or object.
void appendShown(const json& value, const std::string& pointer, const WrittenNumbers* written,
                 std::string& out) {
    if (out.size() > kShownChars) return;
    if (value.is_number_float()) {
        const auto it = written ? written->find(pointer) : WrittenNumbers::const_iterator();
        out += written && it != written->end() ? it->second : formatNumber(value.get<double>());
    } else if (value.is_structured()) {
        out += value.is_array() ? '[' : '{';
        std::size_t n = 0;
        for (auto it = value.begin(); it != value.end() && out.size() <= kShownChars; ++it, ++n) {
            if (n > 0) out += ',';
            if (n == kShownValues) {
                out += "...";
                break;
            }
            if (value.is_array()) {
                appendShown(*it, at(pointer, n), written, out);
            } else {
                out += json(it.key()).dump() + ":";
                appendShown(*it, at(pointer, it.key()), written, out);
            }
        }
        out += value.is_array() ? ']' : '}';
    } else {
        out += value.dump();  // integers are exact; strings escaped as JSON
    }
}

/// A short rendering of a JSON value for messages: at most kShownChars characters, its numbers
/// as the file wrote them where `written` knows them.
std::string showValue(const json& value, const std::string& pointer = {},
                      const WrittenNumbers* written = nullptr) {
    std::string s;
    appendShown(value, pointer, written, s);
    if (s.size() > kShownChars) s = s.substr(0, kShownChars - 3) + "...";
    return s;
}

/// Reads values out of the document, carrying the file name for errors.
class Reader {
public:
    Reader(std::string file, std::uint64_t memoryLimit, WrittenNumbers written)
        : m_file(std::move(file)), m_budget(memoryLimit), m_written(std::move(written)) {}

    /// `value`, found at `pointer`, shortly for a message, its numbers as the file wrote them.
    std::string shown(const json& value, const std::string& pointer) const {
        return showValue(value, pointer, &m_written);
    }

    /// Reserves the estimated memory of what is about to be built (MemoryBudget::reserve).
    void reserve(std::uint64_t bytes, const std::string& pointer, const std::string& what) const {
        m_budget.reserve(bytes, m_file, pointer, what);
    }

    [[noreturn]] void fail(const std::string& pointer, const std::string& message) const {
        throw Error(m_file, pointer.empty() ? "/" : pointer, message);
    }

    /// Checks that `value` is an object whose keys are all in `allowed` ("did you mean").
    void object(const json& value, const std::string& pointer,
                const std::vector<std::string>& allowed, const std::string& what) const {
        if (!value.is_object())
            fail(pointer,
                 fmt::format("expected {} (a JSON object), got {}", what, shown(value, pointer)));
        for (const auto& [key, unused] : value.items()) {
            if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
            fail(pointer + "/" + escapePointerToken(key),
                 fmt::format("unknown key \"{}\" in {}", key, what) +
                     didYouMean(key, allowed, "valid keys"));
        }
    }

    double number(const json& value, const std::string& pointer, double lo, double hi,
                  const std::string& expected) const {
        if (!value.is_number())
            fail(pointer, fmt::format("expected {}, got {}", expected, shown(value, pointer)));
        const double x = value.get<double>();
        if (!std::isfinite(x) || x < lo || x > hi)
            fail(pointer, fmt::format("expected {}, got {}", expected, shown(value, pointer)));
        return x;
    }

    int integer(const json& value, const std::string& pointer, int lo, int hi) const {
        const std::string expected = fmt::format("an integer in {}..{}", lo, hi);
        if (!value.is_number_integer()) {
            // 4.0 is an integer written as a float: accept it, reject 4.5.
            if (!value.is_number_float() || value.get<double>() != std::floor(value.get<double>()))
                fail(pointer, fmt::format("expected {}, got {}", expected, shown(value, pointer)));
        }
        const double x = value.get<double>();
        if (!(x >= lo && x <= hi))
            fail(pointer, fmt::format("expected {}, got {}", expected, shown(value, pointer)));
        return int(x);
    }

    bool boolean(const json& value, const std::string& pointer) const {
        if (!value.is_boolean())
            fail(pointer, fmt::format("expected true or false, got {}", shown(value, pointer)));
        return value.get<bool>();
    }

    std::string string(const json& value, const std::string& pointer) const {
        if (!value.is_string() || value.get<std::string>().empty())
            fail(pointer,
                 fmt::format("expected a non-empty string, got {}", shown(value, pointer)));
        return value.get<std::string>();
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

    const std::string& file() const { return m_file; }

    /// Records a file the scene reads besides itself (a texture, an OBJ mesh).
    void uses(const std::filesystem::path& path) const { m_files.push_back(path); }
    const std::vector<std::filesystem::path>& files() const { return m_files; }

private:
    std::string m_file;
    mutable MemoryBudget m_budget;  ///< what the scene read so far takes
    mutable std::vector<std::filesystem::path> m_files;
    WrittenNumbers m_written;
};

Camera readCamera(const Reader& r, const json& j) {
    const std::string p = "/camera";
    r.object(j, p, {"eye", "target", "up", "fov_y_deg", "near", "far", "width", "height"},
             "the camera");
    if (!j.contains("eye")) r.fail(p, "the camera needs an \"eye\" position");
    if (!j.contains("target")) r.fail(p, "the camera needs a \"target\" position");
    Camera c;
    c.eye = r.point(j["eye"], at(p, "eye"));
    c.target = r.point(j["target"], at(p, "target"));
    if (j.contains("up")) c.up = r.point(j["up"], at(p, "up"));
    // The renderers hold the camera in single precision: a value that rounds to a refused one
    // there is refused too, saying so, and every message quotes the numbers as written.
    double fovValue = c.fovYDeg;
    if (j.contains("fov_y_deg")) {
        const std::string q = at(p, "fov_y_deg");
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
        nearValue = r.number(j["near"], at(p, "near"), 1e-9, kMaxCoordinate,
                             fmt::format("a number in [1e-9, {}]", formatNumber(kMaxCoordinate)));
        c.nearClip = float(nearValue);
    }
    if (j.contains("far")) {
        farValue = r.number(j["far"], at(p, "far"), 1e-9, 1e9, "a number in [1e-9, 1e9]");
        c.farClip = float(farValue);
    }
    if (j.contains("width")) c.width = r.integer(j["width"], at(p, "width"), 1, kMaxImageSide);
    if (j.contains("height")) c.height = r.integer(j["height"], at(p, "height"), 1, kMaxImageSide);
    if (!(c.farClip > c.nearClip)) {
        // Two numbers that differ as written but not in single precision: said so.
        const bool rounded = farValue > nearValue;
        if (!j.contains("far"))
            r.fail(at(p, "near"),
                   fmt::format("expected a number less than far (the default {}), got {}{}",
                               formatNumber(c.farClip), r.shown(j["near"], at(p, "near")),
                               rounded ? ", the same number as far in single precision" : ""));
        r.fail(at(p, "far"),
               fmt::format("expected a number greater than near ({}), got {}{}",
                           j.contains("near") ? r.shown(j["near"], at(p, "near"))
                                              : "the default " + formatNumber(c.nearClip),
                           r.shown(j["far"], at(p, "far")),
                           rounded ? ", the same number as near in single precision" : ""));
    }
    // The ratio is blamed on the key the file gives (far when it gives both); the values are
    // the file's, not their float roundings.
    if (const auto problem = farNearRatioProblem(nearValue, farValue))
        r.fail(at(p, j.contains("far") || !j.contains("near") ? "far" : "near"), *problem);
    // The pixel's angle is blamed on the field of view unless the file gives only the height.
    if (const auto problem = pixelAngleProblem(fovValue, c.height))
        r.fail(at(p, j.contains("fov_y_deg") || !j.contains("height") ? "fov_y_deg" : "height"),
               *problem);
    return c;
}

Light readLight(const Reader& r, const json& j, const std::string& p) {
    if (!j.is_object())
        r.fail(p, fmt::format("expected a light (a JSON object), got {}", r.shown(j, p)));
    if (!j.contains("type")) r.fail(p, "a light needs a \"type\" (\"point\" or \"directional\")");
    Light l;
    const std::string type =
        r.enumeration(j["type"], at(p, "type"), {"point", "directional"}, "light type");
    if (type == "point") {
        r.object(j, p, {"type", "position", "color"}, "a point light");
        if (!j.contains("position")) r.fail(p, "a point light needs a \"position\"");
        l.type = LightType::Point;
        l.position = r.point(j["position"], at(p, "position"));
    } else {
        r.object(j, p, {"type", "direction", "color"}, "a directional light");
        if (!j.contains("direction"))
            r.fail(p, "a directional light needs a \"direction\" (the way its light travels)");
        l.type = LightType::Directional;
        const glm::vec3 d = r.point(j["direction"], at(p, "direction"));
        if (!(glm::length(d) > 1e-6f))
            r.fail(at(p, "direction"), fmt::format("expected a vector longer than 1e-6, got {}",
                                                   r.shown(j["direction"], at(p, "direction"))));
        l.direction = glm::normalize(d);
    }
    if (j.contains("color")) l.color = r.colour(j["color"], at(p, "color"));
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
        const std::string file = r.string(j["texture"], at(p, "texture"));
        m.texture = cache.get(base / file, r, at(p, "texture"));
        m.albedo = glm::vec3(1.0f);  // textured: the texture is the colour unless tinted
    }
    if (j.contains("albedo")) m.albedo = r.colour(j["albedo"], at(p, "albedo"));
    if (j.contains("filter"))
        m.filter = r.enumeration(j["filter"], at(p, "filter"), {"nearest", "bilinear"}, "filter") ==
                           "nearest"
                       ? Filter::Nearest
                       : Filter::Bilinear;
    if (j.contains("wrap"))
        m.wrap =
            r.enumeration(j["wrap"], at(p, "wrap"), {"repeat", "clamp"}, "wrap mode") == "repeat"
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
        r.enumeration(j["type"], at(p, "type"),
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
            size = r.vec3(j["size"], at(p, "size"), 0.0, kMaxCoordinate, sizeText, true);
        return [size] { return makeBox(size); };
    }
    if (type == "quad") {
        r.object(j, p, {"type", "size"}, "a quad mesh");
        const glm::vec2 size =
            j.contains("size") ? size2(j["size"], at(p, "size")) : glm::vec2(1.0f);
        return [size] { return makeQuad(size); };
    }
    if (type == "grid") {
        r.object(j, p, {"type", "size", "divisions"}, "a grid mesh");
        glm::ivec2 divisions(1);
        if (j.contains("divisions")) {
            const json& d = j["divisions"];
            const std::string q = at(p, "divisions");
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
            j.contains("size") ? size2(j["size"], at(p, "size")) : glm::vec2(1.0f);
        return [size, divisions] { return makeGrid(size, divisions); };
    }
    if (type == "sphere") {
        r.object(j, p, {"type", "radius", "segments"}, "a sphere mesh");
        float radius = 1.0f;
        int segments = 32;
        if (j.contains("radius"))
            radius = float(
                r.number(j["radius"], at(p, "radius"), 1e-9, kMaxCoordinate,
                         fmt::format("a number in [1e-9, {}]", formatNumber(kMaxCoordinate))));
        if (j.contains("segments"))
            segments = r.integer(j["segments"], at(p, "segments"), 3, kMaxDivisions);
        const auto s = std::uint64_t(segments);
        reserveMesh(r, p, "the sphere", (s + 1) * (s / 2 + 1), 2 * s * (s / 2 + 1));
        return [radius, segments] { return makeSphere(radius, segments); };
    }
    if (type == "teapot") {
        r.object(j, p, {"type", "subdivisions"}, "a teapot mesh");
        int subdivisions = 8;
        if (j.contains("subdivisions"))
            subdivisions = r.integer(j["subdivisions"], at(p, "subdivisions"), 1, 256);
        const auto n = std::uint64_t(subdivisions);
        reserveMesh(r, p, "the teapot", 32 * (n + 1) * (n + 1), 32 * 2 * n * n);
        return [subdivisions] { return makeTeapot(subdivisions); };
    }
    if (type == "gltf") {
        r.object(j, p, {"type", "file", "mesh"}, "a gltf mesh");
        if (!j.contains("file"))
            r.fail(p, "a gltf mesh needs a \"file\" (.gltf or .glb, relative to the scene file)");
        const std::filesystem::path file = base / r.string(j["file"], at(p, "file"));
        GltfMeshSelector selector;
        if (j.contains("mesh")) selector.name = r.string(j["mesh"], at(p, "mesh"));
        r.uses(file);
        // The file, tinygltf's copy of it and the mesh: within 8 bytes per byte of the file.
        std::error_code ec;
        const std::uintmax_t fileBytes = std::filesystem::file_size(file, ec);
        if (!ec) r.reserve(8 * std::uint64_t(fileBytes), at(p, "file"), "the glTF mesh");
        return [file, selector, sceneFile = r.file(), pointer = at(p, "file")] {
            return loadGltfMesh(file, selector, sceneFile, pointer);
        };
    }
    r.object(j, p, {"type", "path"}, "an obj mesh");
    if (!j.contains("path")) r.fail(p, "an obj mesh needs a \"path\" (relative to the scene file)");
    const std::filesystem::path obj = base / r.string(j["path"], at(p, "path"));
    r.uses(obj);
    // The text, tinyobjloader's arrays and the mesh: well within 16 bytes per byte of the file
    // (a vertex line of ~30 bytes becomes 12 + 32 + 32 bytes).
    std::error_code ec;
    const std::uintmax_t fileBytes = std::filesystem::file_size(obj, ec);
    if (!ec) r.reserve(16 * std::uint64_t(fileBytes), at(p, "path"), "the OBJ mesh");
    return [obj, file = r.file(), pointer = at(p, "path")] { return loadObj(obj, file, pointer); };
}

Transform readTransform(const Reader& r, const json& j, const std::string& p) {
    r.object(j, p, {"scale", "rotate_deg", "translate"}, "a transform");
    Transform t;
    if (j.contains("scale")) {
        t.scale =
            r.vec3(j["scale"], at(p, "scale"), -kMaxCoordinate, kMaxCoordinate,
                   "non-zero numbers of magnitude at most " + formatNumber(kMaxCoordinate), true);
        for (int i = 0; i < 3; ++i)
            if (std::abs(t.scale[i]) < 1e-6f)
                r.fail(at(p, "scale"),
                       fmt::format("expected 3 numbers of magnitude at least 1e-6, got {}",
                                   r.shown(j["scale"], at(p, "scale"))));
    }
    if (j.contains("rotate_deg"))
        t.rotateDeg = r.vec3(j["rotate_deg"], at(p, "rotate_deg"), -1e5, 1e5,
                             "angles in degrees of magnitude at most 1e5");
    if (j.contains("translate")) t.translate = r.point(j["translate"], at(p, "translate"));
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
    const std::string p = at("/objects", index);
    r.object(j, p, {"name", "mesh", "material", "transform", "mirror", "receiver", "casts_shadow"},
             "an object");
    Object o;
    o.name =
        j.contains("name") ? r.string(j["name"], at(p, "name")) : fmt::format("object{}", index);
    if (!j.contains("mesh")) r.fail(p, "an object needs a \"mesh\"");
    if (j.contains("material")) {
        const std::string name = r.string(j["material"], at(p, "material"));
        auto it = materials.find(name);
        if (it == materials.end()) {
            std::vector<std::string> names;
            for (const auto& [n, unused] : materials) names.push_back(n);
            r.fail(at(p, "material"),
                   fmt::format("undefined material \"{}\" (defined: {})", name, quotedList(names)));
        }
        o.material = it->second;
    }
    if (j.contains("mirror")) {
        const json& m = j["mirror"];
        const std::string q = at(p, "mirror");
        if (m.is_boolean()) {
            o.mirror = m.get<bool>();
        } else {
            r.object(m, q, {"reflectance"}, "a mirror (true, false or {\"reflectance\": r})");
            o.mirror = true;
            if (m.contains("reflectance"))
                o.reflectance = float(r.number(m["reflectance"], at(q, "reflectance"), 0.0, 1.0,
                                               "a number in [0, 1]"));
        }
    }
    if (j.contains("receiver")) o.receiver = r.boolean(j["receiver"], at(p, "receiver"));
    if (o.mirror && o.receiver) r.fail(p, "an object cannot be both a mirror and a receiver");
    o.castsShadow = !o.mirror && !o.receiver;
    if (j.contains("casts_shadow"))
        o.castsShadow = r.boolean(j["casts_shadow"], at(p, "casts_shadow"));

    PendingObject pending{
        std::move(o), readMesh(r, j["mesh"], at(p, "mesh"), base), {}, p, j.contains("transform")};
    if (pending.hasTransform)
        pending.transform = readTransform(r, j["transform"], at(p, "transform"));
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
    if (o.mesh.triangles.empty()) r.fail(at(p, "mesh"), "the mesh has no non-degenerate triangle");
    // Sizes, scales and OBJ coordinates are bounded one by one; what the transform makes of
    // them is bounded here, in world space.
    checkMagnitude(r, o.mesh, pending.hasTransform ? at(p, "transform") : at(p, "mesh"),
                   "the transformed vertices (world space)");
    finishObject(o, r.file(), p);
    return o;
}

/// The keys of each `expect` object in the file's order, by the object's JSON pointer.
using KeyOrder = std::map<std::string, std::vector<std::string>>;

ThresholdOverrides readThresholds(const Reader& r, const json& j, const std::string& p) {
    r.object(j, p, {"fail", "warn", "fail_percent", "edge_radius", "edge_budget"},
             "the thresholds");
    // The ranges compare checks (compare::CompareConfig).
    constexpr double kLargest = std::numeric_limits<double>::max();
    ThresholdOverrides t;
    if (j.contains("fail"))
        t.fail = r.number(j["fail"], at(p, "fail"), 0.0, kLargest,
                          "a non-negative number (1/255 units)");
    if (j.contains("warn"))
        t.warn = r.number(j["warn"], at(p, "warn"), 0.0, kLargest,
                          "a non-negative number (1/255 units)");
    if (j.contains("fail_percent"))
        t.failPercent = r.number(j["fail_percent"], at(p, "fail_percent"), 0.0, 100.0,
                                 "a percentage in [0, 100]");
    if (j.contains("edge_radius"))
        t.edgeRadius = r.integer(j["edge_radius"], at(p, "edge_radius"), 0, 64);
    if (j.contains("edge_budget"))
        t.edgeBudget = r.number(j["edge_budget"], at(p, "edge_budget"), 0.0, 100.0,
                                "a percentage in [0, 100]");
    return t;
}

/// `over`'s values where it has them, else `base`'s: a set's thresholds over the top level's.
ThresholdOverrides mergeThresholds(const ThresholdOverrides& base, const ThresholdOverrides& over) {
    ThresholdOverrides t = base;
    if (over.fail) t.fail = over.fail;
    if (over.warn) t.warn = over.warn;
    if (over.failPercent) t.failPercent = over.failPercent;
    if (over.edgeBudget) t.edgeBudget = over.edgeBudget;
    if (over.edgeRadius) t.edgeRadius = over.edgeRadius;
    return t;
}

ReferenceSettings readReference(const Reader& r, const json& j, const std::string& p) {
    r.object(j, p, {"max_depth"}, "the reference settings");
    ReferenceSettings settings;
    if (j.contains("max_depth"))
        settings.maxDepth = r.integer(j["max_depth"], at(p, "max_depth"), 0, kMaxMirrorDepth);
    return settings;
}

/// An `expect` block: variant → "pass" or a non-empty list of classes. Only the structure is
/// checked here; the names are validate's (validate::checkExpectations).
std::vector<VariantExpectation> readExpect(const Reader& r, const json& j, const std::string& p,
                                           const KeyOrder& keyOrder) {
    if (!j.is_object())
        r.fail(p, fmt::format("expected the expectations of variants (a JSON object such as "
                              "{{\"stencil\": \"pass\"}}), got {}",
                              r.shown(j, p)));
    if (j.empty()) r.fail(p, "an \"expect\" block needs at least one variant");
    std::vector<std::string> variants;
    if (auto it = keyOrder.find(p); it != keyOrder.end() && it->second.size() == j.size())
        variants = it->second;
    else
        for (const auto& [key, unused] : j.items()) variants.push_back(key);
    std::vector<VariantExpectation> out;
    for (const std::string& variant : variants) {
        const std::string q = at(p, variant);
        if (variant.empty()) r.fail(q, "a variant name must not be empty");
        const json& value = j[variant];
        const std::string expected =
            "\"pass\" or a non-empty list of the artifact classes that must fail it";
        VariantExpectation e;
        e.variant = variant;
        e.pointer = q;
        if (value.is_string()) {
            if (value.get<std::string>() != "pass")
                r.fail(q, fmt::format("expected {}, got {}", expected, r.shown(value, q)));
            e.pass = true;
        } else if (value.is_array() && !value.empty()) {
            for (std::size_t i = 0; i < value.size(); ++i) {
                const std::string cls = r.string(value[i], at(q, i));
                if (std::find(e.classes.begin(), e.classes.end(), cls) != e.classes.end())
                    r.fail(at(q, i), fmt::format("class \"{}\" is listed twice", cls));
                e.classes.push_back(cls);
            }
        } else {
            r.fail(q, fmt::format("expected {}, got {}", expected, r.shown(value, q)));
        }
        out.push_back(std::move(e));
    }
    return out;
}

/// The scene's expectations: a top-level `expect` (with `reference`), or `expectations`, a list
/// of sets; top-level `thresholds` apply to every set under the set's own.
std::vector<ExpectationSet> readExpectations(const Reader& r, const json& doc,
                                             const KeyOrder& keyOrder) {
    ThresholdOverrides defaults;
    if (doc.contains("thresholds")) defaults = readThresholds(r, doc["thresholds"], "/thresholds");
    std::vector<ExpectationSet> sets;
    if (doc.contains("expectations")) {
        for (const char* key : {"expect", "reference"})
            if (doc.contains(key))
                r.fail(at("", key),
                       fmt::format("a top-level \"{}\" cannot be combined with \"expectations\" "
                                   "(give each expectation set its own)",
                                   key));
        const json& list = doc["expectations"];
        if (!list.is_array() || list.empty())
            r.fail("/expectations",
                   fmt::format("expected a non-empty array of expectation sets, got {}",
                               r.shown(list, "/expectations")));
        for (std::size_t i = 0; i < list.size(); ++i) {
            const std::string p = at("/expectations", i);
            const json& j = list[i];
            r.object(j, p, {"reference", "expect", "thresholds"}, "an expectation set");
            if (!j.contains("expect")) r.fail(p, "an expectation set needs an \"expect\" block");
            ExpectationSet set;
            set.pointer = p;
            if (j.contains("reference"))
                set.reference = readReference(r, j["reference"], at(p, "reference"));
            set.thresholds = defaults;
            if (j.contains("thresholds"))
                set.thresholds = mergeThresholds(
                    defaults, readThresholds(r, j["thresholds"], at(p, "thresholds")));
            set.expect = readExpect(r, j["expect"], at(p, "expect"), keyOrder);
            sets.push_back(std::move(set));
        }
        return sets;
    }
    if (!doc.contains("expect")) {
        for (const char* key : {"reference", "thresholds"})
            if (doc.contains(key))
                r.fail(at("", key),
                       fmt::format("\"{}\" applies to expectations, and the scene has no "
                                   "\"expect\" or \"expectations\"",
                                   key));
        return sets;
    }
    ExpectationSet set;
    if (doc.contains("reference")) set.reference = readReference(r, doc["reference"], "/reference");
    set.thresholds = defaults;
    set.expect = readExpect(r, doc["expect"], "/expect", keyOrder);
    sets.push_back(std::move(set));
    return sets;
}

/// "line L, column C" of byte offset `byte` (1-based, as nlohmann reports it) in `text`.
std::string lineColumn(std::string_view text, std::size_t byte) {
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i + 1 < byte && i < text.size(); ++i) {
        if (text[i] == '\n')
            ++line, column = 1;
        else
            ++column;
    }
    return fmt::format("line {}, column {}", line, column);
}

/// Builds the document as nlohmann's DOM parser does while following it as a JSON pointer, to
/// refuse what nlohmann would accept silently or could not survive: a key given twice in one
/// object (nlohmann keeps the last), and nesting deeper than kMaxJsonDepth (no scene needs more
/// than a few levels; without a bound, every later walk over the value recurses as deep as the
/// file says). It keeps the text of every floating-point number as written, for messages.
class DocumentReader {
public:
    /// `keyOrder` receives the keys of every `expect` object in the file's order, by the
    /// object's pointer (nlohmann's objects keep their keys sorted); `written` the numbers' text.
    DocumentReader(std::string file, json& document, KeyOrder& keyOrder, WrittenNumbers& written)
        : m_file(std::move(file)), m_dom(document), m_keyOrder(&keyOrder), m_written(written) {}

    // The SAX interface of nlohmann::json::sax_parse.
    bool null() { return value(m_dom.null()); }
    bool boolean(bool b) { return value(m_dom.boolean(b)); }
    bool number_integer(json::number_integer_t n) { return value(m_dom.number_integer(n)); }
    bool number_unsigned(json::number_unsigned_t n) { return value(m_dom.number_unsigned(n)); }
    bool number_float(json::number_float_t x, const json::string_t& text) {
        m_written[pointer()] = text;
        return value(m_dom.number_float(x, text));
    }
    bool string(json::string_t& text) { return value(m_dom.string(text)); }
    bool binary(json::binary_t& bytes) { return value(m_dom.binary(bytes)); }
    bool start_object(std::size_t elements) { return start(true) && m_dom.start_object(elements); }
    bool start_array(std::size_t elements) { return start(false) && m_dom.start_array(elements); }
    bool end_object() { return end() && m_dom.end_object(); }
    bool end_array() { return end() && m_dom.end_array(); }
    bool key(json::string_t& name) {
        Frame& frame = m_frames.back();
        frame.token = escapePointerToken(name);
        if (!frame.keys.insert(name).second)
            throw Error(m_file, pointer(),
                        fmt::format("duplicate key {}: each key may appear once in an object",
                                    showValue(json(name))));
        recordKey(name);
        return m_dom.key(name);
    }
    template <class Exception>
    bool parse_error(std::size_t position, const std::string& token, const Exception& e) {
        return m_dom.parse_error(position, token, e);  // throws e
    }

private:
    struct Frame {
        bool object;
        std::set<std::string> keys;  ///< objects: the keys seen so far
        std::string token;           ///< objects: the current key, escaped
        std::size_t index;           ///< arrays: the values completed so far
    };

    /// Keeps `key` in m_keyOrder when the object being read is an `expect` block: "/expect" or
    /// "/expectations/<i>/expect" (two or four frames deep).
    void recordKey(const std::string& key) {
        if (!m_keyOrder || (m_frames.size() != 2 && m_frames.size() != 4)) return;
        std::string container;
        for (std::size_t i = 0; i + 1 < m_frames.size(); ++i) {
            const Frame& frame = m_frames[i];
            container += '/' + (frame.object ? frame.token : std::to_string(frame.index));
        }
        const bool topLevel = container == "/expect";
        const bool inSet = m_frames.size() == 4 && m_frames[0].token == "expectations" &&
                           !m_frames[1].object && m_frames[2].object &&
                           m_frames[2].token == "expect";
        if (topLevel || inSet) (*m_keyOrder)[container].push_back(key);
    }

    void completeValue() {
        if (!m_frames.empty() && !m_frames.back().object) ++m_frames.back().index;
    }

    /// Where the parser is: the value being read.
    std::string pointer() const {
        std::string p;
        for (const Frame& frame : m_frames)
            p += '/' + (frame.object ? frame.token : std::to_string(frame.index));
        return p.empty() ? "/" : p;
    }

    bool start(bool object) {
        if (m_frames.size() >= std::size_t(kMaxJsonDepth))
            throw Error(m_file, pointer(),
                        fmt::format("JSON nested deeper than {} levels", kMaxJsonDepth));
        m_frames.push_back({object, {}, {}, 0});
        return true;
    }

    bool end() {
        m_frames.pop_back();
        completeValue();
        return true;
    }

    bool value(bool accepted) {
        completeValue();
        return accepted;
    }

    std::string m_file;
    nlohmann::detail::json_sax_dom_parser<json> m_dom;
    KeyOrder* m_keyOrder = nullptr;
    WrittenNumbers& m_written;
    std::vector<Frame> m_frames;
};

}  // namespace

Scene parseScene(std::string_view text, const std::filesystem::path& path,
                 const LoadOptions& options) {
    const std::string file = path.string();
    json doc;
    KeyOrder keyOrder;
    WrittenNumbers written;
    try {
        DocumentReader reader(file, doc, keyOrder, written);
        json::sax_parse(text.begin(), text.end(), &reader);
    } catch (const json::parse_error& e) {
        // nlohmann's message is "[json.exception.parse_error.101] parse error at line 3, ...: why".
        std::string why = e.what();
        if (auto colon = why.find(": "); colon != std::string::npos) why = why.substr(colon + 2);
        throw Error(file, lineColumn(text, e.byte), "malformed JSON: " + why);
    } catch (const json::exception& e) {
        // E.g. out_of_range 406, a number too large for a double: no position is known.
        std::string why = e.what();
        if (auto bracket = why.find("] "); bracket != std::string::npos)
            why = why.substr(bracket + 2);
        throw Error(file, "malformed JSON: " + why);
    }
    const Reader r(file, options.memoryLimit, std::move(written));
    r.object(doc, "",
             {"format", "camera", "background", "ambient", "lights", "shadow", "materials",
              "objects", "expect", "thresholds", "reference", "expectations"},
             "the scene");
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
            scene.lights.push_back(readLight(r, lights[i], at("/lights", i)));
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
        for (const auto& [name, value] : materials.items()) {
            const std::string p = at("/materials", name);
            Material m = readMaterial(r, value, name, p, base, cache);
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
    // Expectations are read before any mesh is built: a typo in them costs no build time.
    scene.expectations = readExpectations(r, doc, keyOrder);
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
