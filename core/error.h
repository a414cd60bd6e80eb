#pragma once
/// The one exception type of stencilref: bad input and failed I/O. The CLI catches it once and
/// prints `stencilref: error: <what()>`, exiting 2. Programmer errors are not Errors: they are
/// checks (STENCILREF_CHECK) that print both values and abort.

#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include <fmt/format.h>

namespace stencilref {

/// An error in the user's input or environment, located as precisely as we can.
/// `what()` is `FILE: LOCATION: MESSAGE`, with the parts that are empty left out, on one line:
/// control characters are escaped (`\n`, `\xNN`); the accessors return the parts as given. LOCATION
/// is a JSON pointer (`/objects/2/mesh/size`) or `line L, column C`.
class Error : public std::runtime_error {
public:
    /// An error about `file` at `location` (either may be empty).
    Error(std::string file, std::string location, std::string message);
    /// An error about `file` with no finer location.
    Error(std::string file, std::string message) : Error(std::move(file), {}, std::move(message)) {}

    /// The file the error is about, or empty.
    const std::string& file() const { return m_file; }
    /// The JSON pointer or line/column inside the file, or empty.
    const std::string& location() const { return m_location; }
    /// What was wrong, without file or location.
    const std::string& message() const { return m_message; }

private:
    std::string m_file;
    std::string m_location;
    std::string m_message;
};

/// `text` with its control characters escaped (`\n`, `\t`, `\r`, else `\xNN`), so that what came
/// from the input (a name, a path, an argument) cannot break a message's one line or forge
/// another. Error::what() is escaped so; so is every other text the CLI prints as an error.
std::string escapeControlCharacters(std::string_view text);

/// The shortest text that reads back as exactly `x` (std::to_chars), with the exponent as JSON
/// and C++ literals write it: `179.999999`, `1e-7`, `1e6`, `0.1`, `nan`, `inf`. Messages show
/// numbers so, never at a fixed precision that may round a value the user wrote (179.999999 is
/// not "180"). The float overload gives the shortest text of the float itself.
std::string formatNumber(double x);
std::string formatNumber(float x);

namespace detail {
[[noreturn]] void checkFailed(const char* file, int line, const std::string& what);
}  // namespace detail

}  // namespace stencilref

/// Aborts with both values printed when `a op b` does not hold (a programmer error, not bad input).
#define STENCILREF_CHECK_OP(a, op, b)                                                \
    do {                                                                             \
        const auto& checkA_ = (a);                                                   \
        const auto& checkB_ = (b);                                                   \
        if (!(checkA_ op checkB_))                                                   \
            ::stencilref::detail::checkFailed(                                       \
                __FILE__, __LINE__,                                                  \
                fmt::format("{} {} {} ({} vs. {})", #a, #op, #b, checkA_, checkB_)); \
    } while (false)
#define STENCILREF_CHECK_EQ(a, b) STENCILREF_CHECK_OP(a, ==, b)
#define STENCILREF_CHECK_LT(a, b) STENCILREF_CHECK_OP(a, <, b)
#define STENCILREF_CHECK_LE(a, b) STENCILREF_CHECK_OP(a, <=, b)
/// Aborts with the condition's text when `cond` is false.
#define STENCILREF_CHECK(cond)                                                     \
    do {                                                                           \
        if (!(cond)) ::stencilref::detail::checkFailed(__FILE__, __LINE__, #cond); \
    } while (false)
