// The report's model: row statuses and the verdict of the whole run.

#include "validate/report.h"

#include <algorithm>

namespace stencilref::validate {

const char* rowStatusName(RowStatus status) {
    switch (status) {
        case RowStatus::Pass:
            return "pass";
        case RowStatus::Fail:
            return "fail";
        case RowStatus::Error:
            return "error";
    }
    return "error";
}

RowStatus Report::status() const {
    RowStatus worst = RowStatus::Pass;
    const auto take = [&](RowStatus s) { worst = std::max(worst, s); };
    for (const Row& row : rows) take(row.status);
    for (const GoldenCheck& golden : goldens) take(golden.status);
    return worst;
}

int Report::exitCode() const {
    switch (status()) {
        case RowStatus::Pass:
            return 0;
        case RowStatus::Fail:
            return 1;
        case RowStatus::Error:
            return 2;
    }
    return 2;
}

}  // namespace stencilref::validate
