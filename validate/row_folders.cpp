// Row folders: the stem made safe, then made unique in the suite's sorted order.

#include "validate/row_folders.h"

#include <algorithm>
#include <cctype>
#include <set>

namespace stencilref::validate {
namespace fs = std::filesystem;
namespace {

std::string safeName(const std::string& stem) {
    std::string name;
    for (const char c : stem.substr(0, kMaxRowFolderLength)) {
        const auto u = static_cast<unsigned char>(c);
        name += std::isalnum(u) || c == '.' || c == '_' || c == '-' ? c : '_';
    }
    // A leading '.' would hide the folder ("." and ".." are not folders of their own), and a
    // leading '-' would read as an option in a command.
    if (name.empty() || name[0] == '.' || name[0] == '-') name.insert(name.begin(), '_');
    return name;
}

std::string folded(std::string name) {
    for (char& c : name) c = char(std::tolower(static_cast<unsigned char>(c)));
    return name;
}

}  // namespace

std::map<fs::path, std::string> rowFolders(const std::vector<fs::path>& scenes) {
    std::set<std::string> taken;
    for (const char* file : kReportFiles) taken.insert(folded(file));
    std::map<fs::path, std::string> folders;
    for (const fs::path& scene : scenes) {
        if (folders.count(scene)) continue;
        const std::string base = safeName(scene.stem().string());
        std::string name = base;
        for (int k = 2; taken.count(folded(name)); ++k) name = base + "-" + std::to_string(k);
        taken.insert(folded(name));
        folders[scene] = name;
    }
    return folders;
}

}  // namespace stencilref::validate
