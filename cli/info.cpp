// `stencilref info SCENE.json`: what a scene holds, as text or JSON.

#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "scenes/scenes.h"

namespace stencilref::cli {
namespace {

using nlohmann::json;

json vec(const glm::vec3& v) { return json::array({v.x, v.y, v.z}); }

std::string text(const glm::vec3& v) { return fmt::format("({:g}, {:g}, {:g})", v.x, v.y, v.z); }

std::string roles(const scenes::Object& o) {
    std::string out;
    if (o.mirror) out += fmt::format(" mirror(reflectance {:g})", o.reflectance);
    if (o.receiver) out += " receiver";
    if (o.castsShadow) out += " caster";
    return out.empty() ? " -" : out;
}

json describe(const scenes::Scene& scene) {
    const scenes::Camera& c = scene.camera;
    json j;
    j["scene"] = scene.path.string();
    j["format"] = scenes::kFormatVersion;
    j["hash"] = scene.contentHash;
    j["camera"] = {{"eye", vec(c.eye)},      {"target", vec(c.target)}, {"up", vec(c.up)},
                   {"fov_y_deg", c.fovYDeg}, {"near", c.nearClip},      {"far", c.farClip},
                   {"width", c.width},       {"height", c.height}};
    j["background"] = vec(scene.background);
    j["ambient"] = vec(scene.ambient);
    j["lights"] = json::array();
    for (const scenes::Light& l : scene.lights) {
        json lj = {{"type", l.type == scenes::LightType::Point ? "point" : "directional"},
                   {"color", vec(l.color)}};
        if (l.type == scenes::LightType::Point)
            lj["position"] = vec(l.position);
        else
            lj["direction"] = vec(l.direction);
        j["lights"].push_back(lj);
    }
    j["shadow"] = scene.shadow
                      ? json{{"light", scene.shadow->light}, {"alpha", scene.shadow->alpha}}
                      : json(nullptr);
    j["objects"] = json::array();
    json mirrors = json::array(), receivers = json::array(), casters = json::array();
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const scenes::Object& o = scene.objects[i];
        json oj = {{"objectId", i + 1},
                   {"name", o.name},
                   {"material", scene.materials[std::size_t(o.material)].name},
                   {"triangles", o.mesh.triangleCount()},
                   {"vertices", o.mesh.vertexCount()},
                   {"mirror", o.mirror},
                   {"receiver", o.receiver},
                   {"casts_shadow", o.castsShadow},
                   {"bounds", {{"min", vec(o.bounds.lo)}, {"max", vec(o.bounds.hi)}}}};
        if (o.mirror) oj["reflectance"] = o.reflectance;
        if (o.mirror || o.receiver)
            oj["plane"] = json::array({o.plane.x, o.plane.y, o.plane.z, o.plane.w});
        j["objects"].push_back(oj);
        if (o.mirror) mirrors.push_back(o.name);
        if (o.receiver) receivers.push_back(o.name);
        if (o.castsShadow) casters.push_back(o.name);
    }
    j["mirrors"] = mirrors;
    j["receivers"] = receivers;
    j["casters"] = casters;
    j["triangles"] = scene.triangleCount();
    const scenes::Bounds b = scene.bounds();
    j["bounds"] = {{"min", vec(b.lo)}, {"max", vec(b.hi)}};
    return j;
}

std::string names(const json& list) {
    std::string out;
    for (const json& n : list) out += (out.empty() ? "" : ", ") + n.get<std::string>();
    return out.empty() ? "none" : out;
}

std::string summary(const scenes::Scene& scene, const json& j) {
    const scenes::Camera& c = scene.camera;
    std::string out = fmt::format("scene      {} (format {}, hash {})\n", scene.path.string(),
                                  scenes::kFormatVersion, scene.contentHash);
    out += fmt::format("camera     {}x{}, eye {}, target {}, fov_y {:g} deg, near {:g}, far {:g}\n",
                       c.width, c.height, text(c.eye), text(c.target), c.fovYDeg, c.nearClip,
                       c.farClip);
    out += fmt::format("lights     {}\n", scene.lights.size());
    for (std::size_t i = 0; i < scene.lights.size(); ++i) {
        const scenes::Light& l = scene.lights[i];
        out += fmt::format(
            "  {}: {} {} colour {}{}\n", i,
            l.type == scenes::LightType::Point ? "point at" : "directional along",
            text(l.type == scenes::LightType::Point ? l.position : l.direction), text(l.color),
            scene.shadow && scene.shadow->light == int(i) ? "  (casts shadows)" : "");
    }
    out += scene.shadow ? fmt::format("shadow     light {}, alpha {:g}\n", scene.shadow->light,
                                      scene.shadow->alpha)
                        : "shadow     none (the scene has no \"shadow\" block)\n";
    out += fmt::format("objects    {} with {} triangles\n", scene.objects.size(),
                       scene.triangleCount());
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const scenes::Object& o = scene.objects[i];
        out += fmt::format("  {:>3} {:<16} {:>9} triangles  material {:<10}{}\n", i + 1, o.name,
                           o.mesh.triangleCount(), scene.materials[std::size_t(o.material)].name,
                           roles(o));
    }
    out += fmt::format("mirrors    {}\n", names(j["mirrors"]));
    out += fmt::format("receivers  {}\n", names(j["receivers"]));
    out += fmt::format("casters    {}\n", names(j["casters"]));
    const scenes::Bounds b = scene.bounds();
    out += fmt::format("bounds     {} .. {}\n", text(b.lo), text(b.hi));
    return out;
}

}  // namespace

Command addInfoCommand(CLI::App& app) {
    struct Options {
        std::string scene;
        std::string json;
    };
    auto options = std::make_shared<Options>();
    CLI::App* sub = app.add_subcommand("info",
                                       "Describe a scene: objects, triangles, mirrors, receivers, "
                                       "casters, lights, bounds");
    sub->add_option("scene", options->scene, "Scene file (JSON, see scenes/README.md)")->required();
    sub->add_option("--json", options->json,
                    "Also write the description as JSON to FILE ('-' = stdout)")
        ->type_name("FILE");
    return {sub, [options] {
                const scenes::Scene scene = scenes::loadScene(options->scene);
                const json j = describe(scene);
                if (options->json != "-") fmt::print("{}", summary(scene, j));
                if (!options->json.empty()) writeTextOutput(options->json, j.dump(2) + "\n");
                return 0;
            }};
}

}  // namespace stencilref::cli
