#include "drumseg/solver.hpp"

#include <gsl/gsl_errno.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "drumseg/format.hpp"
#include "drumseg/fill.hpp"
#include "drumseg/gsl_errors.hpp"
#include "drumseg/hermite.hpp"
#include "drumseg/numerics.hpp"
#include "drumseg/paths.hpp"
#include "drumseg/shooting.hpp"
#include "drumseg/status.hpp"

namespace drumseg {

void validate_Phi(double Phi) {
    if (!(std::isfinite(Phi) && Phi > 0.0 && Phi < 1.0))
        throw std::invalid_argument("Phi must be in (0, 1) (mean number fraction of species alpha), got " +
                                    format_number(Phi));
}

void validate_rtol(double rtol) {
    if (!(std::isfinite(rtol) && rtol > 0.0 && rtol < 1.0))
        throw std::invalid_argument("rtol must be in (0, 1), got " + format_number(rtol));
}

Method choose_method(const Closure& closure, double Phi, double rtol) {
    if (closure.surface_closed_form()) return Method::closed_form;
    // From the work-precision data (bench/README_wp.md): the cost of an explicit stepper is
    // set by the relaxation rate at the fixed point the profile settles on towards the wall,
    // lambda = |1 - dphi/du| there, not by the steepest part of phi (crossed quickly).
    // Past lambda ~ 100 BDF wins; below, rkck for loose and rk8pd for tight tolerances.
    const double u_inf = closure.wall_limit(Phi);
    const ClosurePoint c = closure.at(std::isfinite(u_inf) ? u_inf : Phi, 1e12);
    const double lambda = c.exists && std::isfinite(c.dphi_du) ? std::fabs(1.0 - c.dphi_du) : 0.0;
    if (lambda > 100.0) return Method::msbdf;
    return rtol >= 1e-6 ? Method::rkck : Method::rk8pd;
}

namespace {

// Index order that sorts v ascending.
std::vector<std::size_t> argsort(const std::vector<double>& v) {
    std::vector<std::size_t> idx(v.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
    return idx;
}

// Evaluate a half at arbitrary (unsorted) t, keeping the caller's order.
HalfResult half_at(SpeciesPath& path, const Closure& closure, double u0, int side, const std::vector<double>& t,
                   std::vector<double>& u, const Fill& fill, double Phi, unsigned integrals,
                   bool to_wall = false) {
    const auto idx = argsort(t);
    std::vector<double> ts(t.size()), us(t.size());
    for (std::size_t k = 0; k < t.size(); ++k) ts[k] = t[idx[k]];
    const HalfResult r =
        path.half(closure, u0, side, ts.data(), us.data(), ts.size(), fill, Phi, integrals, to_wall);
    u.assign(t.size(), 0.0);
    for (std::size_t k = 0; k < t.size(); ++k) u[idx[k]] = us[k];
    return r;
}

// The profile arrays at x, NaN (valid False) until filled in.
void blank_profile(Solution& sol, const std::vector<double>& x) {
    const std::size_t n = x.size();
    sol.x = x;
    sol.u_alpha.assign(n, NAN);
    sol.phi_alpha.assign(n, NAN);
    sol.F.assign(n, NAN);
    sol.psi.assign(n, NAN);
    sol.valid.assign(n, 0);
}

double q_of_x(double x) { return 2.0 * x / ((1.0 - std::fabs(x)) * (1.0 + std::fabs(x))); }

// Grid in t shared by both halves for the asymmetry metric: geometric from
// t = 1e-8 (|x| = 1e-4) to the wall, so that a validity band as narrow as a few
// hundredths around x = 0 still holds many points.
std::vector<double> asymmetry_grid() {
    std::vector<double> t;
    const int n = 96;
    for (int k = 0; k < n; ++k) t.push_back(1e-8 * std::pow(36.0 / 1e-8, k / (n - 1.0)));
    return t;
}

// With percolation (equal amplification only) the screening e^{p u_alpha} moves to the new
// beta: phi_beta = c_b e^{-p} e^{p u'} u' / (c_b e^{-p} e^{p u'} u' + c_a (1-u')), u' = u_beta,
// i.e. the same closure with c_a' / c_b' = (c_b / c_a) e^{-p}, p' = p: only the ratio matters
// there (phi, the wall limit), taken in logs so that c_b e^{-p} cannot underflow. p = 0: the
// plain exchange (the general closure depends on c_a, c_b themselves).
Mixture labels_exchanged(const Mixture& m) {
    const double c_ratio = m.p == 0.0 ? m.c_b : std::exp(std::log(m.c_b) - std::log(m.c_a) - m.p);
    return Mixture{m.g_bb, m.g_ba, m.g_ab, m.g_aa, c_ratio, m.p == 0.0 ? m.c_a : 1.0, m.p, m.a};
}

// A trace of beta (Phi -> 1) would live in the digits of u ~ 1 on the ODE path: solve for
// beta instead, exchanging the species' labels (exact for p = 0; S, P, Q and so F are
// symmetric in the labels), and map back.
// (p < 0 is left alone: exchanged, its screening layer at u_alpha ~ 1 - e^{p} becomes
// resolvable in u_beta and stiff enough to stall msbdf, while unexchanged it is below the
// rounding of u and harmless for p >= -50. Nor when c_a' would not be a normal number.)
bool exchanges_labels(const Mixture& m, const Closure& closure, double Phi, bool method_is_closed_form) {
    if (!(Phi > 0.5) || method_is_closed_form) return false;
    if (m.p == 0.0) return true;
    if (!(closure.equal_amplification() && m.p > 0.0 && m.p < 700.0)) return false;
    const double c = labels_exchanged(m).c_a;
    return c >= DBL_MIN && c <= DBL_MAX;
}

}  // namespace

Method resolved_method(const Mixture& mixture, double Phi, double fill, double rtol) {
    validate_Phi(Phi);
    make_fill(fill);
    validate_rtol(rtol);
    const Closure closure(mixture);
    const Method method = choose_method(closure, Phi, rtol);
    if (!exchanges_labels(mixture, closure, Phi, method == Method::closed_form)) return method;
    return choose_method(Closure(labels_exchanged(mixture)), 1.0 - Phi, rtol);  // as solve_exchanged's solve
}

namespace {
bool all_finite(const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}
}  // namespace

PointSolver::PointSolver(const SolveOptions& options) : opts_(options) {
    disable_gsl_abort();
    validate_rtol(options.rtol);
    if (options.nmax < 1) throw std::invalid_argument("nmax must be >= 1");
    if (!(options.hmin >= 0.0)) throw std::invalid_argument("hmin must be >= 0");
    if (!(std::isfinite(options.atol))) throw std::invalid_argument("atol must be finite");
}

PointSolver::~PointSolver() = default;

SpeciesPath& PointSolver::path_for(Method method, double atol) {
    auto& slot = paths_[static_cast<int>(method)];
    if (!slot) {
        OdeOptions ode;
        ode.stepper = method;
        ode.rtol = opts_.rtol;
        ode.atol = atol;
        ode.nmax = opts_.nmax;
        ode.hmin = opts_.hmin;
        slot = make_path(method, ode);
    }
    slot->set_tolerances(opts_.rtol, atol);
    return *slot;
}

Solution solve(const Mixture& mixture, double Phi, double fill, const Flow* flow, const std::vector<double>& x,
               const SolveOptions& options, const Wants& wants) {
    PointSolver solver(options);
    return solver.solve(mixture, Phi, fill, flow, x, wants);
}

Solution PointSolver::solve_exchanged(const Mixture& m, double Phi, double fill, const Flow* flow,
                                     const std::vector<double>& x, const Wants& wants) {
    // (F is not invariant for p != 0, since P scales by e^{-p u_alpha}: it is recomputed below
    // with the original closure.)
    const Mixture swapped = labels_exchanged(m);
    Flow flow_swapped;
    if (flow) flow_swapped = Flow{flow->g, flow->theta_b, flow->theta_a, flow->mu_b, flow->mu_a, flow->lam};
    // This solver's own workspaces (1 - Phi < 1/2: no second exchange).
    Solution s = this->solve(swapped, 1.0 - Phi, fill, flow ? &flow_swapped : nullptr, x, wants);
    for (double& u : s.u_alpha) u = 1.0 - u;
    for (double& phi : s.phi_alpha) phi = 1.0 - phi;
    Metrics& mt = s.metrics;
    mt.u0 = 1.0 - mt.u0;
    mt.phi_core = 1.0 - mt.phi_core;
    mt.phi_wall = 1.0 - mt.phi_wall;
    mt.loading_residual = -mt.loading_residual;
    if (m.p != 0.0) {
        const Closure original(m);
        for (std::size_t k = 0; k < s.x.size(); ++k) {
            if (!std::isfinite(s.u_alpha[k])) continue;
            const ClosurePoint c = original.at(s.u_alpha[k], q_of_x(s.x[k]));
            s.F[k] = c.F;
            s.psi[k] = c.psi;
            s.valid[k] = c.valid;
        }
    }
    return s;  // index, lacey, asymmetry, v, R (and for p = 0 F, psi, valid) are exchange-invariant
}

Solution PointSolver::solve(const Mixture& mixture, double Phi, double fill_fraction, const Flow* flow,
                            const std::vector<double>& x, const Wants& wants) {
    const SolveOptions& options = opts_;
    validate_Phi(Phi);
    const Closure closure(mixture);
    const Fill fill = make_fill(fill_fraction);
    if (flow) validate(*flow);
    for (double xi : x)
        if (!(std::isfinite(xi) && xi > -1.0 && xi < 1.0))
            throw std::invalid_argument("x must lie in (-1, 1) (position along the free surface), got " +
                                        format_number(xi));

    const Method method = options.method == Method::automatic ? choose_method(closure, Phi, options.rtol)
                                                              : options.method;
    if (method == Method::closed_form && !closure.surface_closed_form())
        throw std::invalid_argument(
            "method 'closed-form' needs the surface scene (equal amplification and p = 0); use 'auto' or an "
            "ODE stepper");
    if (exchanges_labels(mixture, closure, Phi, method == Method::closed_form))
        return solve_exchanged(mixture, Phi, fill_fraction, flow, x, wants);
    const double atol = options.atol > 0 ? options.atol : options.rtol * std::fmin(Phi, 1.0 - Phi);
    SpeciesPath* path = &path_for(method, atol);

    Solution sol;
    sol.method = method_name(method);
    int status = STATUS_OK;

    // u0: exact at half fill in every scene (MODEL.md section 4), else shooting.
    double u0 = Phi;
    // The ODE path carries M1 and M2 together: the shooting's last half (at the root) is the
    // deposition half itself when no profile point and no wall value is asked for.
    bool have_dep = false;
    HalfResult dep_shot;
    if (!fill.half()) {
        Shooting sh{path, &closure, &fill, Phi};
        status = shoot_u0(sh, options.rtol, &u0);
        sol.nfev += sh.nfev;
        // u0 is as accurate as the loading excess f(u0) over its slope: where the loading
        // hardly depends on u0 (a nearly fully segregated bed) the same integration error moves
        // u0 by more than rtol of the trace. Shoot again with the ODE tolerance tightened by
        // that slope, or say that rtol cannot be reached (STATUS_TOLERANCE).
        const double sigma = status == STATUS_OK ? loading_sensitivity(sh, Phi) : 1.0;
        if (sigma < 0.5) {
            const double rtol_ode = options.rtol * sigma / 2;
            if (rtol_ode < MIN_ODE_RTOL) {
                status = STATUS_TOLERANCE;
            } else {
                path->set_tolerances(rtol_ode, rtol_ode * std::fmin(Phi, 1.0 - Phi));
                sh = Shooting{path, &closure, &fill, Phi};
                status = shoot_u0(sh, rtol_ode, &u0);
                sol.nfev += sh.nfev;
                path->set_tolerances(options.rtol, atol);
            }
        }
        have_dep = method != Method::closed_form && status == STATUS_OK && sigmoid(sh.y_last[0]) == u0 &&
                   sigma >= 0.5;
        if (have_dep) dep_shot = sh.r_last;
        if (status != STATUS_OK) {
            // No loading-consistent profile: nothing to show but the reason.
            blank_profile(sol, x);
            if (flow) sol.v.assign(x.size(), NAN), sol.R.assign(x.size(), NAN);
            Metrics& m = sol.metrics;
            m.u0 = m.index = m.lacey = m.phi_core = m.phi_wall = m.asymmetry = m.loading_residual = NAN;
            sol.status = status;
            sol.message = status_message(status);
            return sol;
        }
    }

    // Split requested points by half; symmetric closures serve x < 0 from x > 0.
    const bool symmetric = closure.equal_amplification();
    std::vector<double> t_dep, t_ero;
    std::vector<std::size_t> at_dep, at_ero;
    for (std::size_t k = 0; k < x.size(); ++k) {
        const bool dep = x[k] >= 0 || symmetric;
        (dep ? t_dep : t_ero).push_back(t_of_x(x[k]));
        (dep ? at_dep : at_ero).push_back(k);
    }
    const bool asymmetric_metric = wants.asymmetry && !symmetric;
    const std::vector<double> t_asym = asymmetric_metric ? asymmetry_grid() : std::vector<double>{};
    const std::size_t n_dep = t_dep.size(), n_ero = t_ero.size();
    t_dep.insert(t_dep.end(), t_asym.begin(), t_asym.end());
    t_ero.insert(t_ero.end(), t_asym.begin(), t_asym.end());

    // The metrics' pass over the deposition half is the same whatever is asked for: both bed
    // integrals (the loading guard needs M1), on to the wall in non-autonomous scenes (a model
    // limit there leaves no bed), and no stops at profile points (they would change the steps):
    // so a point's status and metrics do not depend on the outputs or the x asked for.
    const bool to_wall = !symmetric;
    const bool reuse = have_dep && !to_wall;
    const HalfResult dep =
        reuse ? dep_shot : path->half(closure, u0, +1, nullptr, nullptr, 0, fill, Phi, BOTH_INTEGRALS, to_wall);
    if (!reuse) sol.nfev += dep.nfev;  // (a reused half is counted in the shooting's work)
    // A model limit before the wall on the deposition half: the profile up to there, no metrics.
    status = combine_status(status, dep.status > 0 ? STATUS_BED_UNDEFINED : dep.status);
    // The profile (and the asymmetry grid) on the deposition half: a second pass, when asked for.
    std::vector<double> u_dep, u_ero;
    if (!t_dep.empty()) {
        // (with the integrals too: their error control keeps u's steps as fine as the metrics')
        const unsigned integrals = method == Method::closed_form ? NO_INTEGRALS : BOTH_INTEGRALS;
        const HalfResult r = half_at(*path, closure, u0, +1, t_dep, u_dep, fill, Phi, integrals);
        sol.nfev += r.nfev;
        status = combine_status(status, r.status > 0 ? STATUS_BED_UNDEFINED : r.status);
        if (r.status == STATUS_OK && !all_finite(u_dep)) status = combine_status(status, STATUS_NOT_FINITE);
    }
    HalfResult ero;
    if (!symmetric && !t_ero.empty()) {
        ero = half_at(*path, closure, u0, -1, t_ero, u_ero, fill, Phi, NO_INTEGRALS);
        sol.nfev += ero.nfev;
        status = combine_status(status, ero.status);
        if (ero.status == STATUS_OK && !all_finite(u_ero)) status = combine_status(status, STATUS_NOT_FINITE);
    }

    // Profile at the requested x.
    const std::size_t n = x.size();
    blank_profile(sol, x);
    auto fill_point = [&](std::size_t k, double u) {
        if (!std::isfinite(u)) return;
        const ClosurePoint c = closure.at(u, q_of_x(x[k]));
        sol.u_alpha[k] = u;
        if (!c.exists) return;
        sol.phi_alpha[k] = c.phi;
        sol.F[k] = c.F;
        sol.psi[k] = c.psi;
        sol.valid[k] = c.valid;
    };
    for (std::size_t j = 0; j < n_dep; ++j) fill_point(at_dep[j], u_dep[j]);
    for (std::size_t j = 0; j < n_ero; ++j) fill_point(at_ero[j], u_ero[j]);

    // Metrics (MODEL.md section 7).
    Metrics& m = sol.metrics;
    m.u0 = u0;
    m.phi_core = closure.at(u0, 0.0).phi;
    // Autonomous scenes: the direction of u(t) never changes, u0 decides the limit.
    m.phi_wall = closure.at(closure.wall_limit(symmetric ? u0 : dep.u_end), HUGE_VAL).phi;
    m.index = index_of_variance(bed_variance(dep.M2, fill), Phi);
    m.loading_residual = loading_residual(dep.M1, dep.M1c, Phi, fill);
    status = combine_status(status, check_loading(m.loading_residual, Phi, options.rtol));
    if (asymmetric_metric) {
        double worst = 0.0;
        for (std::size_t j = 0; j < t_asym.size(); ++j) {
            const double up = u_dep[n_dep + j], um = u_ero[n_ero + j];
            if (!std::isfinite(up) || !std::isfinite(um)) continue;
            const double q = q_of_t(t_asym[j], +1);
            const ClosurePoint cp = closure.at(up, q), cm = closure.at(um, -q);
            if (!cp.exists || !cm.exists) continue;
            if (!(cp.valid && cm.valid)) continue;
            worst = std::fmax(worst, std::fabs(cp.phi - cm.phi));
        }
        m.asymmetry = worst;
    }
    status = combine_status(status, check_metrics(m, options.rtol));

    if (!status_success(status))
        m.u0 = m.index = m.lacey = m.phi_core = m.phi_wall = m.asymmetry = m.loading_residual = NAN;

    // Velocity and active-layer content, only when a Flow is given.
    if (flow) {
        sol.v.assign(n, NAN);
        sol.R.assign(n, NAN);
        if (!flow->composition_dependent()) {
            const double C = flow->C(0.5);
            for (std::size_t k = 0; k < n; ++k) sol.v[k] = velocity_closed_form(C, flow->lam, x[k]);
        } else {
            // u(x) between solver points: Hermite in t on each half, exact slopes.
            const int N = 2000;
            std::vector<double> tg(N + 1);
            for (int k = 0; k <= N; ++k) tg[k] = T_WALL * k / N;
            bool closure_breaks = false;
            auto build = [&](int side) {
                std::vector<double> ug, dg(N + 1);
                const HalfResult r = half_at(*path, closure, u0, side, tg, ug, fill, Phi, NO_INTEGRALS);
                sol.nfev += r.nfev;
                closure_breaks = closure_breaks || r.status == STATUS_CLOSURE_BREAKS;
                for (int k = 0; k <= N; ++k) dg[k] = path->slope(closure, tg[k], ug[k], side);
                return Hermite(tg, ug, dg);
            };
            const Hermite h_dep = build(+1);
            const Hermite h_ero = symmetric ? h_dep : build(-1);
            const std::function<double(double)> u_of_x = [&](double xx) {
                return xx >= 0 ? h_dep(t_of_x(xx)) : h_ero(t_of_x(xx));
            };
            const auto idx = argsort(x);
            std::vector<double> xs(n), vs(n);
            for (std::size_t k = 0; k < n; ++k) xs[k] = x[idx[k]];
            if (closure_breaks) {
                // v(x) integrates C(u) from x = -1: undefined wherever u is upstream-undefined.
                status = STATUS_VELOCITY_UNDEFINED;
            } else {
                const int vs_status =
                    velocity_ode(*flow, u_of_x, xs.data(), vs.data(), n, options.rtol, &sol.nfev);
                for (std::size_t k = 0; k < n; ++k) sol.v[idx[k]] = vs[k];
                status = combine_status(status, vs_status);
            }
        }
        for (std::size_t k = 0; k < n; ++k) sol.R[k] = layer_content(sol.v[k], x[k]);
    }

    sol.status = status;
    sol.message = status_message(status);
    return sol;
}

}  // namespace drumseg
