#pragma once
/// The shell commands that reproduce a validation row: validate's steps (validate/reproduce.h)
/// in this CLI's flag names, every argument one POSIX sh word.

#include <string>
#include <vector>

#include "validate/reproduce.h"

namespace stencilref::cli {

/// `text` as one POSIX sh word: as it is when it holds only characters sh never interprets,
/// else in single quotes (a quote inside as '\''). A newline stays inside the quotes.
std::string shellQuote(const std::string& text);

/// A path as one sh word that no command reads as an option ("-x" becomes "./-x").
std::string shellPath(const std::string& path);

/// The commands of `steps`, one per step: `mkdir -p`, `stencilref trace`, `stencilref raster`,
/// `stencilref compare`, and the image under test as a comment.
std::vector<std::string> renderCommands(const std::vector<validate::ReproduceStep>& steps);

}  // namespace stencilref::cli
