// A row's verdict against its expectation.

#include "validate/detail/judge.h"

#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace stencilref::validate::detail {

std::vector<ClassCount> classCounts(const compare::CompareResult& result,
                                    const compare::CompareConfig& config,
                                    const VariantExpectation& expectation) {
    const std::vector<compare::ArtifactClass> failing = compare::failingClasses(result, config);
    std::vector<ClassCount> counts;
    if (!result.diagnosis.ran) return counts;
    for (int k = 1; k <= compare::kClassCount; ++k) {
        const auto cls = compare::ArtifactClass(k);
        ClassCount c;
        c.name = compare::className(cls);
        c.pixels = result.diagnosis.of(cls).pixels;
        if (const auto& box = result.diagnosis.of(cls).box)
            c.box = PixelBox{box->x0, box->y0, box->x1, box->y1};
        c.fails = std::find(failing.begin(), failing.end(), cls) != failing.end();
        c.expected = std::find(expectation.classes.begin(), expectation.classes.end(), c.name) !=
                     expectation.classes.end();
        if (c.pixels > 0 || c.expected) counts.push_back(c);
    }
    return counts;
}

void judge(Row& row, const VariantExpectation& expectation, const compare::CompareResult& result,
           const compare::CompareConfig& config) {
    if (expectation.pass) {
        row.expected = "pass";
        if (result.status == compare::Status::Fail) {
            row.status = RowStatus::Fail;
            row.message = "expected to pass; " + result.reason;
        }
        return;
    }
    row.expected = fmt::format("{}", fmt::join(expectation.classes, ", "));
    std::vector<std::string> missing, unexpected;
    for (const ClassCount& c : row.classes) {
        if (c.expected && !c.fails)
            missing.push_back(c.pixels == 0
                                  ? c.name + " (0 px)"
                                  : fmt::format("{} ({} px, within its budget)", c.name, c.pixels));
        if (!c.expected && c.fails)
            unexpected.push_back(fmt::format("{} ({} px)", c.name, c.pixels));
    }
    for (const std::string& name : expectation.classes)
        if (std::none_of(row.classes.begin(), row.classes.end(),
                         [&](const ClassCount& c) { return c.name == name; }))
            missing.push_back(name + " (0 px)");
    // The shared budget fails compare's verdict although none of its classes need fail alone.
    const auto listed = [&](compare::ArtifactClass cls) {
        return std::find(expectation.classes.begin(), expectation.classes.end(),
                         compare::className(cls)) != expectation.classes.end();
    };
    if (compare::sharedBudgetFails(result, config) &&
        !listed(compare::ArtifactClass::ReflectionMismatch) &&
        !listed(compare::ArtifactClass::MissingShadow) && !listed(compare::ArtifactClass::Other)) {
        // Only the classes with pixels are named (compare's reason words them the same way).
        const bool one = compare::sharedBudgetClasses(result).size() == 1;
        unexpected.push_back(fmt::format(
            "{}{} ({} px, over {} shared budget)", compare::sharedBudgetWords(result),
            one ? "" : " together", compare::sharedBudgetPixels(result), one ? "the" : "their"));
    }
    std::vector<std::string> parts;
    if (!missing.empty()) parts.push_back(fmt::format("not caught: {}", fmt::join(missing, ", ")));
    if (!unexpected.empty())
        parts.push_back(fmt::format("unexpected: {}", fmt::join(unexpected, ", ")));
    if (!parts.empty()) {
        row.status = RowStatus::Fail;
        row.message = fmt::format("{}", fmt::join(parts, "; "));
    }
}

RowMetrics rowMetrics(const compare::Metrics& m) {
    RowMetrics r;
    r.meanError = m.meanError * 255.0;
    r.maxError = m.maxError.value * 255.0;
    r.maxX = m.maxError.x;
    r.maxY = m.maxError.y;
    r.rmse = m.rmse * 255.0;
    r.psnr = m.psnr;
    r.p99 = m.p99 * 255.0;
    r.pixels = m.pixels;
    r.pixelsOverWarn = m.pixelsOverWarn;
    r.pixelsOverFail = m.pixelsOverFail;
    return r;
}

}  // namespace stencilref::validate::detail
