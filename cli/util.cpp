// Small helpers shared by the subcommands.

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>
#include <string_view>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "cli/commands.h"
#include "cli/json.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "scenes/limits.h"

namespace stencilref::cli {

void writeTextOutput(const std::string& path, const std::string& text) {
    if (path == "-") {
        std::cout << text;
        std::cout.flush();
        return;
    }
    writeFileAtomically(path, text);
}

std::string jsonText(const nlohmann::json& value) {
    return value.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

void writeJsonOutput(const std::string& path, const nlohmann::json& value) {
    writeTextOutput(path, jsonText(value));
}

CLI::Validator extensionIn(std::vector<std::string> allowed, const std::string& description) {
    return CLI::Validator(
        [allowed](std::string& value) -> std::string {
            std::string ext = std::filesystem::path(value).extension().string();
            std::transform(ext.begin(), ext.end(), ext.begin(),
                           [](unsigned char c) { return char(std::tolower(c)); });
            for (const std::string& a : allowed)
                if (ext == a) return {};
            return fmt::format("'{}' must end in {}", value, fmt::join(allowed, " or "));
        },
        description);
}

namespace {

/// The whole of `text` as a number of type T (from_chars: no leading space, no hexadecimal, no
/// trailing characters; one leading '+' allowed), or nothing. `outOfRange`, when given, says
/// whether it is a number that T cannot hold (1e999, 1e-400, 2^63).
template <typename T>
std::optional<T> parseWhole(std::string_view text, bool* outOfRange = nullptr) {
    if (!text.empty() && text.front() == '+') text.remove_prefix(1);
    T value{};
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    const bool whole = !text.empty() && end == text.data() + text.size();
    if (outOfRange) *outOfRange = whole && ec == std::errc::result_out_of_range;
    if (ec != std::errc() || !whole) return std::nullopt;
    return value;
}

}  // namespace

CLI::Validator integerIn(long long lo, long long hi) {
    const std::string range = fmt::format("{}..{}", lo, hi);
    return CLI::Validator(
        [lo, hi, range](std::string& value) -> std::string {
            const auto n = parseWhole<long long>(value);
            if (n && *n >= lo && *n <= hi) return {};
            return fmt::format("expected an integer in {}, got '{}'", range, value);
        },
        "INT in " + range);
}

CLI::Validator numberIn(double lo, double hi, bool positive) {
    std::string expected, description;
    if (std::isinf(hi)) {
        expected = lo == 0.0 ? (positive ? "a positive number" : "a non-negative number")
                             : fmt::format("a number {} {}", positive ? "above" : "at least",
                                           formatNumber(lo));
        description = lo == 0.0 ? (positive ? "POSITIVE" : "NONNEGATIVE") : expected;
    } else {
        const std::string range =
            fmt::format("{}{}, {}]", positive ? "(" : "[", formatNumber(lo), formatNumber(hi));
        expected = "a number in " + range;
        description = "FLOAT in " + range;
    }
    return CLI::Validator(
        [lo, hi, positive, expected](std::string& value) -> std::string {
            // from_chars reads "nan" and "inf" too: both are refused by the range below.
            bool outOfRange = false;
            const auto x = parseWhole<double>(value, &outOfRange);
            if (x && std::isfinite(*x) && (positive ? *x > lo : *x >= lo) && *x <= hi) return {};
            return fmt::format("expected {}, got '{}'{}", expected, value,
                               outOfRange ? ", beyond what a double holds" : "");
        },
        description);
}

CLI::Option* addThreadsOption(CLI::App& sub, int& threads, const std::string& what) {
    return sub.add_option("--threads", threads, what + " (0 = every core)")
        ->capture_default_str()
        ->check(integerIn(0, scenes::kMaxThreads));
}

CLI::Option* addMemoryLimitOption(CLI::App& sub, std::uint64_t& limit) {
    limit = scenes::defaultMemoryLimit();
    return sub
        .add_option_function<std::string>(
            "--memory-limit",
            [&limit](const std::string& text) {
                // A number (as from_chars reads it: no sign, space or hexadecimal), then an
                // optional K, M, G or T, an optional i and an optional B.
                std::string_view number = text;
                if (!number.empty() && (number.back() == 'B' || number.back() == 'b'))
                    number.remove_suffix(1);
                const bool binary = !number.empty() && number.back() == 'i';
                if (binary) number.remove_suffix(1);
                int power = 0;
                if (!number.empty()) {
                    const auto last = static_cast<unsigned char>(number.back());
                    const auto unit = std::string_view("KMGT").find(char(std::toupper(last)));
                    if (unit != std::string_view::npos) {
                        power = int(unit) + 1;
                        number.remove_suffix(1);
                    }
                }
                const auto value = parseWhole<double>(number);
                if (!value || !std::isfinite(*value) || !(*value > 0.0) || (binary && power == 0))
                    throw CLI::ValidationError(
                        "--memory-limit",
                        "expected a size such as 8G, 512M or 1000000, got '" + text + "'");
                const double bytes = *value * std::pow(1024.0, double(power));
                if (!(bytes >= 1.0))
                    throw CLI::ValidationError("--memory-limit",
                                               "'" + text + "' is less than one byte");
                if (!(bytes < 1.8e19))
                    throw CLI::ValidationError("--memory-limit", "'" + text + "' is too large");
                limit = std::uint64_t(bytes);
            },
            "Refuse scenes and frames estimated to need more memory than SIZE (bytes, or with "
            "K, M, G, T; default: " +
                scenes::formatBytes(limit) + ", three quarters of this machine's memory)")
        ->type_name("SIZE");
}

bool stderrIsTerminal() { return ::isatty(STDERR_FILENO) == 1; }

double median(std::vector<double> values) {
    if (values.empty()) return 0.0;
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace stencilref::cli
