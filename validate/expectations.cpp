// The scene's expectations (validate/expectations.h): their schema, then their vocabulary.

#include "validate/expectations.h"

#include <algorithm>
#include <limits>
#include <unordered_set>

#include <fmt/format.h>

#include "compare/compare.h"
#include "core/error.h"
#include "core/json.h"
#include "core/suggest.h"
#include "raster/raster.h"
#include "scenes/limits.h"

namespace stencilref::validate {
namespace {

ThresholdOverrides readThresholds(const JsonReader& r, const Json& j, const std::string& p) {
    r.object(j, p, {"fail", "warn", "fail_percent", "edge_radius", "edge_budget"},
             "the thresholds");
    // The ranges compare checks (compare::CompareConfig).
    constexpr double kLargest = std::numeric_limits<double>::max();
    const std::string percentage =
        fmt::format("a percentage in [0, {}]", formatNumber(compare::kMaxPercent));
    ThresholdOverrides t;
    if (j.contains("fail"))
        t.fail = r.number(j["fail"], jsonPointer(p, "fail"), 0.0, kLargest,
                          "a non-negative number (1/255 units)");
    if (j.contains("warn"))
        t.warn = r.number(j["warn"], jsonPointer(p, "warn"), 0.0, kLargest,
                          "a non-negative number (1/255 units)");
    if (j.contains("fail_percent"))
        t.failPercent = r.number(j["fail_percent"], jsonPointer(p, "fail_percent"), 0.0,
                                 compare::kMaxPercent, percentage);
    if (j.contains("edge_radius"))
        t.edgeRadius =
            r.integer(j["edge_radius"], jsonPointer(p, "edge_radius"), 0, compare::kMaxEdgeRadius);
    if (j.contains("edge_budget"))
        t.edgeBudget = r.number(j["edge_budget"], jsonPointer(p, "edge_budget"), 0.0,
                                compare::kMaxPercent, percentage);
    return t;
}

/// `over`'s values where it has them, else `base`'s: a set's thresholds over the top level's.
ThresholdOverrides mergeThresholds(const ThresholdOverrides& base, const ThresholdOverrides& over) {
    ThresholdOverrides t = base;
    if (over.fail) t.fail = over.fail;
    if (over.warn) t.warn = over.warn;
    if (over.failPercent) t.failPercent = over.failPercent;
    if (over.edgeBudget) t.edgeBudget = over.edgeBudget;
    if (over.edgeRadius) t.edgeRadius = over.edgeRadius;
    return t;
}

ReferenceSettings readReference(const JsonReader& r, const Json& j, const std::string& p) {
    r.object(j, p, {"max_depth"}, "the reference settings");
    ReferenceSettings settings;
    if (j.contains("max_depth"))
        settings.maxDepth =
            r.integer(j["max_depth"], jsonPointer(p, "max_depth"), 0, scenes::kMaxMirrorDepth);
    return settings;
}

/// An `expect` block: variant → "pass" or a non-empty list of classes, each listed once (a hashed
/// set: a list of n classes costs n look-ups, not n² / 2 comparisons).
std::vector<VariantExpectation> readExpect(const JsonReader& r, const Json& j,
                                           const std::string& p) {
    if (!j.is_object())
        r.fail(p, fmt::format("expected the expectations of variants (a JSON object such as "
                              "{{\"stencil\": \"pass\"}}), got {}",
                              r.shown(j, p)));
    if (j.empty()) r.fail(p, "an \"expect\" block needs at least one variant");
    std::vector<VariantExpectation> out;
    for (const auto& [variant, value] : j.items()) {
        const std::string q = jsonPointer(p, variant);
        if (variant.empty()) r.fail(q, "a variant name must not be empty");
        const std::string expected =
            "\"pass\" or a non-empty list of the artifact classes that must fail it";
        VariantExpectation e;
        e.variant = variant;
        e.pointer = q;
        if (value.is_string()) {
            if (value.get<std::string>() != "pass")
                r.fail(q, fmt::format("expected {}, got {}", expected, r.shown(value, q)));
            e.pass = true;
        } else if (value.is_array() && !value.empty()) {
            std::unordered_set<std::string> listed;
            for (std::size_t i = 0; i < value.size(); ++i) {
                std::string cls = r.string(value[i], jsonPointer(q, i));
                if (!listed.insert(cls).second)
                    r.fail(jsonPointer(q, i), fmt::format("class \"{}\" is listed twice", cls));
                e.classes.push_back(std::move(cls));
            }
        } else {
            r.fail(q, fmt::format("expected {}, got {}", expected, r.shown(value, q)));
        }
        out.push_back(std::move(e));
    }
    return out;
}

}  // namespace

std::vector<ExpectationSet> readExpectations(const scenes::Scene& scene) {
    std::vector<ExpectationSet> sets;
    if (!scene.expect) return sets;
    const JsonExcerpt& excerpt = *scene.expect;
    const JsonReader r(excerpt.file, excerpt.written);
    const Json& doc = excerpt.value;
    const auto at = [&](const char* key) { return jsonPointer(excerpt.pointer, key); };

    ThresholdOverrides defaults;
    if (doc.contains("thresholds"))
        defaults = readThresholds(r, doc["thresholds"], at("thresholds"));
    if (doc.contains("expectations")) {
        for (const char* key : {"expect", "reference"})
            if (doc.contains(key))
                r.fail(at(key),
                       fmt::format("a top-level \"{}\" cannot be combined with \"expectations\" "
                                   "(give each expectation set its own)",
                                   key));
        const Json& list = doc["expectations"];
        const std::string listAt = at("expectations");
        if (!list.is_array() || list.empty())
            r.fail(listAt, fmt::format("expected a non-empty array of expectation sets, got {}",
                                       r.shown(list, listAt)));
        for (std::size_t i = 0; i < list.size(); ++i) {
            const std::string p = jsonPointer(listAt, i);
            const Json& j = list[i];
            r.object(j, p, {"reference", "expect", "thresholds"}, "an expectation set");
            if (!j.contains("expect")) r.fail(p, "an expectation set needs an \"expect\" block");
            ExpectationSet set;
            set.pointer = p;
            if (j.contains("reference"))
                set.reference = readReference(r, j["reference"], jsonPointer(p, "reference"));
            set.thresholds = defaults;
            if (j.contains("thresholds"))
                set.thresholds = mergeThresholds(
                    defaults, readThresholds(r, j["thresholds"], jsonPointer(p, "thresholds")));
            set.expect = readExpect(r, j["expect"], jsonPointer(p, "expect"));
            sets.push_back(std::move(set));
        }
        return sets;
    }
    if (!doc.contains("expect")) {
        for (const char* key : {"reference", "thresholds"})
            if (doc.contains(key))
                r.fail(at(key), fmt::format("\"{}\" applies to expectations, and the scene has no "
                                            "\"expect\" or \"expectations\"",
                                            key));
        return sets;
    }
    ExpectationSet set;
    set.pointer = excerpt.pointer;
    if (doc.contains("reference"))
        set.reference = readReference(r, doc["reference"], at("reference"));
    set.thresholds = defaults;
    set.expect = readExpect(r, doc["expect"], at("expect"));
    sets.push_back(std::move(set));
    return sets;
}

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

void checkExpectations(const std::vector<ExpectationSet>& sets, const std::string& file) {
    const std::vector<std::string> variants = variantNames();
    const std::vector<std::string> classes = classNames();
    const auto known = [](const std::vector<std::string>& names, const std::string& name) {
        return std::find(names.begin(), names.end(), name) != names.end();
    };
    for (const ExpectationSet& set : sets) {
        for (const VariantExpectation& e : set.expect) {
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
