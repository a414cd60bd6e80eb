// Small helpers shared by the subcommands.

#include <unistd.h>

#include <algorithm>
#include <iostream>

#include "cli/commands.h"
#include "core/atomic_file.h"

namespace stencilref::cli {

void writeTextOutput(const std::string& path, const std::string& text) {
    if (path == "-") {
        std::cout << text;
        std::cout.flush();
        return;
    }
    writeFileAtomically(path, text);
}

bool stderrIsTerminal() { return ::isatty(STDERR_FILENO) == 1; }

double median(std::vector<double> values) {
    if (values.empty()) return 0.0;
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace stencilref::cli
