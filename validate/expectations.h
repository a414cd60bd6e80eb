#pragma once
/// What `stencilref validate` expects of a scene (scenes/README.md, "Expectations"): the schema
/// of the scene file's expectation keys (scenes::kExpectKeys), which the scenes library keeps
/// unread (scenes::Scene::expect), read here with errors at their JSON pointers, and their
/// vocabulary, checked against the rasterizer's variants and compare's classes.

#include <optional>
#include <string>
#include <vector>

#include "scenes/scenes.h"

namespace stencilref::validate {

/// What validate expects of one variant against one reference (scene key `expect`).
struct VariantExpectation {
    std::string variant;               ///< "stencil", "naive" or a toggle ("no-clip-plane")
    bool pass = false;                 ///< "pass"
    std::vector<std::string> classes;  ///< otherwise the classes that must fail it, as written
    std::string pointer;               ///< JSON pointer of the value, for messages
};

/// compare's thresholds a scene overrides (scene key `thresholds`); unset: compare's default
/// (compare::CompareConfig). The ranges are compare's (compare::kMaxPercent, kMaxEdgeRadius).
struct ThresholdOverrides {
    std::optional<double> fail;         ///< `fail`: 1/255 units, >= 0
    std::optional<double> warn;         ///< `warn`: 1/255 units, >= 0
    std::optional<double> failPercent;  ///< `fail_percent`: percent of the image
    std::optional<double> edgeBudget;   ///< `edge_budget`: percent of the image
    std::optional<int> edgeRadius;      ///< `edge_radius`: pixels
};

/// The reference ray tracer's settings a scene overrides (scene key `reference`).
struct ReferenceSettings {
    std::optional<int> maxDepth;  ///< `max_depth`: mirror reflections, 0..kMaxMirrorDepth
};

/// One reference and what each variant must show against it.
struct ExpectationSet {
    ReferenceSettings reference;
    ThresholdOverrides thresholds;           ///< top-level thresholds merged in
    std::vector<VariantExpectation> expect;  ///< in the file's order
    std::string pointer;                     ///< "" for the top-level form, "/expectations/<i>"
};

/// Reads the scene's expectations (scenes::Scene::expect): a top-level `expect` (with
/// `reference`), or `expectations`, a list of sets; top-level `thresholds` apply to every set
/// under the set's own. Checks their structure, not their names (checkExpectations). Empty when
/// the scene expects nothing. Throws stencilref::Error naming the scene file and the JSON pointer
/// of the offending value.
std::vector<ExpectationSet> readExpectations(const scenes::Scene& scene);

/// The variant names an expectation may give: "stencil", "naive", then each toggle of
/// raster::protectionTable() in table order.
std::vector<std::string> variantNames();

/// compare's artifact class names (compare::className), in class order, "none" excluded.
std::vector<std::string> classNames();

/// Checks every variant and class name of `sets`, read from `file`. Throws stencilref::Error
/// naming the file and the JSON pointer of the first unknown name, with a "did you mean" (or
/// the valid names when none is close).
void checkExpectations(const std::vector<ExpectationSet>& sets, const std::string& file);

}  // namespace stencilref::validate
