#include "cli/progress.h"

#include <cstdio>
#include <string>

#include "cli/commands.h"

namespace stencilref::cli {

ProgressBar::ProgressBar(const char* label)
    : m_label(label), m_enabled(stderrIsTerminal()), m_start(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(float fraction) {
    if (!m_enabled) return;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
    if (seconds < 1.0) return;
    constexpr int kWidth = 40;
    const int filled = int(fraction * kWidth + 0.5f);
    std::string bar(std::size_t(kWidth), '.');
    for (int i = 0; i < filled && i < kWidth; ++i) bar[std::size_t(i)] = '#';
    std::fprintf(stderr, "\r%s [%s] %3d%%  %.1f s", m_label, bar.c_str(), int(fraction * 100.0f),
                 seconds);
    std::fflush(stderr);
    m_drawn = true;
}

void ProgressBar::finish() {
    if (!m_drawn) return;
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
    m_drawn = false;
}

}  // namespace stencilref::cli
