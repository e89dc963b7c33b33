#include "drumseg/thick_batch.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "drumseg/status.hpp"
#include "drumseg/thread_pool.hpp"

namespace drumseg {

namespace {

const std::vector<std::string> NAMES = {"index",  "lacey",           "phi_core",          "phi_wall", "index_drum",
                                        "x_min",  "r_core",          "inventory_error",   "newton_iterations",
                                        "residual", "factorizations"};

double pick(const ThickSolution& s, ThickOutput o) {
    switch (o) {
        case ThickOutput::index: return s.index;
        case ThickOutput::lacey: return s.lacey;
        case ThickOutput::phi_core: return s.phi_core;
        case ThickOutput::phi_wall: return s.phi_wall;
        case ThickOutput::index_drum: return s.index_drum;
        case ThickOutput::x_min: return s.x_min;
        case ThickOutput::r_core: return s.r_core;
        case ThickOutput::inventory_error: return s.inventory_error;
        case ThickOutput::newton_iterations: return s.newton_iterations;
        case ThickOutput::residual: return s.residual;
        case ThickOutput::factorizations: return s.factorizations;
    }
    return NAN;
}

// Point i may start from point i - 1's field (same chain, see THICK_CHAIN): same eps, Phi and fill,
// Lambda and Pe within a factor 2 (a map's neighbours; Lambda = 0 is solved directly).
bool neighbours(const ThickColumns& P, std::size_t i) {
    auto close = [](double a, double b) { return a > 0.0 && b > 0.0 && a <= 2.0 * b && b <= 2.0 * a; };
    return P.eps[i] == P.eps[i - 1] && P.Phi[i] == P.Phi[i - 1] && P.fill[i] == P.fill[i - 1] &&
           close(P.Lambda[i], P.Lambda[i - 1]) && close(P.Pe[i], P.Pe[i - 1]);
}

}  // namespace

const std::vector<std::string>& thick_output_names() { return NAMES; }

ThickOutput thick_output_from_name(const std::string& name) {
    for (std::size_t k = 0; k < NAMES.size(); ++k)
        if (NAMES[k] == name) return static_cast<ThickOutput>(k);
    std::string valid;
    for (const auto& n : NAMES) valid += (valid.empty() ? "'" : ", '") + n + "'";
    throw std::invalid_argument("outputs must be among " + valid + ", got '" + name + "'");
}

void thick_batch(const ThickColumns& P, const ThickOptions& options, const std::vector<ThickOutput>& outputs,
                 double* const* out, int* status, int workers, const BatchControl& control) {
    validate_thick(0.1, 0.0, 1.0, 0.5, 0.5, options);  // the options, before any thread starts
    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    const std::size_t nthreads =
        std::min<std::size_t>(workers > 0 ? static_cast<std::size_t>(workers) : hw, std::max<std::size_t>(1, P.n));
    const std::size_t block = THICK_CHAIN;  // a thread takes whole chains, so starts do not depend on threads
    std::atomic<std::size_t> next{0};
    std::atomic<bool> own_cancel{false};
    std::atomic<bool>& cancel = control.cancel ? *control.cancel : own_cancel;
    std::atomic<bool> failed{false};
    std::exception_ptr failure;
    std::mutex failure_mutex;
    auto work = [&] {
        try {
            ThickNewton workspace;  // one per thread: pattern and symbolic factorisation reused
            std::vector<double> previous;  // the last point's field, if it succeeded
            for (;;) {
                const std::size_t begin = next.fetch_add(block);
                if (begin >= P.n || failed.load() || cancel.load()) break;
                for (std::size_t i = begin; i < std::min(P.n, begin + block) && !cancel.load(); ++i) {
                    const bool warm = i > begin && !previous.empty() && neighbours(P, i);
                    ThickSolution s;
                    try {
                        s = thick_solve(P.eps[i], P.Lambda[i], P.Pe[i], P.Phi[i], P.fill[i], nullptr, options,
                                        &workspace, warm ? &previous : nullptr);
                    } catch (const std::invalid_argument&) {
                        s.status = STATUS_INVALID_INPUT;
                    }
                    if (status_success(s.status)) previous.swap(s.c);
                    else previous.clear();
                    status[i] = s.status;
                    for (std::size_t j = 0; j < outputs.size(); ++j)
                        out[j][i] = status_success(s.status) ? pick(s, outputs[j]) : NAN;
                }
            }
        } catch (...) {
            std::lock_guard<std::mutex> lock(failure_mutex);
            if (!failure) failure = std::current_exception();
            failed.store(true);
        }
    };
    for (std::size_t i = 0; i < P.n; ++i) {  // points never reached (a stop) stay NaN
        status[i] = STATUS_INVALID_INPUT;
        for (std::size_t j = 0; j < outputs.size(); ++j) out[j][i] = NAN;
    }
    if (run_pool(nthreads, work, failed, cancel, control)) return;
    if (failure) std::rethrow_exception(failure);
    if (cancel.load()) throw Cancelled();
}

}  // namespace drumseg
