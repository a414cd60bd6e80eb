// A pool of jthreads over an atomic counter.

#include "validate/detail/job_pool.h"

#include <atomic>
#include <mutex>
#include <thread>
#include <vector>

namespace stencilref::validate::detail {

void runJobs(std::size_t count, int jobs, const std::function<void(std::size_t)>& task,
             const std::function<void(std::size_t)>& done) {
    std::atomic<std::size_t> next{0};
    std::mutex mutex;
    std::vector<std::jthread> workers;
    for (int j = 0; j < jobs; ++j)
        workers.emplace_back([&] {
            for (std::size_t k; (k = next++) < count;) {
                task(k);
                const std::lock_guard lock(mutex);
                done(k);
            }
        });
}

}  // namespace stencilref::validate::detail
