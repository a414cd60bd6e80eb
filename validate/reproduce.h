#pragma once
/// How to reproduce a row, as settings: the steps that remake its files one command at a time.
/// The library says what to run and with which settings; the CLI (cli/reproduce.h) turns the
/// steps into shell commands, with its own flag names and POSIX quoting. Every path is relative
/// to the report folder, where the commands run (or a folder beside it: the scene paths climb
/// out of the report by `..`).

#include <string>
#include <variant>
#include <vector>

#include "compare/compare.h"

namespace stencilref::validate {

/// Makes the row's folder, so that the renders have somewhere to go.
struct MakeFolderStep {
    std::string folder;
};

/// The ray-traced reference with its layers and virtual images, as an EXR.
struct TraceStep {
    std::string scene;
    std::string output;
    int spp = 1;
    int maxDepth = 1;
};

/// The stencil rasterizer's variant, as an EXR.
struct RasterStep {
    std::string scene;
    std::string variant;  ///< "stencil", "naive" or toggles joined by commas (raster.h)
    int spp = 1;
    std::string output;
};

/// A note, not a command: the user's image that the row judged (its copy in the report is what
/// the comparison step reads).
struct TestImageStep {
    std::string file;  ///< the user's file, relative to the report folder
};

/// The comparison with its maps.
struct CompareStep {
    std::string reference;
    std::string test;
    /// The thresholds (fail, warn, failPercent, edgeRadius, edgeBudget) and subpixelBits; the
    /// rest is unused.
    compare::CompareConfig config;
    std::string diffMap;
    double diffScale = 10.0;
    std::string classMap;
};

/// One step of a row's reproduction.
using ReproduceStep =
    std::variant<MakeFolderStep, TraceStep, RasterStep, TestImageStep, CompareStep>;

}  // namespace stencilref::validate
