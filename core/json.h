#pragma once
/// The one reader of JSON files from outside (scene files, report.json): nlohmann's parser with
/// its SAX interface, building an ordered_json (the file's key order) while it follows the
/// value being read as a JSON pointer, so that it can refuse, located, what nlohmann would
/// accept silently or could not survive: a key given twice in one object (nlohmann keeps the
/// last) and nesting deeper than kMaxJsonDepth (every later walk over the value recurses as deep
/// as the file says). Messages quote values shortly (showJson), their numbers as written.

#include <cstddef>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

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

/// A part of a parsed JSON file that one module keeps, unread, for another that knows its
/// schema: the values and what that module needs to locate its errors in the file. (Line and
/// column are for syntax errors, which parseJson reports before any excerpt exists; a value is
/// located by its JSON pointer.)
struct JsonExcerpt {
    std::string file;     ///< the file, as errors name it
    std::string pointer;  ///< where the excerpt's keys sit in the file ("" the root's keys)
    /// An object: the keys taken, each at jsonPointer(pointer, key) in the file.
    Json value = Json::object();
    WrittenNumbers written;  ///< the floating-point numbers of `value` as written, as in the file
};

/// The keys among `keys` that the root object of `document` (read from `file`) has, in the
/// file's order, with their numbers as written.
JsonExcerpt excerptJson(const JsonDocument& document, const std::string& file,
                        std::span<const char* const> keys);

/// Reads the values of a parsed JSON file as a format expects them, throwing stencilref::Error at
/// the file and the value's JSON pointer with what was expected and what was given (showJson,
/// the numbers as the file wrote them).
class JsonReader {
public:
    JsonReader(std::string file, WrittenNumbers written)
        : m_file(std::move(file)), m_written(std::move(written)) {}

    const std::string& file() const { return m_file; }

    /// `value`, found at `pointer`, shortly for a message, its numbers as the file wrote them.
    std::string shown(const Json& value, const std::string& pointer) const {
        return showJson(value, pointer, &m_written);
    }

    /// Throws the error `message` at `pointer` ("/" for the root).
    [[noreturn]] void fail(const std::string& pointer, const std::string& message) const;

    /// Checks that `value` is an object whose keys are all in `allowed` (else "did you mean");
    /// `what` names it in messages ("the camera").
    void object(const Json& value, const std::string& pointer,
                const std::vector<std::string>& allowed, const std::string& what) const;

    /// A finite number in [lo, hi], described as `expected` in the message.
    double number(const Json& value, const std::string& pointer, double lo, double hi,
                  const std::string& expected) const;

    /// An integer in lo..hi; an integer written as a float (4.0) is one.
    int integer(const Json& value, const std::string& pointer, int lo, int hi) const;

    bool boolean(const Json& value, const std::string& pointer) const;

    /// A non-empty string.
    std::string string(const Json& value, const std::string& pointer) const;

private:
    std::string m_file;
    WrittenNumbers m_written;
};

}  // namespace stencilref
