#include "core/error.h"

#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <system_error>

namespace stencilref {
namespace {

/// Appends `text` with its control characters escaped (\n, \t, \r, else \xNN): names taken
/// from the input may hold them, and an error must stay one line that cannot forge another.
void appendEscaped(std::string& out, std::string_view text) {
    for (const char c : text) {
        const auto u = static_cast<unsigned char>(c);
        if (u >= 0x20 && u != 0x7f) {
            out += c;
        } else if (c == '\n') {
            out += "\\n";
        } else if (c == '\t') {
            out += "\\t";
        } else if (c == '\r') {
            out += "\\r";
        } else {
            out += fmt::format("\\x{:02x}", u);
        }
    }
}

/// "FILE: LOCATION: MESSAGE" with the empty parts (and their separators) left out, on one line.
std::string formatWhat(const std::string& file, const std::string& location,
                       const std::string& message) {
    std::string what;
    for (const std::string* part : {&file, &location, &message}) {
        if (part->empty()) continue;
        if (!what.empty()) what += ": ";
        appendEscaped(what, *part);
    }
    return what;
}

/// to_chars' shortest text with the exponent's sign and leading zeros dropped where they carry
/// nothing ("1e+06" → "1e6", "1e-07" → "1e-7"); it still reads back as the same number.
template <typename T>
std::string shortest(T x) {
    char buffer[64];
    const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, x);
    if (ec != std::errc()) return fmt::format("{}", x);
    std::string text(buffer, end);
    const std::size_t e = text.find('e');
    if (e == std::string::npos) return text;
    std::string exponent = text.substr(e + 1);
    std::string sign;
    if (!exponent.empty() && (exponent[0] == '+' || exponent[0] == '-')) {
        if (exponent[0] == '-') sign = "-";
        exponent.erase(0, 1);
    }
    while (exponent.size() > 1 && exponent[0] == '0') exponent.erase(0, 1);
    return text.substr(0, e + 1) + sign + exponent;
}

}  // namespace

std::string escapeControlCharacters(std::string_view text) {
    std::string out;
    appendEscaped(out, text);
    return out;
}

std::string formatNumber(double x) { return shortest(x); }
std::string formatNumber(float x) { return shortest(x); }

Error::Error(std::string file, std::string location, std::string message)
    : std::runtime_error(formatWhat(file, location, message)),
      m_file(std::move(file)),
      m_location(std::move(location)),
      m_message(std::move(message)) {}

namespace detail {

void checkFailed(const char* file, int line, const std::string& what) {
    // A failed check is a bug in stencilref, not bad input: say so plainly and stop at once so
    // a debugger or core dump shows the state, instead of unwinding through an exception.
    std::fprintf(stderr, "stencilref: internal check failed at %s:%d: %s\n", file, line,
                 what.c_str());
    std::fflush(stderr);
    std::abort();
}

}  // namespace detail
}  // namespace stencilref
