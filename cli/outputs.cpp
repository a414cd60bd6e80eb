// RunOutputs: a subcommand's files through one OutputSet, stdout after them.

#include "cli/outputs.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/error.h"

namespace stencilref::cli {

void RunOutputs::protect(const std::vector<std::filesystem::path>& inputs) {
    for (const std::filesystem::path& input : inputs) protect(input);
}

void RunOutputs::addImage(const std::string& path) {
    if (path.empty()) return;
    checkImageOutput(path);
    m_set.add(path);
}

void RunOutputs::addText(const std::string& path) {
    if (path.empty() || path == "-") return;
    m_set.add(path);
}

void RunOutputs::stageImage(const Image& image, const std::string& path) {
    if (!path.empty()) stencilref::stageImage(m_set, image, path);
}

void RunOutputs::stageImage(const DisplayImage& image, const std::string& path) {
    if (!path.empty()) stencilref::stageImage(m_set, image, path);
}

void RunOutputs::stageText(const std::string& path, const std::string& text) {
    if (path.empty()) return;
    if (path == "-") {
        m_stdout += text;
        return;
    }
    m_set.stageBytes(path, text);
}

void RunOutputs::commit() {
    m_set.commit();
    if (!m_stdout.empty()) {
        // A full or closed stdout is an error like a full disk: the text did not arrive.
        const bool written =
            std::fwrite(m_stdout.data(), 1, m_stdout.size(), stdout) == m_stdout.size();
        if (std::fflush(stdout) != 0 || !written)
            throw Error("stdout", fmt::format("cannot write: {}", std::strerror(errno)));
    }
}

}  // namespace stencilref::cli
