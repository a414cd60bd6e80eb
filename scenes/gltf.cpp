// glTF and OBJ exports of a scene, and glTF meshes read into scene objects (scenes/gltf.h).
// tinygltf builds and parses the glTF JSON; the exact values an engine needs (matrices, planes,
// the scene's own light vectors) travel in `extras.stencilref` beside glTF's own fields, which
// are for viewers that know nothing of stencilref.

#include "scenes/gltf.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <tiny_gltf.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtx/quaternion.hpp>

#include "core/error.h"
#include "core/image.h"
#include "scenes/limits.h"
#include "scenes/meshes.h"

namespace stencilref::scenes {
namespace {

namespace tg = tinygltf;

/// The application-specific attribute holding the scene's own (u, v), bit for bit.
constexpr const char* kSceneUvAttribute = "_STENCILREF_UV";
/// The key under `extras` of every stencilref value.
constexpr const char* kExtrasKey = "stencilref";
/// The version of what `extras.stencilref` holds (docs/engines.md).
constexpr int kExportVersion = 1;

tg::Value number(float x) { return tg::Value(double(x)); }

tg::Value numbers(const float* values, int count) {
    tg::Value::Array a;
    for (int i = 0; i < count; ++i) a.push_back(number(values[i]));
    return tg::Value(std::move(a));
}

tg::Value vec3(const glm::vec3& v) { return numbers(&v.x, 3); }
tg::Value vec4(const glm::vec4& v) { return numbers(&v.x, 4); }
/// A matrix as glTF stores them: 16 numbers, column by column.
tg::Value mat4(const glm::mat4& m) { return numbers(&m[0][0], 16); }

tg::Value extras(tg::Value::Object values) {
    tg::Value::Object outer;
    outer[kExtrasKey] = tg::Value(std::move(values));
    return tg::Value(std::move(outer));
}

std::string readFileBytes(const std::filesystem::path& path, unsigned long long limit,
                          const std::function<Error(const std::string&)>& error) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw error("no such file");
    if (std::filesystem::is_directory(path, ec)) throw error("is a folder, not a file");
    if (!std::filesystem::is_regular_file(path, ec)) throw error("not a regular file");
    const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
    if (ec) throw error("cannot read the file's size: " + ec.message());
    if (bytes > limit) throw error(fmt::format("{} bytes, at most {} are read", bytes, limit));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw error("cannot open the file for reading");
    std::ostringstream buffer;
    buffer << in.rdbuf();
    if (in.bad()) throw error("cannot read the file");
    return buffer.str();
}

/// Builds the one buffer of an export and its views, each aligned to 4 bytes.
class BufferBuilder {
public:
    explicit BufferBuilder(tg::Model& model) : m_model(model) { m_model.buffers.emplace_back(); }

    /// A view of `bytes` appended to the buffer; target 0 for none (images).
    int view(const void* bytes, std::size_t size, int target) {
        std::vector<unsigned char>& data = m_model.buffers[0].data;
        while (data.size() % 4 != 0) data.push_back(0);
        tg::BufferView v;
        v.buffer = 0;
        v.byteOffset = data.size();
        v.byteLength = size;
        v.target = target;
        const auto* p = static_cast<const unsigned char*>(bytes);
        data.insert(data.end(), p, p + size);
        m_model.bufferViews.push_back(v);
        return int(m_model.bufferViews.size() - 1);
    }

    /// An accessor of `count` float vectors of `components` components.
    template <class V>
    int floats(const std::vector<V>& values, int type, bool bounds) {
        const int components = int(sizeof(V) / sizeof(float));
        tg::Accessor a;
        a.bufferView = view(values.data(), values.size() * sizeof(V), TINYGLTF_TARGET_ARRAY_BUFFER);
        a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
        a.type = type;
        a.count = values.size();
        if (bounds) {  // glTF requires them on POSITION
            a.minValues.assign(std::size_t(components), std::numeric_limits<double>::infinity());
            a.maxValues.assign(std::size_t(components), -std::numeric_limits<double>::infinity());
            for (const V& v : values)
                for (int c = 0; c < components; ++c) {
                    a.minValues[c] = std::min(a.minValues[c], double(v[c]));
                    a.maxValues[c] = std::max(a.maxValues[c], double(v[c]));
                }
        }
        m_model.accessors.push_back(a);
        return int(m_model.accessors.size() - 1);
    }

    int indices(const std::vector<glm::uvec3>& triangles) {
        tg::Accessor a;
        a.bufferView = view(triangles.data(), triangles.size() * sizeof(glm::uvec3),
                            TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
        a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
        a.type = TINYGLTF_TYPE_SCALAR;
        a.count = 3 * triangles.size();
        m_model.accessors.push_back(a);
        return int(m_model.accessors.size() - 1);
    }

private:
    tg::Model& m_model;
};

const char* mimeTypeOf(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (ext == ".png") return "image/png";
    if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
    return nullptr;
}

/// The glTF model of a scene (see docs/engines.md, "The export").
tg::Model buildModel(const Scene& scene) {
    tg::Model model;
    model.asset.version = "2.0";
    model.asset.generator = "stencilref export";
    BufferBuilder buffer(model);
    tg::Scene gltfScene;

    // Images, one per texture file; a glTF texture and sampler per textured material.
    std::map<const Texture*, int> images;
    for (const Material& m : scene.materials) {
        if (!m.texture || images.count(m.texture.get())) continue;
        const std::filesystem::path& path = m.texture->path;
        const char* mime = mimeTypeOf(path);
        const auto error = [&](const std::string& message) {
            return Error(path.string(), "cannot export the texture: " + message);
        };
        if (!mime) throw error("glTF embeds PNG and JPEG images only; convert it to PNG");
        const std::string bytes = readFileBytes(path, kMaxGltfFileBytes, error);
        tg::Image image;
        image.name = path.filename().string();
        image.mimeType = mime;
        image.bufferView = buffer.view(bytes.data(), bytes.size(), 0);
        model.images.push_back(image);
        images[m.texture.get()] = int(model.images.size() - 1);
    }
    for (const Material& m : scene.materials) {
        tg::Material g;
        g.name = m.name;
        g.pbrMetallicRoughness.baseColorFactor = {double(m.albedo.r), double(m.albedo.g),
                                                  double(m.albedo.b), 1.0};
        g.pbrMetallicRoughness.metallicFactor = 0.0;
        g.pbrMetallicRoughness.roughnessFactor = 1.0;
        tg::Value::Object x{{"albedo", vec3(m.albedo)}};
        if (m.texture) {
            tg::Sampler s;
            const int filter = m.filter == Filter::Nearest ? TINYGLTF_TEXTURE_FILTER_NEAREST
                                                           : TINYGLTF_TEXTURE_FILTER_LINEAR;
            const int wrap = m.wrap == Wrap::Repeat ? TINYGLTF_TEXTURE_WRAP_REPEAT
                                                    : TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
            s.magFilter = filter;
            s.minFilter = filter;  // no mipmaps: what both renderers sample
            s.wrapS = wrap;
            s.wrapT = wrap;
            model.samplers.push_back(s);
            tg::Texture t;
            t.sampler = int(model.samplers.size() - 1);
            t.source = images.at(m.texture.get());
            model.textures.push_back(t);
            g.pbrMetallicRoughness.baseColorTexture.index = int(model.textures.size() - 1);
            x["filter"] =
                tg::Value(std::string(m.filter == Filter::Nearest ? "nearest" : "bilinear"));
            x["wrap"] = tg::Value(std::string(m.wrap == Wrap::Repeat ? "repeat" : "clamp"));
        }
        g.extras = extras(std::move(x));
        model.materials.push_back(g);
    }

    // One mesh and one node per object, in the scene's order: node i is objectId i + 1.
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        const Mesh& mesh = o.mesh;
        std::vector<glm::vec2> gltfUvs;
        gltfUvs.reserve(mesh.uvs.size());
        for (const glm::vec2& uv : mesh.uvs) gltfUvs.emplace_back(uv.x, 1.0f - uv.y);
        tg::Primitive p;
        p.mode = TINYGLTF_MODE_TRIANGLES;
        p.material = o.material;
        p.attributes["POSITION"] = buffer.floats(mesh.positions, TINYGLTF_TYPE_VEC3, true);
        p.attributes["NORMAL"] = buffer.floats(mesh.normals, TINYGLTF_TYPE_VEC3, false);
        p.attributes["TEXCOORD_0"] = buffer.floats(gltfUvs, TINYGLTF_TYPE_VEC2, false);
        p.attributes[kSceneUvAttribute] = buffer.floats(mesh.uvs, TINYGLTF_TYPE_VEC2, false);
        p.indices = buffer.indices(mesh.triangles);
        tg::Mesh m;
        m.name = o.name;
        m.primitives.push_back(p);
        model.meshes.push_back(m);

        tg::Node node;
        node.name = o.name;
        node.mesh = int(i);
        tg::Value::Object x{{"objectId", tg::Value(int(i + 1))},
                            {"mirror", tg::Value(o.mirror)},
                            {"receiver", tg::Value(o.receiver)},
                            {"castsShadow", tg::Value(o.castsShadow)}};
        if (o.mirror) x["reflectance"] = number(o.reflectance);
        if (o.mirror || o.receiver) x["plane"] = vec4(o.plane);
        node.extras = extras(std::move(x));
        model.nodes.push_back(node);
        gltfScene.nodes.push_back(int(i));
    }

    // The camera: glTF's looks down its node's -z, as the view matrix's inverse places it.
    const Camera& c = scene.camera;
    tg::Camera camera;
    camera.name = "camera";
    camera.type = "perspective";
    camera.perspective.yfov = double(glm::radians(c.fovYDeg));
    camera.perspective.aspectRatio = double(c.width) / double(c.height);
    camera.perspective.znear = double(c.nearClip);
    camera.perspective.zfar = double(c.farClip);
    camera.extras = extras({{"eye", vec3(c.eye)},
                            {"target", vec3(c.target)},
                            {"up", vec3(c.up)},
                            {"fovYDeg", number(c.fovYDeg)},
                            {"near", number(c.nearClip)},
                            {"far", number(c.farClip)},
                            {"width", tg::Value(c.width)},
                            {"height", tg::Value(c.height)},
                            {"view", mat4(c.view())},
                            {"projection", mat4(c.projection())}});
    model.cameras.push_back(camera);
    tg::Node cameraNode;
    cameraNode.name = "camera";
    cameraNode.camera = 0;
    const glm::dmat4 cameraToWorld =
        glm::inverse(glm::lookAt(glm::dvec3(c.eye), glm::dvec3(c.target), glm::dvec3(c.up)));
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) cameraNode.matrix.push_back(cameraToWorld[col][row]);
    model.nodes.push_back(cameraNode);
    const int cameraNodeIndex = int(model.nodes.size() - 1);
    gltfScene.nodes.push_back(cameraNodeIndex);

    // The lights: KHR_lights_punctual, without its inverse-square fall-off (extras say so).
    for (std::size_t i = 0; i < scene.lights.size(); ++i) {
        const Light& l = scene.lights[i];
        tg::Light light;
        light.name = fmt::format("light{}", i);
        light.color = {double(l.color.r), double(l.color.g), double(l.color.b)};
        light.intensity = 1.0;
        tg::Node node;
        node.name = light.name;
        tg::Value::Object x{{"color", vec3(l.color)}, {"falloff", tg::Value(std::string("none"))}};
        if (l.type == LightType::Point) {
            light.type = "point";
            node.translation = {double(l.position.x), double(l.position.y), double(l.position.z)};
            x["position"] = vec3(l.position);
        } else {
            light.type = "directional";
            // glTF's directional light shines along its node's -z.
            const glm::dquat q =
                glm::rotation(glm::dvec3(0.0, 0.0, -1.0), glm::normalize(glm::dvec3(l.direction)));
            node.rotation = {q.x, q.y, q.z, q.w};
            x["direction"] = vec3(l.direction);
        }
        light.extras = extras(std::move(x));
        model.lights.push_back(light);
        node.extensions["KHR_lights_punctual"] =
            tg::Value(tg::Value::Object{{"light", tg::Value(int(i))}});
        model.nodes.push_back(node);
        gltfScene.nodes.push_back(int(model.nodes.size() - 1));
    }

    const auto background8 = [&](int k) {
        return tg::Value(int(linearToSrgb8(scene.background[k])));
    };
    tg::Value::Object x{{"version", tg::Value(kExportVersion)},
                        {"cameraNode", tg::Value(cameraNodeIndex)},
                        {"objectCount", tg::Value(int(scene.objects.size()))},
                        {"background", vec3(scene.background)},
                        {"background8", tg::Value(tg::Value::Array{background8(0), background8(1),
                                                                   background8(2)})},
                        {"ambient", vec3(scene.ambient)}};
    if (scene.shadow)
        x["shadow"] = tg::Value(tg::Value::Object{{"light", tg::Value(scene.shadow->light)},
                                                  {"alpha", number(scene.shadow->alpha)}});
    gltfScene.name = scene.path.stem().string();
    gltfScene.extras = extras(std::move(x));
    model.scenes.push_back(gltfScene);
    model.defaultScene = 0;
    return model;
}

/// The shortest text that reads back as the float.
std::string text(float x) { return formatNumber(x); }

std::string exportObj(const Scene& scene) {
    std::string out =
        "# stencilref export: world-space triangles, uv with v = 0 at the image's "
        "bottom (OBJ's convention)\n";
    std::size_t base = 1;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        // Names are the scene's own text: escaped, so that none can start a line of its own.
        const std::string name = escapeControlCharacters(o.name);
        const std::string material =
            escapeControlCharacters(scene.materials[std::size_t(o.material)].name);
        out += fmt::format(
            "o {}\n# objectId {} material {} mirror {} reflectance {} receiver {} "
            "casts_shadow {}\n",
            name, i + 1, material, o.mirror, text(o.reflectance), o.receiver, o.castsShadow);
        out += fmt::format("usemtl {}\n", material);
        for (const glm::vec3& p : o.mesh.positions)
            out += fmt::format("v {} {} {}\n", text(p.x), text(p.y), text(p.z));
        for (const glm::vec2& t : o.mesh.uvs)
            out += fmt::format("vt {} {}\n", text(t.x), text(t.y));
        for (const glm::vec3& n : o.mesh.normals)
            out += fmt::format("vn {} {} {}\n", text(n.x), text(n.y), text(n.z));
        for (const glm::uvec3& t : o.mesh.triangles) {
            out += 'f';
            for (int k = 0; k < 3; ++k) {
                const std::size_t v = base + t[k];
                out += fmt::format(" {}/{}/{}", v, v, v);
            }
            out += '\n';
        }
        base += o.mesh.vertexCount();
    }
    return out;
}

/// tinygltf decodes images as it parses; a mesh needs none of them.
bool skipImage(tg::Image*, const int, std::string*, std::string*, int, int, const unsigned char*,
               int, void*) {
    return true;
}

}  // namespace

ExportFormat exportFormatFor(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (ext == ".gltf") return ExportFormat::Gltf;
    if (ext == ".glb") return ExportFormat::Glb;
    if (ext == ".obj") return ExportFormat::Obj;
    throw Error(path.string(), fmt::format("expected a file name ending in .gltf, .glb or .obj, "
                                           "got the extension '{}'",
                                           path.extension().string()));
}

std::string exportScene(const Scene& scene, ExportFormat format) {
    if (format == ExportFormat::Obj) return exportObj(scene);
    const tg::Model model = buildModel(scene);
    tg::TinyGLTF writer;
    std::ostringstream out;
    if (!writer.WriteGltfSceneToStream(&model, out, true, format == ExportFormat::Glb))
        throw Error(scene.path.string(), "the glTF writer failed");
    return out.str();
}

Mesh loadGltfMesh(const std::filesystem::path& path, const GltfMeshSelector& selector,
                  const std::string& sceneFile, const std::string& pointer) {
    const auto error = [&](const std::string& message) {
        return Error(sceneFile, pointer, fmt::format("glTF file '{}': {}", path.string(), message));
    };
    const std::string bytes = readFileBytes(path, kMaxGltfFileBytes, error);
    if (bytes.size() > std::numeric_limits<unsigned int>::max()) throw error("too large");
    tg::TinyGLTF loader;
    loader.SetImageLoader(&skipImage, nullptr);
    tg::Model model;
    std::string err, warn;
    const std::string base = path.parent_path().string();
    const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    const bool ok =
        binary ? loader.LoadBinaryFromMemory(&model, &err, &warn,
                                             reinterpret_cast<const unsigned char*>(bytes.data()),
                                             static_cast<unsigned int>(bytes.size()), base)
               : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                            static_cast<unsigned int>(bytes.size()), base);
    if (!ok) {
        std::string why = err.empty() ? std::string("not a glTF file") : err;
        while (!why.empty() && (why.back() == '\n' || why.back() == ' ')) why.pop_back();
        std::replace(why.begin(), why.end(), '\n', ' ');
        throw error("cannot parse: " + why);
    }

    // The mesh: by name, else the file's only one.
    std::vector<std::string> names;
    for (const tg::Mesh& m : model.meshes) names.push_back('"' + m.name + '"');
    const tg::Mesh* chosen = nullptr;
    if (selector.name.empty()) {
        if (model.meshes.size() != 1)
            throw error(fmt::format("holds {} meshes; name one with \"mesh\" (meshes: {})",
                                    model.meshes.size(), fmt::join(names, ", ")));
        chosen = &model.meshes[0];
    } else {
        for (const tg::Mesh& m : model.meshes)
            if (m.name == selector.name) {
                if (chosen) throw error(fmt::format("holds two meshes named \"{}\"", m.name));
                chosen = &m;
            }
        if (!chosen)
            throw error(fmt::format(
                "no mesh named \"{}\" (meshes: {})", selector.name,
                names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", "))));
    }

    Mesh mesh;
    for (std::size_t pi = 0; pi < chosen->primitives.size(); ++pi) {
        const tg::Primitive& p = chosen->primitives[pi];
        const std::string where = fmt::format("mesh \"{}\" primitive {}: ", chosen->name, pi);
        if (p.mode != TINYGLTF_MODE_TRIANGLES)
            throw error(where + fmt::format("mode {}, only triangles (mode 4) are read", p.mode));
        // The floats of one attribute, checked: float components, in range, finite.
        const auto readFloats = [&](const std::string& attribute, int type,
                                    int components) -> std::optional<std::vector<float>> {
            const auto it = p.attributes.find(attribute);
            if (it == p.attributes.end()) return std::nullopt;
            if (it->second < 0 || std::size_t(it->second) >= model.accessors.size())
                throw error(where + attribute + ": no such accessor");
            const tg::Accessor& a = model.accessors[std::size_t(it->second)];
            if (a.sparse.isSparse)
                throw error(where + attribute + ": sparse accessors are not read");
            if (a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || a.type != type)
                throw error(where + attribute +
                            fmt::format(": expected {} floats per vertex", components));
            if (a.bufferView < 0 || std::size_t(a.bufferView) >= model.bufferViews.size())
                throw error(where + attribute + ": no buffer view");
            const tg::BufferView& v = model.bufferViews[std::size_t(a.bufferView)];
            if (v.buffer < 0 || std::size_t(v.buffer) >= model.buffers.size())
                throw error(where + attribute + ": no buffer");
            const std::vector<unsigned char>& data = model.buffers[std::size_t(v.buffer)].data;
            const std::size_t element = std::size_t(components) * sizeof(float);
            const std::size_t stride = v.byteStride ? v.byteStride : element;
            const std::size_t start = v.byteOffset + a.byteOffset;
            const std::size_t end = v.byteOffset + v.byteLength;
            if (a.count > 0 &&
                (end > data.size() || start > end || stride < element ||
                 (end - start - element) / stride < a.count - 1 || end - start < element))
                throw error(where + attribute + ": the accessor reaches beyond its buffer");
            std::vector<float> out(a.count * std::size_t(components));
            for (std::size_t k = 0; k < a.count; ++k)
                std::memcpy(&out[k * std::size_t(components)], &data[start + k * stride], element);
            for (const float f : out)
                if (!std::isfinite(f)) throw error(where + attribute + ": a value is not finite");
            return out;
        };
        const auto positions = readFloats("POSITION", TINYGLTF_TYPE_VEC3, 3);
        if (!positions) throw error(where + "no POSITION attribute");
        const std::size_t count = positions->size() / 3;
        for (const float f : *positions)
            if (!(std::abs(f) <= float(kMaxCoordinate)))
                throw error(where + fmt::format("POSITION: a coordinate of magnitude {}; at most "
                                                "{} is allowed",
                                                formatNumber(f), formatNumber(kMaxCoordinate)));
        const auto normals = readFloats("NORMAL", TINYGLTF_TYPE_VEC3, 3);
        auto uvs = readFloats(kSceneUvAttribute, TINYGLTF_TYPE_VEC2, 2);
        bool flipV = false;
        if (!uvs) {
            uvs = readFloats("TEXCOORD_0", TINYGLTF_TYPE_VEC2, 2);
            flipV = true;
        }
        if ((normals && normals->size() / 3 != count) || (uvs && uvs->size() / 2 != count))
            throw error(where + "the attributes have different vertex counts");

        std::vector<std::uint32_t> indices;
        if (p.indices < 0) {
            if (count % 3 != 0) throw error(where + "a vertex count that is not a multiple of 3");
            for (std::size_t k = 0; k < count; ++k) indices.push_back(std::uint32_t(k));
        } else {
            if (std::size_t(p.indices) >= model.accessors.size())
                throw error(where + "indices: no such accessor");
            const tg::Accessor& a = model.accessors[std::size_t(p.indices)];
            if (a.sparse.isSparse || a.type != TINYGLTF_TYPE_SCALAR || a.bufferView < 0 ||
                std::size_t(a.bufferView) >= model.bufferViews.size())
                throw error(where + "indices: expected a scalar accessor with a buffer view");
            std::size_t size = 0;
            if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) size = 1;
            if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) size = 2;
            if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) size = 4;
            if (size == 0) throw error(where + "indices: expected unsigned integers");
            if (a.count % 3 != 0)
                throw error(where + "indices: a count that is not a multiple of 3");
            const tg::BufferView& v = model.bufferViews[std::size_t(a.bufferView)];
            if (v.buffer < 0 || std::size_t(v.buffer) >= model.buffers.size())
                throw error(where + "indices: no buffer");
            const std::vector<unsigned char>& data = model.buffers[std::size_t(v.buffer)].data;
            const std::size_t start = v.byteOffset + a.byteOffset;
            const std::size_t end = v.byteOffset + v.byteLength;
            if (end > data.size() || start > end || (end - start) / size < a.count)
                throw error(where + "indices: the accessor reaches beyond its buffer");
            for (std::size_t k = 0; k < a.count; ++k) {
                std::uint32_t index = 0;
                if (size == 1) index = data[start + k];
                if (size == 2) {
                    std::uint16_t s = 0;
                    std::memcpy(&s, &data[start + 2 * k], 2);
                    index = s;
                }
                if (size == 4) std::memcpy(&index, &data[start + 4 * k], 4);
                if (index >= count)
                    throw error(where + fmt::format("index {} of {} vertices", index, count));
                indices.push_back(index);
            }
        }

        const std::size_t first = mesh.positions.size();
        for (std::size_t k = 0; k < count; ++k) {
            mesh.positions.emplace_back((*positions)[3 * k], (*positions)[3 * k + 1],
                                        (*positions)[3 * k + 2]);
            mesh.normals.push_back(
                normals ? glm::vec3((*normals)[3 * k], (*normals)[3 * k + 1], (*normals)[3 * k + 2])
                        : glm::vec3(0.0f));
            mesh.uvs.push_back(
                uvs ? glm::vec2((*uvs)[2 * k], flipV ? 1.0f - (*uvs)[2 * k + 1] : (*uvs)[2 * k + 1])
                    : glm::vec2(0.0f));
        }
        for (std::size_t k = 0; k < indices.size(); k += 3)
            mesh.triangles.emplace_back(std::uint32_t(first) + indices[k],
                                        std::uint32_t(first) + indices[k + 1],
                                        std::uint32_t(first) + indices[k + 2]);
    }
    // Zero normals (none stored, or zero) become face normals here, degenerate triangles go.
    dropDegenerateTriangles(mesh);
    return mesh;
}

}  // namespace stencilref::scenes
