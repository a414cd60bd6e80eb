// "Did you mean": the one suggestion every name check gives.

#include <gtest/gtest.h>

#include "core/suggest.h"

namespace stencilref {
namespace {

TEST(Suggest, EditDistanceCountsInsertionsDeletionsAndSubstitutions) {
    EXPECT_EQ(editDistance("", ""), 0u);
    EXPECT_EQ(editDistance("abc", ""), 3u);
    EXPECT_EQ(editDistance("transfrom", "transform"), 2u);
    EXPECT_EQ(editDistance("kitten", "sitting"), 3u);
}

TEST(Suggest, OnlyCloseMatchesAreSuggested) {
    const std::vector<std::string> names{"stencil", "naive", "no-clip-plane"};
    EXPECT_EQ(closestMatch("no-clip-plain", names), "no-clip-plane");
    EXPECT_EQ(closestMatch("stencl", names), "stencil");
    EXPECT_EQ(closestMatch("wireframe", names), "");
    EXPECT_EQ(didYouMean("naiv", names), " (did you mean \"naive\"?)");
    EXPECT_EQ(didYouMean("x", names, "valid variants"),
              " (valid variants: \"stencil\", \"naive\" or \"no-clip-plane\")");
}

TEST(Suggest, QuotedListJoinsWithCommasAndOr) {
    EXPECT_EQ(quotedList({}), "");
    EXPECT_EQ(quotedList({"a"}), "\"a\"");
    EXPECT_EQ(quotedList({"a", "b"}), "\"a\" or \"b\"");
    EXPECT_EQ(quotedList({"a", "b", "c"}), "\"a\", \"b\" or \"c\"");
}

}  // namespace
}  // namespace stencilref
