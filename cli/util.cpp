// Small helpers shared by the subcommands.

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iostream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "cli/commands.h"
#include "cli/json.h"
#include "core/atomic_file.h"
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

void writeJsonOutput(const std::string& path, const nlohmann::json& value) {
    writeTextOutput(path, value.dump(2) + "\n");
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

CLI::Option* addThreadsOption(CLI::App& sub, int& threads, const std::string& what) {
    return sub.add_option("--threads", threads, what + " (0 = every core)")
        ->capture_default_str()
        ->check(CLI::Range(0, scenes::kMaxThreads));
}

CLI::Option* addMemoryLimitOption(CLI::App& sub, std::uint64_t& limit) {
    limit = scenes::defaultMemoryLimit();
    return sub
        .add_option_function<std::string>(
            "--memory-limit",
            [&limit](const std::string& text) {
                std::size_t end = 0;
                double value = 0.0;
                try {
                    value = std::stod(text, &end);
                } catch (const std::exception&) {
                    end = 0;
                }
                std::string unit = text.substr(end);
                if (!unit.empty() && (unit.back() == 'B' || unit.back() == 'b')) unit.pop_back();
                if (!unit.empty() && (unit.back() == 'i')) unit.pop_back();
                const std::string units = "KMGT";
                const std::size_t power =
                    unit.empty() ? 0 : units.find(char(std::toupper((unsigned char)unit[0]))) + 1;
                if (end == 0 || !(value > 0.0) || unit.size() > 1 || (power == 0 && !unit.empty()))
                    throw CLI::ValidationError(
                        "--memory-limit",
                        "expected a size such as 8G, 512M or 1000000, got '" + text + "'");
                const double bytes = value * std::pow(1024.0, double(power));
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
