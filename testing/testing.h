#pragma once
/// testing: stencilref's comparison as a GoogleTest assertion, for an engine's own tests.
///
///     EXPECT_TRUE(stencilref::testing::matches(reference, test));
///     EXPECT_TRUE(stencilref::testing::matches("ref.exr", "frame.png"));
///
/// matches() runs compare::compare() and succeeds unless its verdict is fail (a warning fails
/// only with CompareConfig::warnAsError). On failure its message is describe(): the verdict's
/// reason, the failing pixels, every artifact class with its pixel count and bounding box (marking
/// those that fail the verdict), what could not be diagnosed, and the notes and hints. A comparison
/// that cannot be made (different sizes, a missing channel, an unreadable file) fails with the
/// error's line instead of throwing. Header-only; link stencilref::testing (stencilref::compare
/// and GoogleTest).

#include <algorithm>
#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "compare/compare.h"
#include "core/error.h"
#include "core/image.h"

namespace stencilref::testing {

/// The diagnosis of `result` (made with `config`) as the lines a failed matches() prints, each
/// ending in a newline.
inline std::string describe(const compare::CompareResult& result,
                            const compare::CompareConfig& config) {
    using namespace compare;
    std::string text = fmt::format("{}: {}\n", statusName(result.status), result.reason);
    const Metrics& m = result.metrics;
    text += fmt::format("  {} of {} pixels fail (over {:g}/255), {} over warn {:g}/255\n",
                        m.pixelsOverFail, m.pixels, config.failThreshold, m.pixelsOverWarn,
                        config.warnThreshold);
    const Diagnosis& d = result.diagnosis;
    if (d.ran) {
        const std::vector<ArtifactClass> failing = failingClasses(result, config);
        for (const ClassResult& c : d.classes) {
            if (c.pixels == 0) continue;
            text += fmt::format("  {}: {} pixels", className(c.cls), c.pixels);
            if (c.box)
                text += fmt::format(" in ({}, {})–({}, {})", c.box->x0, c.box->y0, c.box->x1,
                                    c.box->y1);
            if (std::find(failing.begin(), failing.end(), c.cls) != failing.end())
                text += ", fails the verdict";
            text += "\n";
        }
        for (const NotDiagnosable& n : d.notDiagnosable)
            text += fmt::format("  not diagnosable: {}: {}\n", className(n.cls), n.reason);
    } else {
        text += "  no diagnosis: the reference carries no AOVs\n";
    }
    for (const std::string& note : result.notes) text += "  note: " + note + "\n";
    for (const std::string& hint : result.hints) text += "  hint: " + hint + "\n";
    return text;
}

/// Whether `test` matches `reference` by compare::compare()'s verdict under `config`; on
/// failure, the message is describe()'s.
inline ::testing::AssertionResult matches(const Image& reference, const Image& test,
                                          const compare::CompareConfig& config = {}) {
    try {
        const compare::CompareResult result = compare::compare(reference, test, config);
        if (result.status != compare::Status::Fail)
            return ::testing::AssertionSuccess() << describe(result, config);
        return ::testing::AssertionFailure() << describe(result, config);
    } catch (const Error& e) {
        return ::testing::AssertionFailure() << "stencilref: error: " << e.what() << "\n";
    }
}

/// matches() of two image files (EXR with its AOVs, or PNG), named by their paths in messages
/// unless `config` names them.
inline ::testing::AssertionResult matches(const std::filesystem::path& reference,
                                          const std::filesystem::path& test,
                                          compare::CompareConfig config = {}) {
    const compare::CompareConfig defaults;
    if (config.referenceName == defaults.referenceName) config.referenceName = reference.string();
    if (config.testName == defaults.testName) config.testName = test.string();
    try {
        const Image referenceImage = readImage(reference);  // the reference first, always
        return matches(referenceImage, readImage(test), config);
    } catch (const Error& e) {
        return ::testing::AssertionFailure() << "stencilref: error: " << e.what() << "\n";
    }
}

}  // namespace stencilref::testing
