#include "drumseg/batch.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <new>
#include <stdexcept>
#include <thread>

#include "drumseg/fill_interpolant.hpp"
#include "drumseg/phi_interpolant.hpp"
#include "drumseg/status.hpp"
#include "drumseg/thread_pool.hpp"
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
    const std::size_t r = P.row(i);
    return Mixture{P.g_aa[r], P.g_ab[r], P.g_ba[r], P.g_bb[r], P.c_a[r], P.c_b[r], P.p[r], P.a[r]};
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

namespace {

// Which map-level fast paths a batch may take: points that want no more than index, lacey,
// phi_core, phi_wall, u0 (nfev) can be served by one shared computation per mixture.
struct FastPaths {
    bool tables = false;             // variance table (variance_table.hpp)
    bool interpolants = false;       // interpolant in Phi (phi_interpolant.hpp)
    bool fill_interpolants = false;  // interpolant in u0 (fill_interpolant.hpp)
    bool runs() const { return tables || interpolants || fill_interpolants; }
};

bool wanted(const std::vector<Output>& outputs, Output o) {
    return std::find(outputs.begin(), outputs.end(), o) != outputs.end();
}

FastPaths fast_paths(const SolveOptions& options, const std::vector<Output>& outputs, bool variance_tables,
                     bool phi_tables, bool fill_tables) {
    // When asked for, percolation-like points of a half-filled drum that want no more than
    // index, lacey, phi_core, phi_wall, u0 come from the variance table (variance_table.hpp),
    // one ODE per mixture; points it cannot serve to rtol are solved on their own.
    const bool served_alone = options.method == Method::automatic &&
                              (wanted(outputs, Output::index) || wanted(outputs, Output::lacey)) &&
                              !wanted(outputs, Output::loading_residual) && !wanted(outputs, Output::asymmetry) &&
                              !std::any_of(outputs.begin(), outputs.end(), is_profile);
    FastPaths f;
    f.tables = variance_tables && served_alone;
    // Likewise size/general points from one mixture's interpolant in Phi (phi_interpolant.hpp).
    f.interpolants = phi_tables && served_alone;
    // And points of a drum not half full from one interpolant in u0 (fill_interpolant.hpp).
    f.fill_interpolants = fill_tables && served_alone;
    return f;
}

// Blocks of points taken by the threads one at a time: 64 points balance cheap and costly
// ones; with variance tables a block is a run of points sharing a mixture (up to 1024),
// so that one thread builds a mixture's table, not every thread. Ends with P.n.
std::vector<std::size_t> block_starts(const BatchParams& P, bool runs) {
    std::vector<std::size_t> starts;
    const std::size_t block = 64, run_max = 1024;
    for (std::size_t i = 0; i < P.n; ++i) {
        const std::size_t length = starts.empty() ? 0 : i - starts.back();
        if (starts.empty() || length == (runs ? run_max : block) ||
            (runs && !(mixture_at(P, i) == mixture_at(P, i - 1))))
            starts.push_back(i);
    }
    starts.push_back(P.n);
    return starts;
}

// One batch's points: how each is solved and where its outputs go. Shared (read-only, apart
// from the disjoint slots of out and status) by every thread of the pool.
class BatchRun {
public:
    BatchRun(const BatchParams& P, const SolveOptions& options, const std::vector<Output>& outputs,
             double* const* out, int* status, const FastPaths& paths)
        : P_(P), options_(options), outputs_(outputs), out_(out), status_(status), paths_(paths),
          profiles_(std::any_of(outputs.begin(), outputs.end(), is_profile)),
          to_wall_(wanted(outputs, Output::phi_wall)) {
        wants_.asymmetry = wanted(outputs, Output::asymmetry);
        // Profiles at x: each point solved as solve() does with every metric (Wants{}), so that
        // u_alpha, phi_alpha and the metrics equal a single solve bit for bit.
        if (profiles_) x_.assign(P.x, P.x + P.nx);
    }

    // The points [begin, end) on one thread's solver and caches, until `stopping` says so.
    template <class Stopping>
    void solve_block(PointSolver& solver, VarianceTables& table_cache, PhiInterpolants& phi_cache,
                     FillInterpolants& fill_cache, std::size_t begin, std::size_t end, Stopping stopping) const {
        for (std::size_t i = begin; i < end && !stopping(); ++i) {
            maybe_inject_fault(i);
            try {
                solve_point(solver, table_cache, phi_cache, fill_cache, i);
            } catch (const std::invalid_argument&) {
                status_[i] = STATUS_INVALID_INPUT;
                store(i, nullptr, 0, nullptr);
            }
        }
    }

private:
    // A point from the first fast path that serves it, else from its own solve.
    void solve_point(PointSolver& solver, VarianceTables& table_cache, PhiInterpolants& phi_cache,
                     FillInterpolants& fill_cache, std::size_t i) const {
        const Mixture m = mixture_at(P_, i);
        const double Phi = P_.Phi_at(i), fill = P_.fill_at(i);
        Metrics tm;
        std::size_t nfev = 0;
        if (paths_.tables && fill == 0.5 && table_cache.metrics(m, Phi, options_.rtol, &tm, &nfev) &&
            check_metrics(tm, options_.rtol) == STATUS_OK)
            return served(i, tm, nfev);
        if (paths_.interpolants && fill == 0.5 && phi_cache.metrics(m, Phi, options_, to_wall_, &tm))
            return served(i, tm, 0);
        if (paths_.fill_interpolants && fill != 0.5 && fill_cache.metrics(m, Phi, fill, options_, &tm))
            return served(i, tm, 0);
        const Solution s = solver.solve(m, Phi, fill, nullptr, x_, profiles_ ? Wants{} : wants_);
        status_[i] = s.status;
        store(i, status_success(s.status) ? &s.metrics : nullptr, s.nfev, &s);
    }

    void served(std::size_t i, const Metrics& m, std::size_t nfev) const {
        status_[i] = STATUS_OK;
        store(i, &m, nfev, nullptr);
    }

    // Output j of point i: a scalar out[j][i], or the nx values of a profile from out[j] + i nx.
    void store(std::size_t i, const Metrics* metrics, std::size_t nfev, const Solution* s) const {
        for (std::size_t j = 0; j < outputs_.size(); ++j) {
            const Output o = outputs_[j];
            if (is_profile(o)) {
                double* row = out_[j] + i * P_.nx;
                const std::vector<double>* v = !s ? nullptr : o == Output::u_alpha ? &s->u_alpha : &s->phi_alpha;
                for (std::size_t k = 0; k < P_.nx; ++k) row[k] = metrics && v ? (*v)[k] : NAN;
            } else {
                out_[j][i] = metrics || (s && o == Output::nfev) ? pick(metrics ? *metrics : s->metrics, nfev, o)
                                                                 : NAN;
            }
        }
    }

    const BatchParams& P_;
    const SolveOptions& options_;
    const std::vector<Output>& outputs_;
    double* const* out_;
    int* status_;
    FastPaths paths_;
    bool profiles_, to_wall_;
    Wants wants_;
    std::vector<double> x_;
};


}  // namespace

void solve_batch(const BatchParams& P, const SolveOptions& options, const std::vector<Output>& outputs,
                 double* const* out, int* status, int workers, bool variance_tables,
                 const BatchControl& control, bool phi_tables, bool fill_tables) {
    PointSolver probe(options);  // validates the options before any thread starts
    (void)probe;
    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    const std::size_t nthreads =
        std::min<std::size_t>(workers > 0 ? static_cast<std::size_t>(workers) : hw, std::max<std::size_t>(1, P.n));
    const FastPaths paths = fast_paths(options, outputs, variance_tables, phi_tables, fill_tables);
    const std::vector<std::size_t> starts = block_starts(P, paths.runs());
    const BatchRun run(P, options, outputs, out, status, paths);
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
    auto work = [&]() {
        try {
            PointSolver solver(options);
            VarianceTables table_cache;
            PhiInterpolants phi_cache;
            FillInterpolants fill_cache;
            for (;;) {
                const std::size_t b = next.fetch_add(1);
                if (b + 1 >= starts.size() || stopping()) break;
                run.solve_block(solver, table_cache, phi_cache, fill_cache, starts[b], starts[b + 1], stopping);
            }
        } catch (...) {
            // Not a bad point but a broken run (bad_alloc, GSL allocation): keep the first.
            std::lock_guard<std::mutex> lock(failure_mutex);
            if (!failure) failure = std::current_exception();
            failed.store(true);
        }
    };
    if (run_pool(nthreads, work, failed, cancel, control)) return;
    if (failure) std::rethrow_exception(failure);
    if (cancel.load()) throw Cancelled();
}

}  // namespace drumseg
