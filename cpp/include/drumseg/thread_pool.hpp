// The worker pool of the batches (solve_batch, thick_batch): threads that share one work function,
// the calling thread waiting in slices so that a poll (Ctrl-C from Python) can ask for a stop.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>

#include "drumseg/batch.hpp"

namespace drumseg {

// Runs work() on nthreads threads (on the calling one when it is alone and nothing is polled),
// the calling thread waiting in slices of control.poll_seconds so that control.poll can ask for
// a stop (then `cancel` is set). Returns whether the poll asked for the stop.
bool run_pool(std::size_t nthreads, const std::function<void()>& work, std::atomic<bool>& failed,
              std::atomic<bool>& cancel, const BatchControl& control);

}  // namespace drumseg
