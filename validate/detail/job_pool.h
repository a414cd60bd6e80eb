#pragma once
/// The suite's thread pool: `jobs` threads take the next task until none is left.

#include <cstddef>
#include <functional>

namespace stencilref::validate::detail {

/// Runs `task(k)` for every k in [0, count) on `jobs` threads, each taking the next k when it is
/// free; `done(k)` follows each task, under one lock (never two at once). Returns when all ran.
void runJobs(std::size_t count, int jobs, const std::function<void(std::size_t)>& task,
             const std::function<void(std::size_t)>& done);

}  // namespace stencilref::validate::detail
