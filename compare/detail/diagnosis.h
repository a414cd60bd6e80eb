#pragma once
// Private to compare/: the diagnosis pass, which gives each failing pixel its artifact class
// (compare/diagnosis.cpp).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "compare/compare.h"
#include "compare/detail/pixels.h"
#include "core/aov.h"
#include "core/image.h"

namespace stencilref::compare::detail {

/// Inputs of the diagnosis pass (compare/diagnosis.cpp).
struct DiagnosisInput {
    const Image* reference = nullptr;
    const Image* test = nullptr;
    const CompareConfig* config = nullptr;
    ColourPlanes referenceColour, testColour;
    std::vector<ComparedAov> aovs;
    const std::uint8_t* state = nullptr;  ///< PixelState bits per pixel
    std::optional<double> shadowAlpha;
    /// The reference's metadata says its scene has no shadow (shadowAlpha "none"): no shadow
    /// class can occur.
    bool shadowless = false;
    int subpixelBits = kDefaultSubpixelBits;  ///< the precision the positional envelope assumes
};

/// Classifies every failing pixel. `classMap` receives the class of every pixel.
Diagnosis diagnose(const DiagnosisInput& input, std::vector<ArtifactClass>& classMap);

/// The AOVs a reference needs for the diagnosis.
inline constexpr std::array<const char*, 5> kDiagnosisAovs = {
    aov::kMirror, aov::kObjectId, aov::kReceiver, aov::kShadow, aov::kZ};

/// The names of the kDiagnosisAovs that `channels` lacks.
std::vector<std::string> missingDiagnosisAovs(const std::vector<std::string>& channels);

}  // namespace stencilref::compare::detail
