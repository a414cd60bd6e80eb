#pragma once
/// "Did you mean": the one implementation of the suggestion every name check gives (scene keys,
/// validate's variant and class names), and the quoted lists their messages show.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace stencilref {

/// Levenshtein distance between `a` and `b` (insertions, deletions and substitutions of bytes).
std::size_t editDistance(std::string_view a, std::string_view b);

/// The candidate nearest to `word` when it lies within edit distance 2 (the first of those that
/// tie), else empty: only close matches are suggested.
std::string closestMatch(std::string_view word, const std::vector<std::string>& candidates);

/// The names quoted and joined for a message: `"a", "b" or "c"`.
std::string quotedList(const std::vector<std::string>& names);

/// What a message about an unknown `word` ends with: ` (did you mean "x"?)` when a candidate is
/// close, else ` (<validLabel>: "a", "b" or "c")`.
std::string didYouMean(std::string_view word, const std::vector<std::string>& candidates,
                       std::string_view validLabel = "valid");

}  // namespace stencilref
