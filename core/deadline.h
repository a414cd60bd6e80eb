#pragma once
/// A time limit handed to long work as a setting (raster::RasterConfig, compare::CompareConfig):
/// the work checks it between its steps (a pass, a band of rows, a phase), so that a caller's
/// limit stops it soon after it passes, wherever it is. The caller sets the limit; the work only
/// checks it.

#include <chrono>
#include <optional>
#include <string>

#include "core/error.h"

namespace stencilref {

/// What a passed Deadline throws: an Error about the file being worked on whose message is
/// "over the time limit of N s".
class OverTimeError : public Error {
public:
    using Error::Error;
};

/// A point on the steady clock past which work stops, with the limit it stands for (for the
/// message). Default-constructed: no limit.
class Deadline {
public:
    using Clock = std::chrono::steady_clock;

    Deadline() = default;
    /// The limit of `seconds` that ends at `when`.
    Deadline(Clock::time_point when, double seconds) : m_when(when), m_seconds(seconds) {}
    /// The limit of `seconds` (> 0) from now; no limit for 0 or less.
    static Deadline after(double seconds);

    /// Whether there is a limit at all.
    bool limited() const { return m_when.has_value(); }
    /// Whether the limit has passed (never without one).
    bool passed() const { return m_when && Clock::now() > *m_when; }
    /// The limit in seconds (0 without one).
    double seconds() const { return m_seconds; }
    /// Throws OverTimeError about `file` (may be empty) once the limit has passed.
    void check(const std::string& file) const {
        if (passed()) fail(file);
    }
    /// The message of the error check throws: "over the time limit of N s".
    std::string message() const;

private:
    [[noreturn]] void fail(const std::string& file) const;

    std::optional<Clock::time_point> m_when;
    double m_seconds = 0.0;
};

}  // namespace stencilref
