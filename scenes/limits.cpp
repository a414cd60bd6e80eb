// The limits of the scene model and of the render settings (scenes/limits.h): the checks and
// messages behind the constants, and the memory budget.

#include "scenes/limits.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "core/error.h"

namespace stencilref::scenes {

std::uint64_t defaultMemoryLimit() {
    const long pages = ::sysconf(_SC_PHYS_PAGES);
    const long pageSize = ::sysconf(_SC_PAGESIZE);
    if (pages <= 0 || pageSize <= 0) return std::uint64_t(8) << 30;  // unknown: 8 GiB
    return std::uint64_t(pages) / 4 * 3 * std::uint64_t(pageSize);
}

std::string formatBytes(std::uint64_t bytes) {
    if (bytes >= (std::uint64_t(1) << 30))
        return fmt::format("{:.1f} GiB", double(bytes) / double(std::uint64_t(1) << 30));
    if (bytes >= (std::uint64_t(1) << 20))
        return fmt::format("{:.1f} MiB", double(bytes) / double(std::uint64_t(1) << 20));
    if (bytes >= (std::uint64_t(1) << 10))
        return fmt::format("{:.1f} KiB", double(bytes) / double(std::uint64_t(1) << 10));
    return fmt::format("{} bytes", bytes);
}

std::string formatLimitBytes(std::uint64_t bytes) {
    const char* const units[] = {"TiB", "GiB", "MiB", "KiB"};
    for (int k = 0; k < 4; ++k) {
        const std::uint64_t unit = std::uint64_t(1) << (10 * (4 - k));
        if (bytes >= unit && bytes % unit == 0) return fmt::format("{} {}", bytes / unit, units[k]);
    }
    if (bytes < 1024) return fmt::format("{} bytes", bytes);
    return fmt::format("{} bytes ({})", bytes, formatBytes(bytes));
}

void MemoryBudget::reserve(std::uint64_t bytes, const std::string& file, const std::string& pointer,
                           const std::string& what) {
    if (bytes > m_limit || m_reserved > m_limit - bytes)
        throw Error(file, pointer,
                    fmt::format("{} needs about {}; with the {} the scene holds before it, that "
                                "exceeds the memory limit of {}",
                                what, formatBytes(bytes), formatBytes(m_reserved),
                                formatLimitBytes(m_limit)));
    m_reserved += bytes;
}

std::optional<std::string> farNearRatioProblem(double nearClip, double farClip) {
    // 1e-6: a ratio written exactly at the bound stays accepted after near and far become floats.
    const double ratio = farClip / nearClip;
    if (!(ratio > kMaxFarNearRatio * (1.0 + 1e-6))) return std::nullopt;
    return fmt::format(
        "far / near is {:g}, more than {}: the rasterizer's 24-bit depth buffer "
        "cannot order surfaces over that range; expected far / near at most {} "
        "(near >= {:g} for this far, or far <= {:g} for this near)",
        ratio, formatNumber(kMaxFarNearRatio), formatNumber(kMaxFarNearRatio),
        farClip / kMaxFarNearRatio, nearClip * kMaxFarNearRatio);
}

std::optional<std::string> pixelAngleProblem(double fovYDeg, int height) {
    const double pi = std::acos(-1.0);
    const double angle = 2.0 * std::tan(fovYDeg * pi / 360.0) / double(height);
    // 1e-6: a field of view written at the bound stays accepted after it becomes a float.
    if (!(angle < kMinPixelAngle * (1.0 - 1e-6))) return std::nullopt;
    const double smallestFov = 360.0 / pi * std::atan(kMinPixelAngle * double(height) / 2.0);
    const double largestHeight = std::floor(2.0 * std::tan(fovYDeg * pi / 360.0) / kMinPixelAngle);
    return fmt::format(
        "a pixel spans {:g} radians (2 tan(fov_y_deg / 2) / height), less than {}: "
        "the renderers' float rays and vertices cannot place its content alike; "
        "expected fov_y_deg >= {:g} for this height ({}){}",
        angle, formatNumber(kMinPixelAngle), smallestFov, height,
        largestHeight >= 1.0 ? fmt::format(", or height <= {:g} for this fov_y_deg", largestHeight)
                             : std::string());
}

void checkRenderLimits(const RenderLimits& limits) {
    if (limits.spp < 1 || limits.spp > kMaxSpp)
        throw Error("",
                    fmt::format("samples per pixel must be in 1..{}, got {}", kMaxSpp, limits.spp));
    if (limits.maxDepth < 0 || limits.maxDepth > kMaxMirrorDepth)
        throw Error("", fmt::format("the mirror depth must be in 0..{}, got {}", kMaxMirrorDepth,
                                    limits.maxDepth));
    if (limits.threads < 0 || limits.threads > kMaxThreads)
        throw Error("", fmt::format("the thread count must be in 0..{}, got {}", kMaxThreads,
                                    limits.threads));
}

void checkFrameMemory(int width, int height, std::uint64_t bytesPerPixel, std::uint64_t memoryLimit,
                      const std::string& what) {
    const std::uint64_t bytes =
        std::uint64_t(std::max(width, 0)) * std::uint64_t(std::max(height, 0)) * bytesPerPixel;
    if (bytes > memoryLimit)
        throw Error(
            "", fmt::format("{} of {}×{} pixels need about {}, over the memory limit of {}", what,
                            width, height, formatBytes(bytes), formatLimitBytes(memoryLimit)));
}

}  // namespace stencilref::scenes
