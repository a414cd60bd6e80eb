#include "core/error.h"

#include <cstdio>
#include <cstdlib>

namespace stencilref {
namespace {

/// Appends `text` with its control characters escaped (\n, \t, \r, else \xNN): names taken
/// from the input may hold them, and an error must stay one line that cannot forge another.
void appendEscaped(std::string& out, const std::string& text) {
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

}  // namespace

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
