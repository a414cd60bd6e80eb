// Small helpers shared by the subcommands.

#include <unistd.h>

#include <algorithm>
#include <cctype>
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

bool stderrIsTerminal() { return ::isatty(STDERR_FILENO) == 1; }

double median(std::vector<double> values) {
    if (values.empty()) return 0.0;
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace stencilref::cli
