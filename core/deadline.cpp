// Deadline (core/deadline.h).

#include "core/deadline.h"

#include <fmt/format.h>

namespace stencilref {

Deadline Deadline::after(double seconds) {
    if (!(seconds > 0.0)) return {};
    // Past a century the limit is no limit, and the clock's arithmetic would overflow.
    constexpr double kCentury = 100.0 * 365.25 * 24 * 3600;
    if (seconds > kCentury) return {};
    return {Clock::now() +
                std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds)),
            seconds};
}

std::string Deadline::message() const {
    return fmt::format("over the time limit of {} s", formatNumber(m_seconds));
}

void Deadline::fail(const std::string& file) const { throw OverTimeError(file, message()); }

}  // namespace stencilref
