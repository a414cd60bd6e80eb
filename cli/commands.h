#pragma once
/// The subcommands of the `stencilref` executable. Each add*Command registers a CLI11
/// subcommand on `app` and returns the function that runs it once parsing succeeded; that
/// function returns the exit code (0 success, 1 a comparison failed or a scene was not as
/// expected) and throws stencilref::Error for trouble (main prints it and exits 2).

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace stencilref::cli {

/// What a subcommand's parse produced: the CLI11 subcommand and how to run it.
struct Command {
    CLI::App* app = nullptr;
    std::function<int()> run;
};

Command addInfoCommand(CLI::App& app);
Command addTraceCommand(CLI::App& app);
Command addRasterCommand(CLI::App& app);
/// `compare REF TEST`: the comparison and its diagnosis (cli/compare.cpp).
Command addCompareCommand(CLI::App& app);
/// `bench trace` and `bench raster`, registered on the `bench` subcommand.
Command addBenchTraceCommand(CLI::App& bench);
Command addBenchRasterCommand(CLI::App& bench);

/// Writes `text` to `path` through a temporary file renamed into place; "-" is stdout.
void writeTextOutput(const std::string& path, const std::string& text);

/// A CLI11 validator accepting only paths ending in one of `allowed` (".exr", ...; any case).
CLI::Validator extensionIn(std::vector<std::string> allowed, const std::string& description);

/// Whether stderr is a terminal (progress is shown only then).
bool stderrIsTerminal();

/// The median of `values` (the mean of the middle two for an even count); 0 when empty.
/// Benchmarks report medians: these machines are shared and noisy.
double median(std::vector<double> values);

}  // namespace stencilref::cli
