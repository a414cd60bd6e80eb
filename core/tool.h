#pragma once
/// What the tool says of itself and of the machine it runs on, for provenance and reports.

#include <string>

namespace stencilref {

/// The tool's version, e.g. "0.1.0".
const char* toolVersion();
/// The widest x86 vector ISA this CPU supports ("avx512", "avx2", "sse4.2", ...).
std::string cpuIsa();

}  // namespace stencilref
