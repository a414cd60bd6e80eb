// core/json.h: the one reader of JSON files, its pointers and its short renderings of values.

#include <string>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/json.h"

namespace stencilref {
namespace {

Error parseError(const std::string& text) {
    try {
        parseJson(text, "f.json");
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), "f.json");
        return e;
    }
    ADD_FAILURE() << "no error for " << text;
    return Error({}, {});
}

TEST(JsonPointer, EscapesAsRfc6901Says) {
    EXPECT_EQ(jsonPointer("", "a"), "/a");
    EXPECT_EQ(jsonPointer("/a", std::size_t(3)), "/a/3");
    // RFC 6901, section 3: "~" is written "~0" and "/" is written "~1".
    EXPECT_EQ(jsonPointer("/m", "a/b~c"), "/m/a~1b~0c");
    EXPECT_EQ(jsonPointer("", ""), "/");
}

TEST(ParseJson, KeepsTheFilesKeyOrderAndItsNumbersAsWritten) {
    const JsonDocument d = parseJson(R"({"z": 1, "a": [2.50, 1e-7], "m": {"x~/y": 0.1}})", "f");
    std::string keys;
    for (const auto& [key, value] : d.value.items()) keys += key;
    EXPECT_EQ(keys, "zam");
    EXPECT_EQ(d.written.at("/a/0"), "2.50");
    EXPECT_EQ(d.written.at("/a/1"), "1e-7");
    EXPECT_EQ(d.written.at("/m/x~0~1y"), "0.1");
    EXPECT_EQ(d.written.count("/z"), 0u);  // integers are exact
    EXPECT_EQ(d.value["a"][0].get<double>(), 2.5);
}

TEST(ParseJson, RefusesADuplicateKeyAtItsPointer) {
    const Error e = parseError(R"({"a": {"b": 1, "c": 2, "b": 3}})");
    EXPECT_EQ(e.location(), "/a/b");
    EXPECT_EQ(e.message(), "duplicate key \"b\": each key may appear once in an object");
}

TEST(ParseJson, ReadsNestingToTheLimitAndRefusesOneLevelMore) {
    const std::string limit = std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']');
    EXPECT_NO_THROW(parseJson(limit, "f"));
    const Error e = parseError("[" + limit + "]");
    EXPECT_EQ(e.message(), "JSON nested deeper than 64 levels");
    std::string pointer;
    for (int i = 0; i < kMaxJsonDepth; ++i) pointer += "/0";
    EXPECT_EQ(e.location(), pointer);
}

TEST(ParseJson, ASyntaxErrorIsLocatedByLineAndColumn) {
    const Error e = parseError("{\n  \"a\": 1,\n  oops\n}");
    EXPECT_EQ(e.location(), "line 3, column 3");
    EXPECT_EQ(e.message().rfind("malformed JSON: ", 0), 0u) << e.message();
}

TEST(ShowJson, QuotesShortlyWithTheNumbersAsWritten) {
    const JsonDocument d = parseJson(R"({"v": [1.50, 2, "x"]})", "f");
    EXPECT_EQ(showJson(d.value["v"], "/v", &d.written), "[1.50,2,\"x\"]");
    EXPECT_EQ(showJson(d.value["v"]), "[1.5,2,\"x\"]");
    // At most kMaxShownChars characters; an array cut after 8 values.
    const std::string shown = showJson(Json(std::string(200, 'a')));
    EXPECT_EQ(shown.size(), kMaxShownChars);
    EXPECT_EQ(shown.substr(shown.size() - 3), "...");
    EXPECT_EQ(showJson(Json::parse("[1,2,3,4,5,6,7,8,9,10]")), "[1,2,3,4,5,6,7,8,...]");
}

}  // namespace
}  // namespace stencilref
