#pragma once
/// Judging a row: compare's result against the scene's expectation for the variant.

#include <string>
#include <vector>

#include "compare/compare.h"
#include "validate/expectations.h"
#include "validate/report.h"

namespace stencilref::validate::detail {

/// Every class with pixels or listed in `expectation`, in class order, each marked failing as
/// compare::failingClasses says.
std::vector<ClassCount> classCounts(const compare::CompareResult& result,
                                    const compare::CompareConfig& config,
                                    const VariantExpectation& expectation);

/// Sets the row's expected text, status and message. A variant expected to pass fails when the
/// verdict does. A variant expecting classes passes when each listed class alone fails the
/// verdict and nothing unlisted does: no unlisted class alone, and not the shared budget of
/// reflection_mismatch, missing_shadow and other unless one of those three is listed.
void judge(Row& row, const VariantExpectation& expectation, const compare::CompareResult& result,
           const compare::CompareConfig& config);

/// The row's metrics in 1/255 units.
RowMetrics rowMetrics(const compare::Metrics& m);

}  // namespace stencilref::validate::detail
