#pragma once
/// What a report says about the machine: the CPU's model and the process's CPU time.

#include <string>

namespace stencilref::validate::detail {

/// The CPU's model name from /proc/cpuinfo ("unknown" elsewhere).
std::string cpuModel();

/// User + system seconds the process has used so far.
double processCpuSeconds();

}  // namespace stencilref::validate::detail
