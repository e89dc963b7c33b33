#include "drumseg/thick_newton.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "drumseg/status.hpp"
#include "drumseg/thick_jacobian.hpp"

namespace drumseg {

struct ThickNewton::Impl {
    ThickJacobian jacobian;     // pattern, ordering and symbolic factorisation kept per grid size
    std::vector<Triplet> trial;
};

ThickNewton::ThickNewton() : impl_(std::make_unique<Impl>()) {}
ThickNewton::~ThickNewton() = default;

namespace {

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

}  // namespace

ThickField ThickNewton::newton(const ThickGrid& grid, const ThickParams& params, const ThickNewtonOptions& opt,
                               const std::vector<double>& start) {
    Impl& w = *impl_;
    const int n = static_cast<int>(grid.cells());
    ThickResidual residual(grid, params);
    const std::vector<double>& scale = residual.scale();
    ThickField f;
    f.c = start;
    f.c_dep.assign(grid.nh, params.Phi);
    std::vector<double> R(n), Rt(n), ct(n), dep_t(grid.nh), rest(n), rest_t(n);
    std::vector<Triplet> trip;
    residual.evaluate(f.c.data(), R.data(), f.c_dep.data(), &trip, rest.data());
    w.jacobian.load(trip, grid);
    f.residual = scaled_max(R, scale);
    Eigen::VectorXd step(n);
    // Converged: the scaled residual within tol, and the inventory row (linear but for the
    // deposits) to rounding, which one more quadratically convergent step gives.
    const double rounding = 1e-14 * std::sqrt(static_cast<double>(n));
    auto converged = [&] { return f.residual <= opt.tol && std::fabs(R[0]) / scale[0] <= rounding; };
    while (!converged()) {
        if (f.iterations >= opt.max_iterations || !std::isfinite(f.residual)) {
            f.status = STATUS_THICK_NEWTON;
            return f;
        }
        Eigen::VectorXd rhs(n);
        for (int k = 0; k < n; ++k) rhs[k] = -R[k];
        if (!w.jacobian.factorize() || !w.jacobian.solve_bordered(rhs, rest, step)) {
            f.status = STATUS_THICK_SINGULAR;
            return f;
        }
        // The step stops short of leaving (0, 1) (fraction to the boundary 0.9): outside it the
        // segregation flux c (1 - c) turns anti-diffusive and Newton wanders off.
        double lambda = 1.0;
        for (int k = 0; k < n; ++k) {
            if (step[k] < 0.0 && f.c[k] + step[k] < 0.0) lambda = std::fmin(lambda, -0.9 * f.c[k] / step[k]);
            if (step[k] > 0.0 && f.c[k] + step[k] > 1.0) lambda = std::fmin(lambda, 0.9 * (1.0 - f.c[k]) / step[k]);
        }
        // Backtracking on the scaled 2-norm: full steps near the solution, shorter ones far from it.
        const double merit = scaled_norm2(R, scale);
        bool accepted = false;
        for (; lambda > 1e-8; lambda *= 0.5) {
            for (int k = 0; k < n; ++k) ct[k] = f.c[k] + lambda * step[k];
            residual.evaluate(ct.data(), Rt.data(), dep_t.data(), &w.trial, rest_t.data());
            if (scaled_norm2(Rt, scale) <= (1.0 - 1e-4 * lambda) * merit || scaled_max(Rt, scale) <= opt.tol) {
                accepted = true;
                break;
            }
        }
        if (!accepted) {
            f.status = STATUS_THICK_NEWTON;
            return f;
        }
        f.c.swap(ct);
        f.c_dep.swap(dep_t);
        R.swap(Rt);
        rest.swap(rest_t);
        w.jacobian.load(w.trial, grid);
        f.residual = scaled_max(R, scale);
        ++f.iterations;
    }
    f.status = STATUS_OK;
    return f;
}

ThickField ThickNewton::solve(const ThickGrid& grid, const ThickParams& params, const ThickNewtonOptions& opt) {
    const std::vector<double> uniform(grid.cells(), params.Phi);
    ThickField f = newton(grid, params, opt, uniform);
    if (f.status == STATUS_THICK_NEWTON && params.Lambda > 0.0) {
        // Strong segregation (sharp fronts, Lambda Pe = S delta0 / D >~ 10): Newton from c = Phi
        // may not find the limited scheme's root. Continuation: the first-order scheme (limiter
        // off, smooth) along Lambda Pe = 1, 3, 9, ..., then the limited scheme from its answer.
        int spent = f.iterations;
        ThickParams q = params;
        q.limited = false;
        std::vector<double> c = uniform;
        for (double lp = std::fmin(1.0, params.Lambda * params.Pe);; lp = std::fmin(3.0 * lp, params.Lambda * params.Pe)) {
            q.Lambda = lp / params.Pe;
            const ThickField g = newton(grid, q, opt, c);
            spent += g.iterations;
            if (!status_success(g.status)) {
                f.iterations = spent;
                return f;
            }
            c = g.c;
            if (lp >= params.Lambda * params.Pe) break;
        }
        f = newton(grid, params, opt, c);
        f.iterations += spent;
    }
    if (!status_success(f.status)) return f;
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
