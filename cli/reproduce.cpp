// Validate's reproduction steps rendered as commands: the flag names are this CLI's (trace.cpp,
// raster.cpp, compare.cpp), the words quoted for sh.

#include "cli/reproduce.h"

#include <algorithm>
#include <cstring>

#include <fmt/format.h>

#include "core/error.h"
#include "raster/raster.h"

namespace stencilref::cli {
namespace {

template <class... Ts>
struct Overloaded : Ts... {
    using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

/// The raster flags of a variant: `--variant` for the two named ones, else each toggle.
std::string variantFlags(const std::string& variant) {
    if (variant == raster::kStencilVariant || variant == raster::kNaiveVariant)
        return " --variant " + variant;
    const auto protections = raster::protectionsFromName(variant);
    if (!protections)
        throw Error("validate", "internal: a row names the unknown variant " + variant);
    std::string flags;
    for (const std::string& toggle : protections->disabledNames()) flags += " --" + toggle;
    return flags;
}

/// The thresholds of `config` as compare's flags, where they differ from the defaults (and the
/// sub-pixel precision, where one was set), each
/// exactly (formatNumber): the command must reproduce the comparison, not a rounded one.
std::string thresholdFlags(const compare::CompareConfig& config) {
    const compare::CompareConfig defaults;
    std::string flags;
    if (config.failThreshold != defaults.failThreshold)
        flags += " --fail " + formatNumber(config.failThreshold);
    if (config.warnThreshold != defaults.warnThreshold)
        flags += " --warn " + formatNumber(config.warnThreshold);
    if (config.failPercent) flags += " --fail-percent " + formatNumber(*config.failPercent);
    if (config.edgeRadius != defaults.edgeRadius)
        flags += fmt::format(" --edge-radius {}", config.edgeRadius);
    if (config.edgeBudget != defaults.edgeBudget)
        flags += " --edge-budget " + formatNumber(config.edgeBudget);
    if (config.subpixelBits) flags += fmt::format(" --subpixel-bits {}", *config.subpixelBits);
    return flags;
}

}  // namespace

std::string shellQuote(const std::string& text) {
    const bool safe = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
               std::strchr("/._-+,=:@%", c);
    });
    if (safe) return text;
    std::string quoted = "'";
    for (const char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return quoted + "'";
}

std::string shellPath(const std::string& path) {
    return shellQuote(!path.empty() && path[0] == '-' ? "./" + path : path);
}

std::vector<std::string> renderCommands(const std::vector<validate::ReproduceStep>& steps) {
    std::vector<std::string> commands;
    for (const validate::ReproduceStep& step : steps)
        commands.push_back(std::visit(
            Overloaded{
                [](const validate::MakeFolderStep& s) { return "mkdir -p " + shellPath(s.folder); },
                [](const validate::TraceStep& s) {
                    return fmt::format(
                        "stencilref trace {} -o {} --layers --virtual --spp {} --max-depth {}",
                        shellPath(s.scene), shellPath(s.output), s.spp, s.maxDepth);
                },
                [](const validate::RasterStep& s) {
                    return fmt::format("stencilref raster {}{} --spp {} -o {}", shellPath(s.scene),
                                       variantFlags(s.variant), s.spp, shellPath(s.output));
                },
                [](const validate::TestImageStep& s) {
                    // A comment ends at a newline: escaped, so that no part of a name runs.
                    return "# the image under test: " + escapeControlCharacters(shellPath(s.file));
                },
                [](const validate::CompareStep& s) {
                    return fmt::format(
                        "stencilref compare {} {}{} --diff-map {} --diff-scale {} --class-map {}",
                        shellPath(s.reference), shellPath(s.test), thresholdFlags(s.config),
                        shellPath(s.diffMap), formatNumber(s.diffScale), shellPath(s.classMap));
                },
            },
            step));
    return commands;
}

}  // namespace stencilref::cli
