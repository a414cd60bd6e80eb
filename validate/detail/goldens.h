#pragma once
/// The golden references: checking a fresh reference against the one stored in the repository.

#include <filesystem>
#include <string>

#include "compare/compare.h"
#include "core/image.h"
#include "validate/report.h"

namespace stencilref::validate::detail {

/// What differs first between `golden` and `fresh` (size, channel names in any order, or the
/// first pixel whose bits differ; a NaN equals a NaN), or empty when nothing does.
std::string firstDifference(const Image& golden, const Image& fresh);

/// Checks `fresh` (the reference the run made, `freshName` in the report) against the golden
/// file `golden`: bit for bit when both were made with the same CPU ISA and Embree version, else
/// with compare under `config`. A golden that cannot be read is an errored check.
GoldenCheck checkGolden(const std::filesystem::path& golden, const Image& fresh,
                        const std::string& freshName, compare::CompareConfig config);

}  // namespace stencilref::validate::detail
