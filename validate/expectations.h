#pragma once
/// The vocabulary of a scene's expectations (scenes/README.md, "Expectations"): the scenes
/// library checks their structure only, since it knows neither the rasterizer's variants nor
/// compare's classes; this unit checks the names against both.

#include <string>
#include <vector>

#include "scenes/scenes.h"

namespace stencilref::validate {

/// The variant names an expectation may give: "stencil", "naive", then each toggle of
/// raster::protectionTable() in table order.
std::vector<std::string> variantNames();

/// compare's artifact class names (compare::className), in class order, "none" excluded.
std::vector<std::string> classNames();

/// Checks every variant and class name of the scene's expectations. Throws stencilref::Error
/// naming the scene file and the JSON pointer of the first unknown name, with a "did you mean"
/// (or the valid names when none is close).
void checkExpectations(const scenes::Scene& scene);

}  // namespace stencilref::validate
