// Timed frames for `stencilref bench raster` (raster/bench.h).

#include "raster/bench.h"

#include <algorithm>
#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include "raster/detail/frame_renderer.h"
#include "raster/detail/gl.h"

namespace stencilref::raster {
namespace {

/// Sums each pass's time over the samples, in the order the passes first ran.
class PassTimer : public detail::PassHooks {
public:
    void beginPass() override { m_start = Clock::now(); }

    void endPass(const std::string& name) override {
        glFinish();  // llvmpipe draws asynchronously: wait, so the time is this pass's work
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - m_start).count();
        auto it = std::find_if(m_timings.begin(), m_timings.end(),
                               [&](const PassTiming& t) { return t.name == name; });
        if (it == m_timings.end())
            m_timings.push_back({name, ms});
        else
            it->ms += ms;
    }

    std::vector<PassTiming> takeTimings() { return std::move(m_timings); }

private:
    using Clock = std::chrono::steady_clock;
    Clock::time_point m_start;
    std::vector<PassTiming> m_timings;
};

}  // namespace

BenchRasterizer::BenchRasterizer(const scenes::Scene& scene, int threads)
    : m_renderer(
          std::make_unique<detail::FrameRenderer>(scene, threads, scenes::defaultMemoryLimit())) {}

BenchRasterizer::~BenchRasterizer() = default;

TimedFrame BenchRasterizer::render(const RasterConfig& config, const BenchOptions& options) {
    PassTimer timer;
    TimedFrame frame;
    frame.image = m_renderer->render(config, &timer, options.scenePassOnly);
    frame.passes = timer.takeTimings();
    return frame;
}

const GlInfo& BenchRasterizer::glInfo() const { return m_renderer->glInfo(); }

}  // namespace stencilref::raster
