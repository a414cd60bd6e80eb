// stencilref: the command-line layer over the libraries. Every subcommand lives in its own file
// (cli/<name>.cpp) and is registered here; errors print once, exit codes follow diff(1). What a
// user sees (outputs, JSON keys, exit codes, the error line) is documented in docs/cli.md.

#include <csignal>
#include <cstdio>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "core/aov.h"
#include "core/error.h"
#include "core/tool.h"

namespace {

/// Prints the one error line, `stencilref: error: WHAT`, with what came from the input (an
/// argument, a name, a library's text) unable to break it: control characters are escaped.
void printError(const std::string& what) {
    std::fprintf(stderr, "stencilref: error: %s\n",
                 stencilref::escapeControlCharacters(what).c_str());
    std::fflush(stderr);
}

/// "stencilref trace": the deepest subcommand that was named on the command line.
std::string commandName(const CLI::App& app) {
    std::string name = app.get_name();
    for (const CLI::App* sub = &app;;) {
        const std::vector<CLI::App*> named = sub->get_subcommands();  // those parsed
        if (named.empty()) return name;
        sub = named.front();
        name += " " + sub->get_name();
    }
}

}  // namespace

int main(int argc, char** argv) {
    using namespace stencilref;
    // A file-size limit (ulimit -f) would kill the process with SIGXFSZ, its temporary files
    // left behind; ignored, the write fails with EFBIG and is reported like a full disk.
    std::signal(SIGXFSZ, SIG_IGN);
    CLI::App app{
        "stencilref: proves, pixel by pixel, whether a stencil-buffer rasterizer draws\n"
        "planar mirrors and planar shadows correctly, against an Embree ray tracer.\n"
        "Exit codes: 0 success (warnings included), 1 a comparison failed or a scene was\n"
        "not as expected, 2 trouble (bad input, usage, a runtime failure).",
        "stencilref"};
    app.set_version_flag("--version", std::string("stencilref ") + toolVersion());
    app.require_subcommand(1);
    app.fallthrough(false);

    // What parsing fills in; each run* reads it once parsing succeeded.
    cli::InfoOptions info;
    cli::TraceOptions trace;
    cli::RasterOptions raster;
    cli::CompareOptions compare;
    cli::ValidateOptions validate;
    cli::MergeOptions merge;
    cli::ExportOptions exportOptions;
    std::vector<cli::Command> commands;
    commands.push_back({cli::addInfoCommand(app, info), [&info] { return cli::runInfo(info); }});
    commands.push_back(
        {cli::addRasterCommand(app, raster), [&raster] { return cli::runRaster(raster); }});
    commands.push_back(
        {cli::addTraceCommand(app, trace), [&trace] { return cli::runTrace(trace); }});
    commands.push_back(
        {cli::addCompareCommand(app, compare), [&compare] { return cli::runCompare(compare); }});
    commands.push_back({cli::addValidateCommand(app, validate),
                        [&validate] { return cli::runValidate(validate); }});
    commands.push_back(
        {cli::addMergeCommand(app, merge), [&merge] { return cli::runMerge(merge); }});
    commands.push_back({cli::addExportCommand(app, exportOptions),
                        [&exportOptions] { return cli::runExport(exportOptions); }});
    CLI::App* bench =
        app.add_subcommand("bench", "Benchmarks that print figures measured in one process");
    bench->require_subcommand(1);
    commands.push_back(cli::addBenchRasterCommand(*bench));
    commands.push_back(cli::addBenchTraceCommand(*bench));
    commands.push_back(cli::addBenchCompareCommand(*bench));

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        // Usage errors: one line that says where the usage is, exit 2 (CLI11 would exit 105
        // and friends).
        printError(fmt::format("{} (see '{} --help')", e.what(), commandName(app)));
        return 2;
    }

    try {
        for (const cli::Command& command : commands)
            if (command.app->parsed()) return command.run();
    } catch (const Error& e) {
        printError(e.what());  // escaped already; escaping again changes nothing
        return 2;
    } catch (const std::exception& e) {
        printError(e.what());
        return 2;
    }
    printError("no subcommand ran");
    return 2;
}
