#pragma once
/// The one reader of JSON files from outside (scene files, report.json): nlohmann's parser with
/// its SAX interface, building an ordered_json (the file's key order) while it follows the
/// value being read as a JSON pointer, so that it can refuse, located, what nlohmann would
/// accept silently or could not survive: a key given twice in one object (nlohmann keeps the
/// last) and nesting deeper than kMaxJsonDepth (every later walk over the value recurses as deep
/// as the file says). Messages quote values shortly (showJson), their numbers as written.

#include <cstddef>
#include <map>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace stencilref {

/// A JSON value with its objects' keys in the file's order.
using Json = nlohmann::ordered_json;

/// The deepest nesting of arrays and objects in a JSON file read (no scene or report needs
/// more than a few levels).
inline constexpr int kMaxJsonDepth = 64;
/// The most characters of a value a message quotes (showJson); the rest is "...".
inline constexpr std::size_t kMaxShownChars = 60;

/// The text of every floating-point number of a file as it was written ("1e-7", "179.999999",
/// "2.50"), by its JSON pointer: messages quote what the user wrote, not a rendering of the
/// double it became.
using WrittenNumbers = std::map<std::string, std::string>;

/// A parsed JSON file.
struct JsonDocument {
    Json value;
    WrittenNumbers written;
};

/// Parses `text`, the contents of `file`. Throws stencilref::Error at `file`: "line L, column
/// C" and "malformed JSON: <nlohmann's reason>" for a syntax error; the JSON pointer of the key
/// given twice or of the value nested too deep.
JsonDocument parseJson(std::string_view text, const std::string& file);

/// `pointer` (a JSON pointer, "" for the root) extended by an object's `key`, escaped as RFC
/// 6901 requires ("~" → "~0", "/" → "~1"), or by an array's `index`.
std::string jsonPointer(const std::string& pointer, const std::string& key);
std::string jsonPointer(const std::string& pointer, std::size_t index);

/// A short rendering of `value` (found at `pointer`) for messages: JSON of at most
/// kMaxShownChars characters, an array or object cut after a few values, its floating-point
/// numbers as `written` holds them where it does. Never the dump of a whole large value.
std::string showJson(const Json& value, const std::string& pointer = {},
                     const WrittenNumbers* written = nullptr);

}  // namespace stencilref
