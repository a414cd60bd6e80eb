// The vocabulary check of a scene's expectations (validate/expectations.h).

#include "validate/expectations.h"

#include <algorithm>

#include <fmt/format.h>

#include "compare/compare.h"
#include "core/error.h"
#include "core/suggest.h"
#include "raster/raster.h"

namespace stencilref::validate {

std::vector<std::string> variantNames() {
    std::vector<std::string> names{raster::kStencilVariant, raster::kNaiveVariant};
    for (const raster::ProtectionInfo& info : raster::protectionTable())
        names.emplace_back(info.toggle);
    return names;
}

std::vector<std::string> classNames() {
    std::vector<std::string> names;
    for (int i = 1; i <= compare::kClassCount; ++i)
        names.emplace_back(compare::className(compare::ArtifactClass(i)));
    return names;
}

void checkExpectations(const scenes::Scene& scene) {
    const std::string file = scene.path.string();
    const std::vector<std::string> variants = variantNames();
    const std::vector<std::string> classes = classNames();
    const auto known = [](const std::vector<std::string>& names, const std::string& name) {
        return std::find(names.begin(), names.end(), name) != names.end();
    };
    for (const scenes::ExpectationSet& set : scene.expectations) {
        for (const scenes::VariantExpectation& e : set.expect) {
            if (!known(variants, e.variant))
                throw Error(file, e.pointer,
                            fmt::format("unknown variant \"{}\"", e.variant) +
                                didYouMean(e.variant, variants, "valid variants"));
            for (std::size_t i = 0; i < e.classes.size(); ++i)
                if (!known(classes, e.classes[i]))
                    throw Error(file, fmt::format("{}/{}", e.pointer, i),
                                fmt::format("unknown artifact class \"{}\"", e.classes[i]) +
                                    didYouMean(e.classes[i], classes, "valid classes"));
        }
    }
}

}  // namespace stencilref::validate
