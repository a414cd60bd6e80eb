// The heavy scene both benchmarks render: built in code so that a benchmark needs no file.

#include "cli/bench_scene.h"

#include <string>
#include <utility>

#include "scenes/meshes.h"

namespace stencilref::cli {

scenes::Scene makeBenchScene(int teapotSubdivisions) {
    using scenes::Material;
    using scenes::Object;
    using scenes::Transform;
    scenes::Scene scene;
    scene.camera.eye = {0.0f, 2.5f, -6.0f};
    scene.camera.target = {0.0f, 0.8f, 0.5f};
    scene.camera.width = 1920;
    scene.camera.height = 1080;
    scene.lights.push_back(
        {scenes::LightType::Point, {2.0f, 6.0f, -2.0f}, {0.0f, -1.0f, 0.0f}, {0.9f, 0.9f, 0.85f}});
    scene.shadow = scenes::ShadowSettings{0, 0.5f};
    scene.materials.push_back(scenes::defaultMaterial());
    Material ground;
    ground.name = "ground";
    ground.albedo = {0.35f, 0.6f, 0.3f};
    scene.materials.push_back(ground);
    Material pot;
    pot.name = "pot";
    pot.albedo = {0.8f, 0.3f, 0.25f};
    scene.materials.push_back(pot);

    auto add = [&](std::string name, scenes::Mesh mesh, int material,
                   const Transform& t) -> Object& {
        Object& o = scene.objects.emplace_back();
        o.name = std::move(name);
        o.mesh = scenes::transformMesh(mesh, t.matrix());
        o.material = material;
        return o;
    };
    Object& floor = add("ground", scenes::makeGrid({12.0f, 12.0f}, {12, 12}), 1, Transform{});
    floor.receiver = true;
    floor.castsShadow = false;
    Object& mirror = add("mirror", scenes::makeQuad({5.0f, 3.0f}), 0,
                         Transform{glm::vec3(1.0f), {0.0f, 180.0f, 0.0f}, {0.0f, 1.5f, 3.0f}});
    mirror.mirror = true;
    mirror.castsShadow = false;
    add("teapot", scenes::makeTeapot(teapotSubdivisions), 2,
        Transform{glm::vec3(0.5f), {0.0f, 30.0f, 0.0f}, {0.0f, 0.0f, 0.5f}});
    for (Object& o : scene.objects) scenes::finishObject(o, "bench scene", "/objects");
    scenes::validateScene(scene, "bench scene");
    return scene;
}

}  // namespace stencilref::cli
