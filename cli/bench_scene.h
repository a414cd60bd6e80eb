#pragma once
/// The scene `bench trace` and `bench raster` render when given no scene file.

#include "scenes/scenes.h"

namespace stencilref::cli {

/// The heavy benchmark scene: a teapot of `teapotSubdivisions` per patch side (125 gives about
/// one million triangles) on a receiver ground grid, a mirror quad behind it, one point light
/// that casts shadows; 1920 × 1080. Built in code, so that a benchmark needs no file.
scenes::Scene makeBenchScene(int teapotSubdivisions = 125);

}  // namespace stencilref::cli
