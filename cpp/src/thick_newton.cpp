#include "drumseg/thick_newton.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "drumseg/status.hpp"
#include "drumseg/thick_jacobian.hpp"

namespace drumseg {

namespace {

// A chord step (the last factorisation reused) is kept while it shrinks the scaled 2-norm of the
// residual at least this much; otherwise the Jacobian is refactorised where the iterate stands.
constexpr double CHORD_CONTRACTION = 0.2;
// Steps of a damped Newton run before it counts as failed: from c = Phi (the slow ones converge in
// ~35 steps, chord steps included), and from the last point of the continuation.
constexpr int NEWTON_FIRST_STEPS = 50;
constexpr int NEWTON_RUN_STEPS = 25;
// The continuation's first Lambda Pe (Newton from c = Phi converges there on every grid tried).
constexpr double FIRST_RUNG = 10.0;

double scaled_max(const std::vector<double>& R, const std::vector<double>& scale) {
    double m = 0.0;
    for (std::size_t k = 0; k < R.size(); ++k) {
        const double r = std::fabs(R[k]) / scale[k];
        if (!(r <= m)) m = r;  // NaN propagates
    }
    return m;
}

double scaled_norm2(const std::vector<double>& R, const std::vector<double>& scale) {
    double s = 0.0;
    for (std::size_t k = 0; k < R.size(); ++k) s += (R[k] / scale[k]) * (R[k] / scale[k]);
    return std::sqrt(s);
}

bool in_bounds(const std::vector<double>& v, double slack) {
    for (double x : v)
        if (!(x >= -slack && x <= 1.0 + slack)) return false;
    return true;
}

// The longest fraction (<= 1) of step that keeps c inside (-BOUND_SLACK, 1 + BOUND_SLACK),
// stopping 0.9 of the way to that boundary: outside [0, 1] the segregation flux c (1 - c) turns
// anti-diffusive and Newton wanders off. The slack is rounding: where the bed is sorted, cells sit
// within an ulp of 0 or 1 (the exact value is not representable) and their steps of 1e-17 must
// not cut everyone's step to nothing.
constexpr double BOUND_SLACK = 1e-13;

double to_boundary(const std::vector<double>& c, const Eigen::VectorXd& step) {
    double lambda = 1.0;
    for (std::size_t k = 0; k < c.size(); ++k) {
        const double next = c[k] + step[k];
        if (next < -BOUND_SLACK) lambda = std::fmin(lambda, 0.9 * (c[k] + BOUND_SLACK) / -step[k]);
        if (next > 1.0 + BOUND_SLACK) lambda = std::fmin(lambda, 0.9 * (1.0 + BOUND_SLACK - c[k]) / step[k]);
    }
    return std::fmax(lambda, 0.0);
}

}  // namespace

// The current iterate with its residual, the Jacobian's entries there and the inventory row's dense
// part, and a trial point of the same shape.
struct ThickNewton::Impl {
    ThickJacobian jacobian;  // pattern, ordering and symbolic factorisation kept per grid size
    std::vector<double> R, Rt, ct, dep_t, rest, rest_t, u;
    std::vector<Triplet> trip, trial;
    Eigen::VectorXd step, rhs;

    void resize(int n, int nh) {
        for (auto* v : {&R, &Rt, &ct, &rest, &rest_t}) v->resize(n);
        dep_t.resize(nh);
        step.resize(n);
        rhs.resize(n);
    }
    // Evaluates the trial point ct into Rt, dep_t, trial, rest_t.
    void try_point(ThickResidual& residual) {
        residual.evaluate(ct.data(), Rt.data(), dep_t.data(), &trial, rest_t.data());
    }
    // The trial point becomes the iterate.
    void accept(ThickField& f) {
        f.c.swap(ct);
        f.c_dep.swap(dep_t);
        R.swap(Rt);
        rest.swap(rest_t);
        trip.swap(trial);
    }
    // Factorises the Jacobian at the iterate; the step solves it with the inventory row bordered.
    // false: singular.
    bool factorize(const ThickGrid& grid, ThickField& f) {
        ++f.factorizations;
        u = rest;
        jacobian.load(trip, grid);
        const bool ok = jacobian.factorize();
        factorized_grid = ok ? std::make_pair(grid.nx, grid.neta) : std::make_pair(0, 0);
        return ok;
    }
    std::pair<int, int> factorized_grid{0, 0};  // the grid of the factorisation in hand, if any
    bool solve() {
        for (Eigen::Index k = 0; k < rhs.size(); ++k) rhs[k] = -R[k];
        return jacobian.solve_bordered(rhs, u, step);
    }
    // ct = c + lambda step.
    void advance(const std::vector<double>& c, double lambda) {
        for (std::size_t k = 0; k < c.size(); ++k) ct[k] = c[k] + lambda * step[k];
    }
};

ThickNewton::ThickNewton() : impl_(std::make_unique<Impl>()) {}
ThickNewton::~ThickNewton() = default;

namespace {
// Converged: the scaled residual within tol, and the inventory row (linear but for the deposits) to
// rounding, which one more step gives.
bool converged(const ThickField& f, const std::vector<double>& R, const std::vector<double>& scale, double tol) {
    const double rounding = 1e-14 * std::sqrt(static_cast<double>(R.size()));
    return f.residual <= tol && std::fabs(R[0]) / scale[0] <= rounding;
}
}  // namespace

ThickField ThickNewton::newton(const ThickGrid& grid, const ThickParams& params, const ThickNewtonOptions& opt,
                               const std::vector<double>& c0, int max_steps, bool reuse) {
    Impl& w = *impl_;
    const int n = static_cast<int>(grid.cells());
    w.resize(n, grid.nh);
    ThickResidual residual(grid, params);
    const std::vector<double>& scale = residual.scale();
    ThickField f;
    f.c = c0;
    f.c_dep.assign(grid.nh, params.Phi);
    residual.evaluate(f.c.data(), w.R.data(), f.c_dep.data(), &w.trip, w.rest.data());
    f.residual = scaled_max(w.R, scale);
    // The factorisation in hand is reused for the next step (a chord step); at the start, the last
    // solve's, if asked (a neighbour's Jacobian at its root: close to this one's at this start).
    bool chord = reuse && w.factorized_grid == std::make_pair(grid.nx, grid.neta);
    for (int steps = 0; !converged(f, w.R, scale, opt.tol); ++steps) {
        if (steps >= max_steps || !std::isfinite(f.residual)) {
            f.status = STATUS_THICK_NEWTON;
            return f;
        }
        if ((!chord && !w.factorize(grid, f)) || !w.solve()) {
            f.status = STATUS_THICK_SINGULAR;
            return f;
        }
        const double merit = scaled_norm2(w.R, scale);
        double lambda = to_boundary(f.c, w.step);
        bool accepted = false;
        if (chord) {
            // A chord step is taken whole or not at all: one that does not contract fast is the cue
            // to refactorise here, not to backtrack along a direction of an older Jacobian.
            w.advance(f.c, lambda);
            w.try_point(residual);
            accepted = scaled_norm2(w.Rt, scale) <= CHORD_CONTRACTION * merit || scaled_max(w.Rt, scale) <= opt.tol;
            chord = accepted;
            if (!accepted) continue;  // refactorised at the same iterate next time round
        } else {
            // Backtracking on the scaled 2-norm: full steps near the solution, shorter ones far from it.
            for (; lambda > 1e-8; lambda *= 0.5) {
                w.advance(f.c, lambda);
                w.try_point(residual);
                if (scaled_norm2(w.Rt, scale) <= (1.0 - 1e-4 * lambda) * merit || scaled_max(w.Rt, scale) <= opt.tol) {
                    accepted = true;
                    break;
                }
            }
            if (!accepted) {
                f.status = STATUS_THICK_NEWTON;
                return f;
            }
            // A full step that contracted well: the next one may reuse this factorisation.
            chord = lambda == 1.0 && scaled_norm2(w.Rt, scale) <= CHORD_CONTRACTION * merit;
        }
        w.accept(f);
        f.residual = scaled_max(w.R, scale);
        ++f.iterations;
    }
    f.status = STATUS_OK;
    return f;
}

bool ThickNewton::continuation(const ThickGrid& grid, const ThickParams& params, const ThickNewtonOptions& opt,
                               std::vector<double>& c, ThickField& spent) {
    const double target = params.Lambda * params.Pe;
    const int run = std::min(opt.max_iterations, NEWTON_RUN_STEPS);
    ThickParams q = params;
    double done = 0.0, factor = 3.0;
    while (done < target) {
        const double lp = done == 0.0 ? std::fmin(FIRST_RUNG, target) : std::fmin(done * factor, target);
        q.Lambda = lp / params.Pe;
        const ThickField g = newton(grid, q, opt, c, run);
        spent.iterations += g.iterations;
        spent.factorizations += g.factorizations;
        if (status_success(g.status)) {
            c = g.c;
            done = lp;
            factor = std::fmin(3.0, factor * factor);
        } else {
            factor = std::sqrt(factor);
            if (factor < 1.05) return false;
        }
    }
    return true;
}

ThickField ThickNewton::solve(const ThickGrid& grid, const ThickParams& params, const ThickNewtonOptions& opt,
                              const std::vector<double>* start) {
    const std::vector<double> uniform(grid.cells(), params.Phi);
    ThickField f;
    if (start && start->size() == grid.cells()) {
        f = newton(grid, params, opt, *start, std::min(opt.max_iterations, NEWTON_RUN_STEPS), true);
        if (status_success(f.status)) return bounded(f, opt);
    }
    const int warm_steps = f.iterations, warm_factorizations = f.factorizations;
    f = newton(grid, params, opt, uniform, std::min(opt.max_iterations, NEWTON_FIRST_STEPS));
    f.iterations += warm_steps;
    f.factorizations += warm_factorizations;
    if (f.status == STATUS_THICK_NEWTON && params.Lambda > 0.0) {
        // Strong segregation (sharp fronts, Lambda Pe = S delta0 / D >~ 30): Newton from c = Phi
        // may not find the root. Continuation in Lambda Pe: first with the first-order scheme
        // (limiter off, smooth), then the limited scheme from its answer; if that fails, with the
        // limited scheme itself.
        ThickField spent;
        spent.iterations = f.iterations;
        spent.factorizations = f.factorizations;
        for (const bool limited : {false, true}) {
            ThickParams q = params;
            q.limited = limited;
            std::vector<double> c = uniform;
            if (!continuation(grid, q, opt, c, spent)) continue;
            f = newton(grid, params, opt, c, opt.max_iterations);
            spent.iterations += f.iterations;
            spent.factorizations += f.factorizations;
            if (f.status != STATUS_THICK_NEWTON) break;
        }
        f.iterations = spent.iterations;
        f.factorizations = spent.factorizations;
    }
    return status_success(f.status) ? bounded(f, opt) : f;
}

ThickField& ThickNewton::bounded(ThickField& f, const ThickNewtonOptions& opt) {
    // Bounds: a converged field outside [0, 1] beyond rounding is no answer.
    const double slack = std::max(1e-12, 100.0 * opt.tol);
    if (!in_bounds(f.c, slack) || !in_bounds(f.c_dep, slack)) {
        f.status = STATUS_THICK_BOUNDS;
        return f;
    }
    for (double& x : f.c) x = std::clamp(x, 0.0, 1.0);
    for (double& x : f.c_dep) x = std::clamp(x, 0.0, 1.0);
    return f;
}

}  // namespace drumseg
