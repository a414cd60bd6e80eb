// "Did you mean" for every name check (core/suggest.h).

#include "core/suggest.h"

#include <algorithm>

#include <fmt/format.h>

namespace stencilref {

std::size_t editDistance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
            diagonal = up;
        }
    }
    return row[b.size()];
}

std::string closestMatch(std::string_view word, const std::vector<std::string>& candidates) {
    std::string best;
    std::size_t bestDistance = 3;  // suggest only close matches
    for (const std::string& candidate : candidates) {
        const std::size_t d = editDistance(word, candidate);
        if (d < bestDistance) bestDistance = d, best = candidate;
    }
    return best;
}

std::string quotedList(const std::vector<std::string>& names) {
    std::string out;
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (i) out += i + 1 == names.size() ? " or " : ", ";
        out += '"' + names[i] + '"';
    }
    return out;
}

std::string didYouMean(std::string_view word, const std::vector<std::string>& candidates,
                       std::string_view validLabel) {
    const std::string best = closestMatch(word, candidates);
    return best.empty() ? fmt::format(" ({}: {})", validLabel, quotedList(candidates))
                        : fmt::format(" (did you mean \"{}\"?)", best);
}

}  // namespace stencilref
