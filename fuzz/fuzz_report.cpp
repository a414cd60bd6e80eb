// libFuzzer harness: bytes → report.json → validate::readReportJson (the reader `stencilref
// validate merge` runs on shard reports). stencilref::Error is the reader's way of refusing
// input; anything else is a finding.

#include <cstddef>
#include <cstdint>

#include "core/error.h"
#include "fuzz/fuzz_util.h"
#include "validate/report.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto path = stencilref::fuzz::writeScratch("report.json", data, size);
    try {
        const auto report = stencilref::validate::readReportJson(path);
        (void)report.rows.size();
    } catch (const stencilref::Error&) {
    }
    return 0;
}
