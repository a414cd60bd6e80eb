#pragma once
/// A one-line progress bar on stderr for long renders: silent unless stderr is a terminal, and
/// silent for the first second (short renders print nothing).

#include <chrono>

namespace stencilref::cli {

/// Draws `label [#####.....]  42%  3.1 s` on stderr, redrawn in place.
class ProgressBar {
public:
    explicit ProgressBar(const char* label);
    ~ProgressBar();
    ProgressBar(const ProgressBar&) = delete;
    ProgressBar& operator=(const ProgressBar&) = delete;

    /// Shows `fraction` in [0, 1]; callers never call it concurrently.
    void update(float fraction);
    /// Clears the line if anything was drawn.
    void finish();

private:
    const char* m_label;
    bool m_enabled;
    bool m_drawn = false;
    std::chrono::steady_clock::time_point m_start;
};

}  // namespace stencilref::cli
