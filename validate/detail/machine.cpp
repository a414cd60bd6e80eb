// The CPU probe: /proc/cpuinfo and getrusage(2).

#include "validate/detail/machine.h"

#include <sys/resource.h>

#include <fstream>

namespace stencilref::validate::detail {

std::string cpuModel() {
    std::ifstream in("/proc/cpuinfo");
    for (std::string line; std::getline(in, line);)
        if (line.rfind("model name", 0) == 0)
            if (const std::size_t colon = line.find(':'); colon != std::string::npos) {
                const std::size_t start = line.find_first_not_of(' ', colon + 1);
                return start == std::string::npos ? std::string("unknown") : line.substr(start);
            }
    return "unknown";
}

double processCpuSeconds() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const auto seconds = [](const timeval& t) {
        return double(t.tv_sec) + double(t.tv_usec) * 1e-6;
    };
    return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

}  // namespace stencilref::validate::detail
