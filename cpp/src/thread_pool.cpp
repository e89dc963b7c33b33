#include "drumseg/thread_pool.hpp"

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace drumseg {

bool run_pool(std::size_t nthreads, const std::function<void()>& work, std::atomic<bool>& failed,
              std::atomic<bool>& cancel, const BatchControl& control) {
    if (nthreads == 1 && !control.poll) {
        work();
        return false;
    }
    bool polled_stop = false;
    std::mutex done_mutex;
    std::condition_variable done_cv;
    std::size_t running = 0;
    std::vector<std::thread> pool;
    auto join_all = [&] {
        for (auto& t : pool) t.join();
    };
    try {
        for (std::size_t k = 0; k < nthreads; ++k) {
            {
                std::lock_guard<std::mutex> lock(done_mutex);
                ++running;
            }
            pool.emplace_back([&] {
                work();
                std::lock_guard<std::mutex> lock(done_mutex);
                --running;
                done_cv.notify_all();
            });
        }
    } catch (...) {  // a thread could not start: stop the others, then report it
        failed.store(true);
        join_all();
        throw;
    }
    const auto slice = std::chrono::duration<double>(control.poll_seconds);
    std::unique_lock<std::mutex> lock(done_mutex);
    while (running > 0) {
        done_cv.wait_for(lock, slice, [&] { return running == 0; });
        if (running == 0 || !control.poll || polled_stop) continue;
        lock.unlock();
        if (control.poll()) {
            polled_stop = true;
            cancel.store(true);
        }
        lock.lock();
    }
    lock.unlock();
    join_all();
    return polled_stop;
}

}  // namespace drumseg
