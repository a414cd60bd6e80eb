// Escaping for the report writers and the order rows are shown in.

#include "validate/report_text.h"

#include <algorithm>
#include <cstdint>

#include <fmt/format.h>

#include "core/error.h"

namespace stencilref::validate::detail {

namespace {

constexpr std::string_view kReplacement = "\xEF\xBF\xBD";  // U+FFFD

/// The length of the valid UTF-8 sequence at `text[i]`, or 0 when it is not one.
std::size_t utf8Length(std::string_view text, std::size_t i) {
    const auto byte = [&](std::size_t k) { return std::uint8_t(text[k]); };
    const std::uint8_t lead = byte(i);
    if (lead < 0x80) return 1;
    std::size_t length = 0;
    std::uint32_t min = 0;
    if ((lead & 0xE0) == 0xC0)
        length = 2, min = 0x80;
    else if ((lead & 0xF0) == 0xE0)
        length = 3, min = 0x800;
    else if ((lead & 0xF8) == 0xF0)
        length = 4, min = 0x10000;
    else
        return 0;
    if (i + length > text.size()) return 0;
    std::uint32_t code = lead & (0x7Fu >> length);
    for (std::size_t k = 1; k < length; ++k) {
        if ((byte(i + k) & 0xC0) != 0x80) return 0;
        code = (code << 6) | (byte(i + k) & 0x3Fu);
    }
    const bool surrogate = code >= 0xD800 && code <= 0xDFFF;
    return (code < min || code > 0x10FFFF || surrogate) ? 0 : length;
}

/// True for the control characters XML 1.0 cannot hold.
bool xmlForbidden(char c) {
    const auto u = std::uint8_t(c);
    return (u < 0x20 && c != '\t' && c != '\n' && c != '\r') || u == 0x7F;
}

}  // namespace

std::string validUtf8(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (std::size_t i = 0; i < text.size();) {
        const std::size_t length = utf8Length(text, i);
        if (length == 0) {
            out += kReplacement;
            ++i;
        } else {
            out += text.substr(i, length);
            i += length;
        }
    }
    return out;
}

namespace {

/// The entity of a character that HTML and XML both reserve, or nullptr; `apostrophe` is the
/// one for ' (HTML 4 has no &apos;).
const char* markupEntity(char c, const char* apostrophe) {
    switch (c) {
        case '&':
            return "&amp;";
        case '<':
            return "&lt;";
        case '>':
            return "&gt;";
        case '"':
            return "&quot;";
        case '\'':
            return apostrophe;
        default:
            return nullptr;
    }
}

}  // namespace

std::string xmlEscape(std::string_view text, bool attribute) {
    std::string out;
    const std::string valid = validUtf8(text);
    for (std::size_t i = 0; i < valid.size(); ++i) {
        const char c = valid[i];
        // U+FFFE and U+FFFF are valid UTF-8 but no XML 1.0 character.
        if (valid.compare(i, 3, "\xEF\xBF\xBE") == 0 || valid.compare(i, 3, "\xEF\xBF\xBF") == 0) {
            out += kReplacement;
            i += 2;
        } else if (xmlForbidden(c)) {
            out += kReplacement;
        } else if (const char* entity = markupEntity(c, "&apos;")) {
            out += entity;
        } else if (attribute && (c == '\n' || c == '\r' || c == '\t')) {
            out += c == '\n' ? "&#10;" : c == '\r' ? "&#13;" : "&#9;";
        } else {
            out += c;
        }
    }
    return out;
}

std::string markdownCell(std::string_view text) {
    std::string out;
    const std::string valid = validUtf8(text);
    for (std::size_t i = 0; i < valid.size(); ++i) {
        const char c = valid[i];
        // Autolinks (GitHub links bare URLs and addresses) broken by a zero-width space.
        if (valid.compare(i, 3, "://") == 0) {
            out += ":&#8203;//";
            i += 2;
            continue;
        }
        if (valid.compare(i, 4, "www.") == 0) {
            out += "www&#8203;.";
            i += 3;
            continue;
        }
        switch (c) {
            case '\\':
                out += "\\\\";
                break;
            case '|':
                out += "\\|";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '&':
                out += "&amp;";
                break;
            case '`':
                out += "\\`";
                break;
            case '[':  // without an opening bracket there is no link and no image
                out += "\\[";
                break;
            case '@':
                out += "@&#8203;";
                break;
            case '\r':
                break;
            case '\n':
                out += "<br>";
                break;
            default:
                // Other control characters as \xNN: no raw escape reaches the page.
                if (const auto u = std::uint8_t(c); u < 0x20 || u == 0x7F)
                    out += fmt::format("\\x{:02x}", u);
                else
                    out += c;
        }
    }
    return out;
}

std::string scriptSafeJson(std::string_view json) {
    std::string out;
    out.reserve(json.size());
    for (std::size_t i = 0; i < json.size(); ++i) {
        const char c = json[i];
        if (c == '<')
            out += "\\u003c";
        else if (c == '>')
            out += "\\u003e";
        else if (c == '&')
            out += "\\u0026";
        else if (json.substr(i, 3) == "\xE2\x80\xA8")
            out += "\\u2028", i += 2;
        else if (json.substr(i, 3) == "\xE2\x80\xA9")
            out += "\\u2029", i += 2;
        else
            out += c;
    }
    return out;
}

std::vector<std::size_t> displayOrder(const std::vector<Row>& rows) {
    std::vector<std::size_t> order(rows.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    const auto rank = [&](std::size_t i) { return -int(rows[i].status); };
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return rank(a) < rank(b); });
    return order;
}

std::string foundClasses(const Row& row) {
    if (row.status == RowStatus::Error) return "error: " + row.message;
    std::string out;
    for (const ClassCount& cls : row.classes) {
        if (cls.pixels == 0) continue;
        if (!out.empty()) out += ", ";
        out += fmt::format("{} {}", cls.name, cls.pixels);
    }
    return out.empty() ? (row.verdict.empty() ? std::string("pass") : row.verdict) : out;
}

std::string formatSeconds(double seconds) {
    if (seconds < 60.0) return fmt::format("{:.2f} s", seconds);
    const auto whole = static_cast<long long>(seconds);
    return fmt::format("{} min {:02} s", whole / 60, whole % 60);
}

}  // namespace stencilref::validate::detail
