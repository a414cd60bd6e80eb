#include "core/json.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include <fmt/format.h>

#include "core/error.h"
#include "core/suggest.h"

namespace stencilref {

namespace {

/// Of an array or object, the values showJson quotes; the rest is "...".
constexpr std::size_t kShownValues = 8;

/// "line L, column C" of byte offset `byte` (1-based, as nlohmann reports it) in `text`.
std::string lineColumn(std::string_view text, std::size_t byte) {
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i + 1 < byte && i < text.size(); ++i) {
        if (text[i] == '\n')
            ++line, column = 1;
        else
            ++column;
    }
    return fmt::format("line {}, column {}", line, column);
}

/// A SAX consumer of nlohmann::ordered_json::sax_parse (the interface of nlohmann::json_sax)
/// that builds the document and knows the JSON pointer of the value being read.
class DocumentBuilder {
public:
    DocumentBuilder(const std::string& file, JsonDocument& document)
        : m_file(file), m_document(document) {}

    bool null() { return add(nullptr); }
    bool boolean(bool b) { return add(b); }
    bool number_integer(Json::number_integer_t n) { return add(n); }
    bool number_unsigned(Json::number_unsigned_t n) { return add(n); }
    bool number_float(Json::number_float_t x, const Json::string_t& text) {
        m_document.written[pointer()] = text;
        return add(x);
    }
    bool string(Json::string_t& text) { return add(std::move(text)); }
    bool binary(Json::binary_t& bytes) { return add(Json::binary(std::move(bytes))); }
    bool start_object(std::size_t) { return start(Json::object()); }
    bool start_array(std::size_t) { return start(Json::array()); }
    bool end_object() { return end(); }
    bool end_array() { return end(); }
    bool key(Json::string_t& name) {
        Frame& frame = m_frames.back();
        frame.key = name;
        if (!frame.keys.insert(name).second)
            throw Error(m_file, pointer(),
                        fmt::format("duplicate key {}: each key may appear once in an object",
                                    showJson(Json(name))));
        return true;
    }
    template <class Exception>
    bool parse_error(std::size_t, const std::string&, const Exception& e) {
        throw e;
    }

private:
    struct Frame {
        Json* value;                 ///< the array or object being filled
        std::set<std::string> keys;  ///< objects: the keys seen so far
        std::string key;             ///< objects: the current key
    };

    /// Where the parser is: the value being read ("/" for the root). An open container is the
    /// last value of its parent array; the value being read is not placed in its array yet.
    std::string pointer() const {
        std::string p;
        for (std::size_t i = 0; i < m_frames.size(); ++i) {
            const Json& value = *m_frames[i].value;
            const bool open = i + 1 < m_frames.size();
            p = value.is_object() ? jsonPointer(p, m_frames[i].key)
                                  : jsonPointer(p, value.size() - (open ? 1 : 0));
        }
        return p.empty() ? "/" : p;
    }

    /// Places `value` where the parser is and returns it there.
    Json& place(Json value) {
        if (m_frames.empty()) return m_document.value = std::move(value);
        Frame& frame = m_frames.back();
        if (frame.value->is_array()) {
            frame.value->push_back(std::move(value));
            return frame.value->back();
        }
        // The key is new (key() refuses a repeated one): appended without ordered_map's linear
        // search for it, which would make an object of n keys cost n² / 2 comparisons.
        auto& object = frame.value->get_ref<Json::object_t&>();
        object.emplace_back(frame.key, std::move(value));
        return object.back().second;
    }

    bool add(Json value) {
        place(std::move(value));
        return true;
    }

    bool start(Json container) {
        if (m_frames.size() >= std::size_t(kMaxJsonDepth))
            throw Error(m_file, pointer(),
                        fmt::format("JSON nested deeper than {} levels", kMaxJsonDepth));
        // The parent does not change while this value is open, so the address stays valid.
        Json& placed = place(std::move(container));
        m_frames.push_back({&placed, {}, {}});
        return true;
    }

    bool end() {
        m_frames.pop_back();
        return true;
    }

    const std::string& m_file;
    JsonDocument& m_document;
    std::vector<Frame> m_frames;
};

/// Appends `value` (at `pointer`) as JSON, its floating-point numbers as written, stopping soon
/// after `out` holds kMaxShownChars.
void appendShown(const Json& value, const std::string& pointer, const WrittenNumbers* written,
                 std::string& out) {
    if (out.size() > kMaxShownChars) return;
    if (value.is_number_float()) {
        const auto it = written ? written->find(pointer) : WrittenNumbers::const_iterator();
        out += written && it != written->end() ? it->second : formatNumber(value.get<double>());
    } else if (value.is_structured()) {
        out += value.is_array() ? '[' : '{';
        std::size_t n = 0;
        for (auto it = value.begin(); it != value.end() && out.size() <= kMaxShownChars;
             ++it, ++n) {
            if (n > 0) out += ',';
            if (n == kShownValues) {
                out += "...";
                break;
            }
            if (value.is_array()) {
                appendShown(*it, jsonPointer(pointer, n), written, out);
            } else {
                out += Json(it.key()).dump() + ":";
                appendShown(*it, jsonPointer(pointer, it.key()), written, out);
            }
        }
        out += value.is_array() ? ']' : '}';
    } else {
        // Integers are exact; strings escaped as JSON (bytes that are not UTF-8 replaced).
        out += value.dump(-1, ' ', false, Json::error_handler_t::replace);
    }
}

}  // namespace

std::string jsonPointer(const std::string& pointer, const std::string& key) {
    return (Json::json_pointer(pointer) / key).to_string();
}

std::string jsonPointer(const std::string& pointer, std::size_t index) {
    return (Json::json_pointer(pointer) / index).to_string();
}

std::string showJson(const Json& value, const std::string& pointer, const WrittenNumbers* written) {
    std::string s;
    appendShown(value, pointer, written, s);
    if (s.size() > kMaxShownChars) s = s.substr(0, kMaxShownChars - 3) + "...";
    return s;
}

JsonExcerpt excerptJson(const JsonDocument& document, const std::string& file,
                        std::span<const char* const> keys) {
    JsonExcerpt excerpt;
    excerpt.file = file;
    if (!document.value.is_object()) return excerpt;
    for (const auto& item : document.value.items()) {
        // Named, not bound: clang (the fuzz build) does not capture structured bindings.
        const std::string& key = item.key();
        const Json& value = item.value();
        if (std::find_if(keys.begin(), keys.end(), [&](const char* k) { return key == k; }) ==
            keys.end())
            continue;
        excerpt.value[key] = value;
        // The key's own number and those under it ("/key/..."), a range of the sorted map.
        const std::string at = jsonPointer("", key), under = at + "/";
        if (auto it = document.written.find(at); it != document.written.end())
            excerpt.written.insert(*it);
        for (auto it = document.written.lower_bound(under);
             it != document.written.end() && it->first.compare(0, under.size(), under) == 0; ++it)
            excerpt.written.insert(*it);
    }
    return excerpt;
}

void JsonReader::fail(const std::string& pointer, const std::string& message) const {
    throw Error(m_file, pointer.empty() ? "/" : pointer, message);
}

void JsonReader::object(const Json& value, const std::string& pointer,
                        const std::vector<std::string>& allowed, const std::string& what) const {
    if (!value.is_object())
        fail(pointer,
             fmt::format("expected {} (a JSON object), got {}", what, shown(value, pointer)));
    for (const auto& [key, unused] : value.items()) {
        if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
        fail(jsonPointer(pointer, key), fmt::format("unknown key \"{}\" in {}", key, what) +
                                            didYouMean(key, allowed, "valid keys"));
    }
}

double JsonReader::number(const Json& value, const std::string& pointer, double lo, double hi,
                          const std::string& expected) const {
    if (!value.is_number())
        fail(pointer, fmt::format("expected {}, got {}", expected, shown(value, pointer)));
    const double x = value.get<double>();
    if (!std::isfinite(x) || x < lo || x > hi)
        fail(pointer, fmt::format("expected {}, got {}", expected, shown(value, pointer)));
    return x;
}

int JsonReader::integer(const Json& value, const std::string& pointer, int lo, int hi) const {
    const std::string expected = fmt::format("an integer in {}..{}", lo, hi);
    if (!value.is_number_integer()) {
        // 4.0 is an integer written as a float: accept it, reject 4.5.
        if (!value.is_number_float() || value.get<double>() != std::floor(value.get<double>()))
            fail(pointer, fmt::format("expected {}, got {}", expected, shown(value, pointer)));
    }
    const double x = value.get<double>();
    if (!(x >= lo && x <= hi))
        fail(pointer, fmt::format("expected {}, got {}", expected, shown(value, pointer)));
    return int(x);
}

bool JsonReader::boolean(const Json& value, const std::string& pointer) const {
    if (!value.is_boolean())
        fail(pointer, fmt::format("expected true or false, got {}", shown(value, pointer)));
    return value.get<bool>();
}

std::string JsonReader::string(const Json& value, const std::string& pointer) const {
    if (!value.is_string() || value.get<std::string>().empty())
        fail(pointer, fmt::format("expected a non-empty string, got {}", shown(value, pointer)));
    return value.get<std::string>();
}

JsonDocument parseJson(std::string_view text, const std::string& file) {
    JsonDocument document;
    try {
        DocumentBuilder builder(file, document);
        Json::sax_parse(text.begin(), text.end(), &builder);
    } catch (const Json::parse_error& e) {
        // nlohmann's message is "[json.exception.parse_error.101] parse error at line 3, ...: why".
        std::string why = e.what();
        if (auto colon = why.find(": "); colon != std::string::npos) why = why.substr(colon + 2);
        throw Error(file, lineColumn(text, e.byte), "malformed JSON: " + why);
    } catch (const Json::exception& e) {
        // E.g. out_of_range 406, a number too large for a double: no position is known.
        std::string why = e.what();
        if (auto bracket = why.find("] "); bracket != std::string::npos)
            why = why.substr(bracket + 2);
        throw Error(file, "malformed JSON: " + why);
    }
    return document;
}

}  // namespace stencilref
