// The machine probes: /proc/cpuinfo, getrusage(2), gethostname(2) and the UTC time.

#include "validate/detail/machine.h"

#include <sys/resource.h>
#include <unistd.h>

#include <climits>
#include <ctime>
#include <fstream>

#include <fmt/format.h>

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

std::string hostName() {
    char name[HOST_NAME_MAX + 1] = {};
    if (gethostname(name, sizeof name - 1) != 0) return {};
    return name;
}

std::string utcTimestamp(std::chrono::system_clock::time_point time) {
    const std::time_t t = std::chrono::system_clock::to_time_t(time);
    std::tm utc{};
    if (!gmtime_r(&t, &utc)) return {};
    return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}", utc.tm_year + 1900, utc.tm_mon + 1,
                       utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec);
}

}  // namespace stencilref::validate::detail
