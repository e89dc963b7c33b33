// Stopping a threaded batch from Python (solve_batch, thick_batch): the token another Python thread
// sets, and the Ctrl-C check the batch's waiting thread polls.
#pragma once

#include <pybind11/pybind11.h>

#include <atomic>

namespace drumseg_bind {

namespace py = pybind11;

// A flag another Python thread sets to stop a running batch (e.g. a sweep driver whose main thread
// got KeyboardInterrupt); the workers read it between points. Registered as _core.CancelToken.
struct CancelToken {
    std::atomic<bool> flag{false};
};

// Called by a batch's waiting thread every 50 ms: Ctrl-C (a pending KeyboardInterrupt or any
// exception from a Python signal handler) stops the batch. Leaves the Python error set.
inline bool python_signal_pending() {
    py::gil_scoped_acquire gil;
    return PyErr_CheckSignals() != 0;
}

}  // namespace drumseg_bind
