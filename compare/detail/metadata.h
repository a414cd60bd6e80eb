#pragma once
// Private to compare/: the provenance check of a pair (compare/metadata.cpp).

#include <string>
#include <vector>

#include "compare/compare.h"

namespace stencilref::compare::detail {

/// What the metadata of the pair said (compare/metadata.cpp). Throws stencilref::Error when one
/// image's metadata contradicts itself, or the pair must be refused.
ProvenanceReport checkProvenance(const ImageInfo& reference, const ImageInfo& test,
                                 const CompareConfig& config, std::vector<std::string>& notes);

}  // namespace stencilref::compare::detail
