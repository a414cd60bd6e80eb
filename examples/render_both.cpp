// The C++ API in one page: load a scene and look at what both renderers will read.
// (Rendering and comparing are added here as the raster/, raytrace/ and compare/ modules land.)
//
//   render_both SCENE.json

#include <cstdio>

#include "core/error.h"
#include "scenes/scenes.h"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: render_both SCENE.json\n");
        return 2;
    }
    try {
        // 1. Parse and validate: a Scene is world-space triangles plus camera, lights, materials.
        const stencilref::scenes::Scene scene = stencilref::scenes::loadScene(argv[1]);
        std::printf("%s: %zu objects, %zu triangles\n", argv[1], scene.objects.size(),
                    scene.triangleCount());
    } catch (const stencilref::Error& e) {
        // 2. Every bad input is one Error naming the file and the JSON pointer.
        std::fprintf(stderr, "render_both: error: %s\n", e.what());
        return 2;
    }
    return 0;
}
