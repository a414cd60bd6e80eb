#pragma once
// Test support: a tiny copy of the demo scene's layout (32 × 24 pixels, no textures), so that
// runs of `trace` and `raster` through the CLI stay fast.

#include <fstream>
#include <string>

#include "tests/support/run_cli.h"

namespace stencilref::testing {

/// Writes the tiny scene as `tiny.json` into `suite`'s scratch folder; returns its path.
inline std::string writeTinyScene(const std::string& suite) {
    const auto path = scratchPath(suite, "tiny.json");
    std::ofstream(path) << R"({
  "format": 1,
  "camera": {"eye": [0, 2.5, -6], "target": [0, 0.8, 0.5], "width": 32, "height": 24},
  "lights": [{"type": "point", "position": [2.5, 6, -3], "color": [0.9, 0.9, 0.85]}],
  "shadow": {"light": 0, "alpha": 0.5},
  "objects": [
    {"name": "ground", "mesh": {"type": "grid", "size": [10, 10], "divisions": [2, 2]},
     "receiver": true},
    {"name": "mirror", "mesh": {"type": "quad", "size": [4, 3]},
     "transform": {"rotate_deg": [0, 180, 0], "translate": [0, 1.5, 3]},
     "mirror": {"reflectance": 0.9}},
    {"name": "crate", "mesh": {"type": "box", "size": [1, 1, 1]},
     "transform": {"translate": [0, 0.5, 0.5]}}
  ]
})";
    return path.string();
}

}  // namespace stencilref::testing
