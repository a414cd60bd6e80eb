// `stencilref export SCENE.json -o FILE.gltf|.glb|.obj`: the scene for another engine
// (scenes/gltf.h; what the file holds is docs/engines.md).

#include <string>

#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/outputs.h"
#include "scenes/gltf.h"
#include "scenes/scenes.h"

namespace stencilref::cli {

CLI::App* addExportCommand(CLI::App& app, ExportOptions& options) {
    CLI::App* sub = app.add_subcommand(
        "export",
        "Write a scene's exact triangles, materials, textures, camera, lights and roles as glTF\n"
        "2.0 (.gltf, .glb) or its triangles as OBJ, for another engine (docs/engines.md)");
    sub->add_option("scene", options.scene, "Scene file (JSON, see scenes/README.md)")
        ->required()
        ->check(CLI::ExistingFile);
    sub->add_option("-o,--output", options.output,
                    "Output file: .gltf (one JSON file, buffer embedded), .glb or .obj")
        ->required()
        ->type_name("FILE")
        ->check(extensionIn({".gltf", ".glb", ".obj"}, "glTF, GLB or OBJ"));
    addMemoryLimitOption(*sub, options.memoryLimit);
    return sub;
}

int runExport(const ExportOptions& options) {
    RunOutputs outputs;
    outputs.protect(options.scene);
    outputs.addText(options.output);
    const scenes::ExportFormat format = scenes::exportFormatFor(options.output);
    const scenes::Scene scene = scenes::loadScene(options.scene, {options.memoryLimit});
    outputs.protect(scene.files);
    outputs.stageText(options.output, scenes::exportScene(scene, format));
    outputs.commit();
    fmt::print("{}: {} objects, {} triangles\n", options.output, scene.objects.size(),
               scene.triangleCount());
    return 0;
}

}  // namespace stencilref::cli
