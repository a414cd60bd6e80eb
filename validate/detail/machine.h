#pragma once
/// What a report says about the machine and the run: the CPU's model, the host name, the
/// process's CPU time and the start time.

#include <chrono>
#include <string>

namespace stencilref::validate::detail {

/// The CPU's model name from /proc/cpuinfo ("unknown" elsewhere).
std::string cpuModel();

/// User + system seconds the process has used so far.
double processCpuSeconds();

/// The machine's host name (gethostname(2)); empty when it has none.
std::string hostName();

/// `time` in UTC as "YYYY-MM-DDTHH:MM:SS" (ISO 8601 without a zone, as JUnit's timestamp).
std::string utcTimestamp(std::chrono::system_clock::time_point time);

}  // namespace stencilref::validate::detail
