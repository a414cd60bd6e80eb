#pragma once
// Test support: runs the built `stencilref` executable (STENCILREF_CLI) as a user would and
// gives its exit status and output; scratch files go below STENCILREF_TEST_OUTPUT_DIR.

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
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

/// `text` as one shell word: single-quoted, so that every byte (a newline, an escape) reaches
/// the program as it is.
inline std::string shellWord(const std::string& text) {
    std::string word = "'";
    for (const char c : text) word += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return word + "'";
}

/// What one run of the CLI gave, stdout and stderr apart.
struct CliStreams {
    int status = -1;  ///< exit status; -1 when it did not exit normally
    std::string out;  ///< stdout
    std::string err;  ///< stderr
};

/// Runs `stencilref ARGUMENTS` (shell words) and collects stdout and stderr separately.
inline CliStreams runCliStreams(const std::string& arguments) {
    const auto errPath = scratchPath("run_cli", "stderr-" + std::to_string(::getpid()) + ".txt");
    const std::string command =
        std::string("'") + STENCILREF_CLI + "' " + arguments + " 2>'" + errPath.string() + "'";
    CliStreams r;
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return r;
    std::array<char, 4096> buffer{};
    for (std::size_t n; (n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0;)
        r.out.append(buffer.data(), n);
    const int raw = pclose(pipe);
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    std::ifstream in(errPath, std::ios::binary);
    r.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    std::filesystem::remove(errPath);
    return r;
}

}  // namespace stencilref::testing
