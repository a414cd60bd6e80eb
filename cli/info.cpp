// `stencilref info SCENE.json`: what a scene holds, as text or JSON.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/json.h"
#include "cli/outputs.h"
#include "core/error.h"
#include "scenes/scenes.h"

namespace stencilref::cli {
namespace {

using Vec3 = std::array<float, 3>;

Vec3 toArray(const glm::vec3& v) { return {v.x, v.y, v.z}; }

/// An axis-aligned box, world space.
struct BoundsDescription {
    Vec3 min{};
    Vec3 max{};
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(BoundsDescription, min, max)

BoundsDescription describeBounds(const scenes::Bounds& b) { return {toArray(b.lo), toArray(b.hi)}; }

/// The camera; fovYDeg in degrees, near and far view-space depths.
struct CameraDescription {
    Vec3 eye{};
    Vec3 target{};
    Vec3 up{};
    float fovYDeg = 0.0f;
    float near = 0.0f;
    float far = 0.0f;
    int width = 0;
    int height = 0;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(CameraDescription, eye, target, up, fovYDeg, near, far, width,
                                   height)

/// A light: "point" with a position, or "directional" with a direction.
struct LightDescription {
    std::string type;
    Vec3 color{};
    std::optional<Vec3> position;   ///< point lights only (the key is absent otherwise)
    std::optional<Vec3> direction;  ///< directional lights only (the key is absent otherwise)
};

void to_json(nlohmann::json& j, const LightDescription& l) {
    j = {{"type", l.type}, {"color", l.color}};
    if (l.position) j["position"] = *l.position;
    if (l.direction) j["direction"] = *l.direction;
}

/// The scene's shadow block: the index of the shadow light and the shadow's alpha.
struct ShadowDescription {
    int light = 0;
    float alpha = 0.0f;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ShadowDescription, light, alpha)

/// One object, with its roles and its tessellated size.
struct ObjectDescription {
    std::size_t objectId = 0;  ///< the objectId AOV's value: its index in the scene plus 1
    std::string name;
    std::string material;
    std::size_t triangles = 0;
    std::size_t vertices = 0;
    bool mirror = false;
    bool receiver = false;
    bool castsShadow = false;
    BoundsDescription bounds;
    std::optional<float> reflectance;  ///< mirrors only (the key is absent otherwise)
    /// Mirrors and receivers only (the key is absent otherwise): (a, b, c, d), n·p + d = 0.
    std::optional<std::array<float, 4>> plane;
};

void to_json(nlohmann::json& j, const ObjectDescription& o) {
    j = {{"objectId", o.objectId}, {"name", o.name},
         {"material", o.material}, {"triangles", o.triangles},
         {"vertices", o.vertices}, {"mirror", o.mirror},
         {"receiver", o.receiver}, {"castsShadow", o.castsShadow},
         {"bounds", o.bounds}};
    if (o.reflectance) j["reflectance"] = *o.reflectance;
    if (o.plane) j["plane"] = *o.plane;
}

/// `info --json`: the whole description.
struct SceneDescription {
    std::string scene;  ///< the scene file as given
    int format = 0;     ///< the scene format version
    std::string hash;   ///< FNV-1a 64 of the scene file, 16 hex digits
    CameraDescription camera;
    Vec3 background{};
    Vec3 ambient{};
    std::vector<LightDescription> lights;
    std::optional<ShadowDescription> shadow;  ///< null without a "shadow" block
    std::vector<ObjectDescription> objects;
    std::vector<std::string> mirrors;    ///< object names
    std::vector<std::string> receivers;  ///< object names
    std::vector<std::string> casters;    ///< object names
    std::size_t triangles = 0;
    BoundsDescription bounds;
};

// By hand: NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE would also need a from_json of the members above.
void to_json(nlohmann::json& j, const SceneDescription& d) {
    j = {{"scene", d.scene},         {"format", d.format},         {"hash", d.hash},
         {"camera", d.camera},       {"background", d.background}, {"ambient", d.ambient},
         {"lights", d.lights},       {"shadow", d.shadow},         {"objects", d.objects},
         {"mirrors", d.mirrors},     {"receivers", d.receivers},   {"casters", d.casters},
         {"triangles", d.triangles}, {"bounds", d.bounds}};
}

SceneDescription describeScene(const scenes::Scene& scene) {
    const scenes::Camera& c = scene.camera;
    SceneDescription d;
    d.scene = scene.path.string();
    d.format = scenes::kFormatVersion;
    d.hash = scene.contentHash;
    d.camera = {toArray(c.eye), toArray(c.target), toArray(c.up), c.fovYDeg,
                c.nearClip,     c.farClip,         c.width,       c.height};
    d.background = toArray(scene.background);
    d.ambient = toArray(scene.ambient);
    for (const scenes::Light& l : scene.lights) {
        LightDescription& ld = d.lights.emplace_back();
        ld.color = toArray(l.color);
        if (l.type == scenes::LightType::Point) {
            ld.type = "point";
            ld.position = toArray(l.position);
        } else {
            ld.type = "directional";
            ld.direction = toArray(l.direction);
        }
    }
    if (scene.shadow) d.shadow = ShadowDescription{scene.shadow->light, scene.shadow->alpha};
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const scenes::Object& o = scene.objects[i];
        ObjectDescription& od = d.objects.emplace_back();
        od.objectId = i + 1;
        od.name = o.name;
        od.material = scene.materials[std::size_t(o.material)].name;
        od.triangles = o.mesh.triangleCount();
        od.vertices = o.mesh.vertexCount();
        od.mirror = o.mirror;
        od.receiver = o.receiver;
        od.castsShadow = o.castsShadow;
        od.bounds = describeBounds(o.bounds);
        if (o.mirror) od.reflectance = o.reflectance;
        if (o.mirror || o.receiver) od.plane = {o.plane.x, o.plane.y, o.plane.z, o.plane.w};
        if (o.mirror) d.mirrors.push_back(o.name);
        if (o.receiver) d.receivers.push_back(o.name);
        if (o.castsShadow) d.casters.push_back(o.name);
    }
    d.triangles = scene.triangleCount();
    d.bounds = describeBounds(scene.bounds());
    return d;
}

std::string formatVec(const glm::vec3& v) {
    return fmt::format("({}, {}, {})", formatNumber(v.x), formatNumber(v.y), formatNumber(v.z));
}

std::string formatRoles(const scenes::Object& o) {
    std::string out;
    if (o.mirror) out += fmt::format(" mirror(reflectance {})", formatNumber(o.reflectance));
    if (o.receiver) out += " receiver";
    if (o.castsShadow) out += " caster";
    return out.empty() ? " -" : out;
}

std::string joinNames(const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& n : names)
        out += (out.empty() ? "" : ", ") + escapeControlCharacters(n);
    return out.empty() ? "none" : out;
}

std::string formatSummary(const scenes::Scene& scene, const SceneDescription& d) {
    const scenes::Camera& c = scene.camera;
    // Numbers in their shortest exact form and names escaped: each line shows what the scene
    // holds, and a name cannot start a line of its own.
    std::string out = fmt::format("scene      {} (format {}, hash {})\n",
                                  escapeControlCharacters(scene.path.string()),
                                  scenes::kFormatVersion, scene.contentHash);
    out += fmt::format("camera     {}x{}, eye {}, target {}, fov_y {} deg, near {}, far {}\n",
                       c.width, c.height, formatVec(c.eye), formatVec(c.target),
                       formatNumber(c.fovYDeg), formatNumber(c.nearClip), formatNumber(c.farClip));
    out += fmt::format("lights     {}\n", scene.lights.size());
    for (std::size_t i = 0; i < scene.lights.size(); ++i) {
        const scenes::Light& l = scene.lights[i];
        out +=
            fmt::format("  {}: {} {} colour {}{}\n", i,
                        l.type == scenes::LightType::Point ? "point at" : "directional along",
                        formatVec(l.type == scenes::LightType::Point ? l.position : l.direction),
                        formatVec(l.color),
                        scene.shadow && scene.shadow->light == int(i) ? "  (casts shadows)" : "");
    }
    out += scene.shadow ? fmt::format("shadow     light {}, alpha {}\n", scene.shadow->light,
                                      formatNumber(scene.shadow->alpha))
                        : "shadow     none (the scene has no \"shadow\" block)\n";
    out += fmt::format("objects    {} with {} triangles\n", scene.objects.size(),
                       scene.triangleCount());
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const scenes::Object& o = scene.objects[i];
        out += fmt::format("  {:>3} {:<16} {:>9} triangles  material {:<10}{}\n", i + 1,
                           escapeControlCharacters(o.name), o.mesh.triangleCount(),
                           escapeControlCharacters(scene.materials[std::size_t(o.material)].name),
                           formatRoles(o));
    }
    out += fmt::format("mirrors    {}\n", joinNames(d.mirrors));
    out += fmt::format("receivers  {}\n", joinNames(d.receivers));
    out += fmt::format("casters    {}\n", joinNames(d.casters));
    const scenes::Bounds b = scene.bounds();
    out += fmt::format("bounds     {} .. {}\n", formatVec(b.lo), formatVec(b.hi));
    return out;
}

}  // namespace

CLI::App* addInfoCommand(CLI::App& app, InfoOptions& options) {
    CLI::App* sub = app.add_subcommand("info",
                                       "Describe a scene: objects, triangles, mirrors, receivers, "
                                       "casters, lights, bounds");
    sub->add_option("scene", options.scene, "Scene file (JSON, see scenes/README.md)")->required();
    sub->add_option("--json", options.json,
                    "Also write the description as JSON to FILE ('-' = stdout, then no text; "
                    "default: none)")
        ->type_name("FILE");
    addMemoryLimitOption(*sub, options.memoryLimit);
    return sub;
}

int runInfo(const InfoOptions& options) {
    RunOutputs outputs;
    outputs.protect(options.scene);
    outputs.addText(options.json);
    const scenes::Scene scene = scenes::loadScene(options.scene, {options.memoryLimit});
    outputs.protect(scene.files);
    const SceneDescription description = describeScene(scene);
    outputs.stageText(options.json, jsonText(nlohmann::json(description)));
    outputs.commit();
    if (options.json != "-") fmt::print("{}", formatSummary(scene, description));
    return 0;
}

}  // namespace stencilref::cli
