#include "drumseg/batch.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <new>
#include <stdexcept>
#include <thread>

#include "drumseg/fill_interpolant.hpp"
#include "drumseg/phi_interpolant.hpp"
#include "drumseg/status.hpp"
#include "drumseg/variance_table.hpp"

namespace drumseg {

namespace {
// In the order of enum Output: the scalar outputs, then the profiles.
const std::vector<std::string> NAMES = {"u0",       "index",     "lacey",           "phi_core", "phi_wall",
                                        "asymmetry", "loading_residual", "nfev", "u_alpha",  "phi_alpha"};
const std::size_t N_SCALAR = 8;
const std::vector<std::string> SCALAR_NAMES(NAMES.begin(), NAMES.begin() + N_SCALAR);
const std::vector<std::string> PROFILE_NAMES(NAMES.begin() + N_SCALAR, NAMES.end());
}

const std::vector<std::string>& output_names() { return SCALAR_NAMES; }
const std::vector<std::string>& profile_output_names() { return PROFILE_NAMES; }
bool is_profile(Output o) { return static_cast<std::size_t>(o) >= N_SCALAR; }

Output output_from_name(const std::string& name) {
    for (std::size_t k = 0; k < NAMES.size(); ++k)
        if (NAMES[k] == name) return static_cast<Output>(k);
    std::string valid;
    for (const auto& n : NAMES) valid += (valid.empty() ? "'" : ", '") + n + "'";
    throw std::invalid_argument("outputs must be among " + valid + ", got '" + name + "'");
}

namespace {

std::atomic<long> fault_index{-1};
std::atomic<int> fault_kind{0};

void maybe_inject_fault(std::size_t i) {
    if (static_cast<long>(i) != fault_index.load(std::memory_order_relaxed)) return;
    if (fault_kind.load() == 1) throw std::bad_alloc();
    throw std::runtime_error("injected failure at point " + std::to_string(i) + " (test hook)");
}

Mixture mixture_at(const BatchParams& P, std::size_t i) {
    return Mixture{P.g_aa[i], P.g_ab[i], P.g_ba[i], P.g_bb[i], P.c_a[i], P.c_b[i], P.p[i], P.a[i]};
}

double pick(const Metrics& m, std::size_t nfev, Output o) {
    switch (o) {
        case Output::u0: return m.u0;
        case Output::index: return m.index;
        case Output::lacey: return m.lacey;
        case Output::phi_core: return m.phi_core;
        case Output::phi_wall: return m.phi_wall;
        case Output::asymmetry: return m.asymmetry;
        case Output::loading_residual: return m.loading_residual;
        case Output::nfev: return static_cast<double>(nfev);
        default: break;  // profiles: not a scalar
    }
    return NAN;
}

}  // namespace

namespace testing {
void inject_batch_fault(long index, int kind) {
    fault_kind.store(kind);
    fault_index.store(index);
}
}  // namespace testing

void solve_batch(const BatchParams& P, const SolveOptions& options, const std::vector<Output>& outputs,
                 double* const* out, int* status, int workers, bool variance_tables,
                 const BatchControl& control, bool phi_tables, bool fill_tables) {
    auto wanted = [&](Output o) { return std::find(outputs.begin(), outputs.end(), o) != outputs.end(); };
    Wants wants;
    wants.asymmetry = wanted(Output::asymmetry);
    PointSolver probe(options);  // validates the options before any thread starts
    (void)probe;

    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    const std::size_t nthreads =
        std::min<std::size_t>(workers > 0 ? static_cast<std::size_t>(workers) : hw, std::max<std::size_t>(1, P.n));

    // When asked for, percolation-like points of a half-filled drum that want no more than
    // index, lacey, phi_core, phi_wall, u0 come from the variance table (variance_table.hpp),
    // one ODE per mixture; points it cannot serve to rtol are solved on their own.
    const bool served_alone = options.method == Method::automatic &&
                              (wanted(Output::index) || wanted(Output::lacey)) &&
                              !wanted(Output::loading_residual) && !wanted(Output::asymmetry) &&
                              !std::any_of(outputs.begin(), outputs.end(), is_profile);
    const bool tables = variance_tables && served_alone;
    // Likewise size/general points from one mixture's interpolant in Phi (phi_interpolant.hpp).
    const bool interpolants = phi_tables && served_alone;
    // And points of a drum not half full from one interpolant in u0 (fill_interpolant.hpp).
    const bool fill_interpolants = fill_tables && served_alone;
    const bool runs = tables || interpolants || fill_interpolants;

    // Blocks of points taken by the threads one at a time: 64 points balance cheap and costly
    // ones; with variance tables a block is a run of points sharing a mixture (up to 1024),
    // so that one thread builds a mixture's table, not every thread.
    std::vector<std::size_t> starts;
    const std::size_t block = 64, run_max = 1024;
    for (std::size_t i = 0; i < P.n; ++i) {
        const std::size_t length = starts.empty() ? 0 : i - starts.back();
        if (starts.empty() || length == (runs ? run_max : block) ||
            (runs && !(mixture_at(P, i) == mixture_at(P, i - 1))))
            starts.push_back(i);
    }
    starts.push_back(P.n);
    std::atomic<std::size_t> next{0};

    // Stops: the caller's flag (read between points) and the first failure of any thread,
    // carried out of the pool and rethrown below.
    std::atomic<bool> own_cancel{false};
    std::atomic<bool>& cancel = control.cancel ? *control.cancel : own_cancel;
    std::atomic<bool> failed{false};
    std::exception_ptr failure;
    std::mutex failure_mutex;
    auto stopping = [&] {
        return failed.load(std::memory_order_relaxed) || cancel.load(std::memory_order_relaxed);
    };

    // Profiles at x: each point solved as solve() does with every metric (Wants{}), so that
    // u_alpha, phi_alpha and the metrics equal a single solve bit for bit.
    const bool profiles = std::any_of(outputs.begin(), outputs.end(), is_profile);
    const std::vector<double> x = profiles ? std::vector<double>(P.x, P.x + P.nx) : std::vector<double>{};
    // Output j of point i: a scalar out[j][i], or the nx values of a profile from out[j] + i nx.
    auto store = [&](std::size_t i, const Metrics* metrics, std::size_t nfev, const Solution* s) {
        for (std::size_t j = 0; j < outputs.size(); ++j) {
            const Output o = outputs[j];
            if (is_profile(o)) {
                double* row = out[j] + i * P.nx;
                const std::vector<double>* v = !s ? nullptr : o == Output::u_alpha ? &s->u_alpha : &s->phi_alpha;
                for (std::size_t k = 0; k < P.nx; ++k) row[k] = metrics && v ? (*v)[k] : NAN;
            } else {
                out[j][i] = metrics || (s && o == Output::nfev) ? pick(metrics ? *metrics : s->metrics, nfev, o)
                                                                : NAN;
            }
        }
    };
    auto solve_block = [&](PointSolver& solver, VarianceTables& table_cache, PhiInterpolants& phi_cache,
                           FillInterpolants& fill_cache, std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end && !stopping(); ++i) {
            maybe_inject_fault(i);
            const Mixture m = mixture_at(P, i);
            try {
                Metrics tm;
                std::size_t nfev = 0;
                if (tables && P.fill[i] == 0.5 && table_cache.metrics(m, P.Phi[i], options.rtol, &tm, &nfev) &&
                    check_metrics(tm, options.rtol) == STATUS_OK) {
                    status[i] = STATUS_OK;
                    store(i, &tm, nfev, nullptr);
                    continue;
                }
                if (interpolants && P.fill[i] == 0.5 && phi_cache.metrics(m, P.Phi[i], options, wanted(Output::phi_wall), &tm)) {
                    status[i] = STATUS_OK;
                    store(i, &tm, 0, nullptr);
                    continue;
                }
                if (fill_interpolants && P.fill[i] != 0.5 && fill_cache.metrics(m, P.Phi[i], P.fill[i], options, &tm)) {
                    status[i] = STATUS_OK;
                    store(i, &tm, 0, nullptr);
                    continue;
                }
                const Solution s = solver.solve(m, P.Phi[i], P.fill[i], nullptr, x, profiles ? Wants{} : wants);
                status[i] = s.status;
                store(i, status_success(s.status) ? &s.metrics : nullptr, s.nfev, &s);
            } catch (const std::invalid_argument&) {
                status[i] = STATUS_INVALID_INPUT;
                store(i, nullptr, 0, nullptr);
            }
        }
    };
    auto work = [&]() {
        try {
            PointSolver solver(options);
            VarianceTables table_cache;
            PhiInterpolants phi_cache;
            FillInterpolants fill_cache;
            for (;;) {
                const std::size_t b = next.fetch_add(1);
                if (b + 1 >= starts.size() || stopping()) break;
                solve_block(solver, table_cache, phi_cache, fill_cache, starts[b], starts[b + 1]);
            }
        } catch (...) {
            // Not a bad point but a broken run (bad_alloc, GSL allocation): keep the first.
            std::lock_guard<std::mutex> lock(failure_mutex);
            if (!failure) failure = std::current_exception();
            failed.store(true);
        }
    };

    bool polled_stop = false;
    if (nthreads == 1 && !control.poll) {
        work();
    } else {
        // The calling thread waits in slices, so that control.poll can ask for a stop.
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
    }
    if (polled_stop) return;
    if (failure) std::rethrow_exception(failure);
    if (cancel.load()) throw Cancelled();
}

}  // namespace drumseg
