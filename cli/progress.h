#pragma once
/// A one-line progress bar on stderr for long renders: silent unless stderr is a terminal, and
/// silent for the first second (short renders print nothing).

#include <chrono>

namespace stencilref::cli {

/// Draws `label [#####.....]  42%  3.1 s` on stderr, redrawn in place.
class ProgressBar {
public:
    /// A bar named `label` (kept, not copied: pass a literal), its clock started now.
    explicit ProgressBar(const char* label);
    /// Clears the line (finish()).
    ~ProgressBar();
    /// Not copyable: one bar owns its line of the terminal.
    ProgressBar(const ProgressBar&) = delete;
    /// Not copyable: one bar owns its line of the terminal.
    ProgressBar& operator=(const ProgressBar&) = delete;

    /// Shows `fraction` in [0, 1]; callers never call it concurrently.
    void update(float fraction);
    /// Clears the line if anything was drawn.
    void finish();

private:
    const char* m_label;                            ///< what precedes the bar
    bool m_enabled;                                 ///< stderr is a terminal
    bool m_drawn = false;                           ///< the line holds a bar to clear
    std::chrono::steady_clock::time_point m_start;  ///< when the bar was made
};

}  // namespace stencilref::cli
