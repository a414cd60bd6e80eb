#pragma once
/// The outputs of one subcommand run, all or nothing: every path is checked before the work
/// starts (its folder, its extension, that it is not an input), everything is written to
/// temporary files and renamed into place only when all of it is ready, and text meant for
/// stdout (`-`) is printed after that.

#include <filesystem>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/image.h"

namespace stencilref::cli {

class RunOutputs {
public:
    /// A file the outputs must not overwrite (compared by device and inode).
    void protect(const std::filesystem::path& input) { m_set.protectInput(input); }
    /// Every file of a list (a scene's files).
    void protect(const std::vector<std::filesystem::path>& inputs);
    /// Checks and registers an image output (`.exr` or `.png`); empty: none.
    void addImage(const std::string& path);
    /// Checks and registers a text output; "-" is stdout, empty: none.
    void addText(const std::string& path);
    /// The content of an added image output. Images may be staged from several threads at
    /// once, each its own output.
    void stageImage(const Image& image, const std::string& path);
    void stageImage(const DisplayImage& image, const std::string& path);
    /// The content of an added text output ("-": printed at commit, after the files).
    void stageText(const std::string& path, const std::string& text);
    /// Renames every file into place, then prints the stdout text.
    void commit();

private:
    OutputSet m_set;
    std::string m_stdout;
};

}  // namespace stencilref::cli
