#pragma once
// Test support: runs the built `stencilref` executable (STENCILREF_CLI) as a user would and
// gives its exit status and output; scratch files go below STENCILREF_TEST_OUTPUT_DIR.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace stencilref::testing {

/// What one run of the CLI gave.
struct CliRun {
    int status = -1;  ///< exit status; -1 when it did not exit normally
    std::string out;  ///< stdout and stderr together, in order
};

/// Runs `stencilref ARGUMENTS` (shell words) and collects its output and exit status.
inline CliRun runCli(const std::string& arguments) {
    const std::string command = std::string("'") + STENCILREF_CLI + "' " + arguments + " 2>&1";
    CliRun r;
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return r;
    std::array<char, 4096> buffer{};
    while (std::fgets(buffer.data(), int(buffer.size()), pipe)) r.out += buffer.data();
    const int raw = pclose(pipe);
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    return r;
}

/// A path `name` in the test's own scratch folder (created), `suite` naming the folder.
inline std::filesystem::path scratchPath(const std::string& suite, const std::string& name) {
    const auto dir = std::filesystem::path(STENCILREF_TEST_OUTPUT_DIR) / suite;
    std::filesystem::create_directories(dir);
    return dir / name;
}

}  // namespace stencilref::testing
