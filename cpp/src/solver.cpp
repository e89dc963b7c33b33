#include "drumseg/solver.hpp"

#include <gsl/gsl_errno.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "drumseg/format.hpp"
#include "drumseg/fill.hpp"
#include "drumseg/gsl_errors.hpp"
#include "drumseg/label_exchange.hpp"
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

Method resolved_method(const Mixture& mixture, double Phi, double fill, double rtol) {
    validate_Phi(Phi);
    make_fill(fill);
    validate_rtol(rtol);
    const Closure closure(mixture);
    const Method method = choose_method(closure, Phi, rtol);
    if (!exchanges_labels(mixture, closure, Phi, method == Method::closed_form)) return method;
    return choose_method(Closure(labels_exchanged(mixture)), 1.0 - Phi, rtol);  // as solve_exchanged's solve
}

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
    const Mixture swapped = labels_exchanged(m);
    const Flow flow_swapped = flow ? labels_exchanged(*flow) : Flow{};
    // This solver's own workspaces (1 - Phi < 1/2: no second exchange).
    Solution s = this->solve(swapped, 1.0 - Phi, fill, flow ? &flow_swapped : nullptr, x, wants);
    map_back_exchanged(s, m);
    return s;
}

namespace {

// The parts of one point's solve, each of one concern, in the order solve() runs them.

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

// A failure's metrics: none.
void no_metrics(Metrics& m) {
    m.u0 = m.index = m.lacey = m.phi_core = m.phi_wall = m.asymmetry = m.loading_residual = NAN;
}

// One point as the parts see it.
struct Point {
    const Closure& closure;
    const Fill& fill;
    double Phi;
    SpeciesPath& path;
    bool symmetric;  // equal amplification: an autonomous pred7, x < 0 served from x > 0
};

void validate_x(const std::vector<double>& x) {
    for (double xi : x)
        if (!(std::isfinite(xi) && xi > -1.0 && xi < 1.0))
            throw std::invalid_argument("x must lie in (-1, 1) (position along the free surface), got " +
                                        format_number(xi));
}

// The method asked for, or the one "auto" resolves to at this point.
Method method_at(const SolveOptions& options, const Closure& closure, double Phi) {
    const Method method =
        options.method == Method::automatic ? choose_method(closure, Phi, options.rtol) : options.method;
    if (method == Method::closed_form && !closure.surface_closed_form())
        throw std::invalid_argument(
            "method 'closed-form' needs the surface scene (equal amplification and p = 0); use 'auto' or an "
            "ODE stepper");
    return method;
}

// u0 from the loading condition (load, MODEL.md section 4).
struct LoadingRoot {
    double u0 = 0.0;
    int status = STATUS_OK;
    std::size_t nfev = 0;
    // The ODE path carries M1 and M2 together: the shooting's last half (at the root) is the
    // deposition half itself when no profile point and no wall value is asked for.
    bool have_dep = false;
    HalfResult dep{};
};

LoadingRoot solve_loading(const Point& pt, double rtol, double atol, bool closed_form) {
    LoadingRoot root;
    // u0: exact at half fill in every scene (MODEL.md section 4), else shooting.
    root.u0 = pt.Phi;
    if (pt.fill.half()) return root;
    Shooting sh{&pt.path, &pt.closure, &pt.fill, pt.Phi};
    root.status = shoot_u0(sh, rtol, &root.u0);
    root.nfev += sh.nfev;
    // u0 is as accurate as the loading excess f(u0) over its slope: where the loading
    // hardly depends on u0 (a nearly fully segregated bed) the same integration error moves
    // u0 by more than rtol of the trace. Shoot again with the ODE tolerance tightened by
    // that slope, or say that rtol cannot be reached (STATUS_TOLERANCE).
    const double sigma = root.status == STATUS_OK ? loading_sensitivity(sh, pt.Phi) : 1.0;
    if (sigma < 0.5) {
        const double rtol_ode = rtol * sigma / 2;
        if (rtol_ode < MIN_ODE_RTOL) {
            root.status = STATUS_TOLERANCE;
        } else {
            pt.path.set_tolerances(rtol_ode, rtol_ode * std::fmin(pt.Phi, 1.0 - pt.Phi));
            sh = Shooting{&pt.path, &pt.closure, &pt.fill, pt.Phi};
            root.status = shoot_u0(sh, rtol_ode, &root.u0);
            root.nfev += sh.nfev;
            pt.path.set_tolerances(rtol, atol);
        }
    }
    root.have_dep =
        !closed_form && root.status == STATUS_OK && sigmoid(sh.y_last[0]) == root.u0 && sigma >= 0.5;
    if (root.have_dep) root.dep = sh.r_last;
    return root;
}

// No loading-consistent profile: nothing to show but the reason.
Solution no_profile(Solution sol, const std::vector<double>& x, bool with_flow, int status) {
    blank_profile(sol, x);
    if (with_flow) sol.v.assign(x.size(), NAN), sol.R.assign(x.size(), NAN);
    no_metrics(sol.metrics);
    sol.status = status;
    sol.message = status_message(status);
    return sol;
}

// Grid in t shared by both halves for the asymmetry metric: geometric from
// t = 1e-8 (|x| = 1e-4) to the wall, so that a validity band as narrow as a few
// hundredths around x = 0 still holds many points.
std::vector<double> asymmetry_grid() {
    std::vector<double> t;
    const int n = 96;
    for (int k = 0; k < n; ++k) t.push_back(1e-8 * std::pow(36.0 / 1e-8, k / (n - 1.0)));
    return t;
}

// Where the requested x go: t on the deposition half (x >= 0; every x when symmetric, since
// x < 0 is served from x > 0) and on the erosion half, each followed by the asymmetry grid.
struct HalfTargets {
    std::vector<double> t_dep, t_ero;          // the x's t, then t_asym
    std::vector<std::size_t> at_dep, at_ero;   // the x's index of each of the first n_dep, n_ero
    std::size_t n_dep = 0, n_ero = 0;
    std::vector<double> t_asym;                // empty unless the asymmetry metric is asked for
};

HalfTargets half_targets(const std::vector<double>& x, bool symmetric, bool asymmetric_metric) {
    HalfTargets h;
    for (std::size_t k = 0; k < x.size(); ++k) {
        const bool dep = x[k] >= 0 || symmetric;
        (dep ? h.t_dep : h.t_ero).push_back(t_of_x(x[k]));
        (dep ? h.at_dep : h.at_ero).push_back(k);
    }
    if (asymmetric_metric) h.t_asym = asymmetry_grid();
    h.n_dep = h.t_dep.size();
    h.n_ero = h.t_ero.size();
    h.t_dep.insert(h.t_dep.end(), h.t_asym.begin(), h.t_asym.end());
    h.t_ero.insert(h.t_ero.end(), h.t_asym.begin(), h.t_asym.end());
    return h;
}

bool all_finite(const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// pred7 on each half from u(0) = u0: the metrics' pass over the deposition half and the
// profile at the targets.
struct Halves {
    HalfResult dep;                  // the deposition half with both bed integrals
    std::vector<double> u_dep, u_ero;  // u at HalfTargets' t_dep, t_ero
    int status = STATUS_OK;
    std::size_t nfev = 0;
};

Halves integrate_halves(const Point& pt, const LoadingRoot& root, const HalfTargets& h, bool closed_form) {
    Halves out;
    // The metrics' pass over the deposition half is the same whatever is asked for: both bed
    // integrals (the loading guard needs M1), on to the wall in non-autonomous scenes (a model
    // limit there leaves no bed), and no stops at profile points (they would change the steps):
    // so a point's status and metrics do not depend on the outputs or the x asked for.
    const bool to_wall = !pt.symmetric;
    const bool reuse = root.have_dep && !to_wall;
    out.dep = reuse ? root.dep
                    : pt.path.half(pt.closure, root.u0, +1, nullptr, nullptr, 0, pt.fill, pt.Phi, BOTH_INTEGRALS,
                                   to_wall);
    if (!reuse) out.nfev += out.dep.nfev;  // (a reused half is counted in the shooting's work)
    // A model limit before the wall on the deposition half: the profile up to there, no metrics.
    out.status = combine_status(out.status, out.dep.status > 0 ? STATUS_BED_UNDEFINED : out.dep.status);
    // The profile (and the asymmetry grid) on the deposition half: a second pass, when asked for.
    if (!h.t_dep.empty()) {
        // (with the integrals too: their error control keeps u's steps as fine as the metrics')
        const unsigned integrals = closed_form ? NO_INTEGRALS : BOTH_INTEGRALS;
        const HalfResult r = pt.path.half_at(pt.closure, root.u0, +1, h.t_dep, out.u_dep, pt.fill, pt.Phi, integrals);
        out.nfev += r.nfev;
        out.status = combine_status(out.status, r.status > 0 ? STATUS_BED_UNDEFINED : r.status);
        if (r.status == STATUS_OK && !all_finite(out.u_dep)) out.status = combine_status(out.status, STATUS_NOT_FINITE);
    }
    if (!pt.symmetric && !h.t_ero.empty()) {
        const HalfResult ero =
            pt.path.half_at(pt.closure, root.u0, -1, h.t_ero, out.u_ero, pt.fill, pt.Phi, NO_INTEGRALS);
        out.nfev += ero.nfev;
        out.status = combine_status(out.status, ero.status);
        if (ero.status == STATUS_OK && !all_finite(out.u_ero))
            out.status = combine_status(out.status, STATUS_NOT_FINITE);
    }
    return out;
}

// The profile at the requested x from u there: phi, F, psi and valid of the closure (e16, final3, final4).
void fill_profile(Solution& sol, const Closure& closure, const std::vector<double>& x, const HalfTargets& h,
                  const Halves& halves) {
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
    for (std::size_t j = 0; j < h.n_dep; ++j) fill_point(h.at_dep[j], halves.u_dep[j]);
    for (std::size_t j = 0; j < h.n_ero; ++j) fill_point(h.at_ero[j], halves.u_ero[j]);
}

// max |phi(x) - phi(-x)| over the valid band, on the asymmetry grid (MODEL.md section 7).
double asymmetry(const Closure& closure, const HalfTargets& h, const Halves& halves) {
    double worst = 0.0;
    for (std::size_t j = 0; j < h.t_asym.size(); ++j) {
        const double up = halves.u_dep[h.n_dep + j], um = halves.u_ero[h.n_ero + j];
        if (!std::isfinite(up) || !std::isfinite(um)) continue;
        const double q = q_of_t(h.t_asym[j], +1);
        const ClosurePoint cp = closure.at(up, q), cm = closure.at(um, -q);
        if (!cp.exists || !cm.exists) continue;
        if (!(cp.valid && cm.valid)) continue;
        worst = std::fmax(worst, std::fabs(cp.phi - cm.phi));
    }
    return worst;
}

// The metrics (MODEL.md section 7) and the checks a success must pass: the loading identity
// (load, a conservation check) and finite, in-range values. Returns the checks' status.
int bed_metrics(const Point& pt, double u0, const HalfTargets& h, const Halves& halves, bool asymmetric_metric,
                double rtol, Metrics& m) {
    m.u0 = u0;
    m.phi_core = pt.closure.at(u0, 0.0).phi;
    // Autonomous scenes: the direction of u(t) never changes, u0 decides the limit.
    m.phi_wall = pt.closure.at(pt.closure.wall_limit(pt.symmetric ? u0 : halves.dep.u_end), HUGE_VAL).phi;
    m.index = index_of_variance(bed_variance(halves.dep.M2, pt.fill), pt.Phi);
    m.loading_residual = loading_residual(halves.dep.M1, halves.dep.M1c, pt.Phi, pt.fill);
    int status = check_loading(m.loading_residual, pt.Phi, rtol);
    if (asymmetric_metric) m.asymmetry = asymmetry(pt.closure, h, halves);
    return combine_status(status, check_metrics(m, rtol));
}

// v (final5; pred4 where C does not depend on u) and R = (1 - x^2) / (2 v) (pred2) at x.
// Returns the status of the point with the velocity's.
int add_velocity(const Flow& flow, const Point& pt, double u0, const std::vector<double>& x, double rtol,
                 int status, Solution& sol) {
    const std::size_t n = x.size();
    sol.v.assign(n, NAN);
    sol.R.assign(n, NAN);
    if (!flow.composition_dependent()) {
        const double C = flow.C(0.5);
        for (std::size_t k = 0; k < n; ++k) sol.v[k] = velocity_closed_form(C, flow.lam, x[k]);
    } else {
        const int v_status = composition_dependent_velocity(flow, pt.path, pt.closure, u0, pt.fill, pt.Phi,
                                                            pt.symmetric, x, rtol, sol.v, &sol.nfev);
        // Combined: a failure of the profile or the metrics stays a failure (until 2026-12-16 an
        // undefined velocity replaced it, so a step-limit failure came back as the success 2
        // with NaN metrics).
        status = combine_status(status, v_status);
    }
    for (std::size_t k = 0; k < n; ++k) sol.R[k] = layer_content(sol.v[k], x[k]);
    return status;
}

}  // namespace

Solution PointSolver::solve(const Mixture& mixture, double Phi, double fill_fraction, const Flow* flow,
                            const std::vector<double>& x, const Wants& wants) {
    // Input validation, in this order (the first bad parameter is named).
    validate_Phi(Phi);
    const Closure closure(mixture);
    const Fill fill = make_fill(fill_fraction);
    if (flow) validate(*flow);
    validate_x(x);
    const Method method = method_at(opts_, closure, Phi);
    const bool closed_form = method == Method::closed_form;
    if (exchanges_labels(mixture, closure, Phi, closed_form))
        return solve_exchanged(mixture, Phi, fill_fraction, flow, x, wants);

    const double atol = opts_.atol > 0 ? opts_.atol : opts_.rtol * std::fmin(Phi, 1.0 - Phi);
    const Point pt{closure, fill, Phi, path_for(method, atol), closure.equal_amplification()};
    Solution sol;
    sol.method = method_name(method);

    const LoadingRoot root = solve_loading(pt, opts_.rtol, atol, closed_form);
    sol.nfev += root.nfev;
    if (root.status != STATUS_OK) return no_profile(std::move(sol), x, flow != nullptr, root.status);

    const bool asymmetric_metric = wants.asymmetry && !pt.symmetric;
    const HalfTargets targets = half_targets(x, pt.symmetric, asymmetric_metric);
    const Halves halves = integrate_halves(pt, root, targets, closed_form);
    sol.nfev += halves.nfev;
    int status = halves.status;
    fill_profile(sol, closure, x, targets, halves);

    Metrics& m = sol.metrics;
    status = combine_status(status, bed_metrics(pt, root.u0, targets, halves, asymmetric_metric, opts_.rtol, m));
    if (!status_success(status)) no_metrics(m);

    // Velocity and active-layer content, only when a Flow is given.
    if (flow) status = add_velocity(*flow, pt, root.u0, x, opts_.rtol, status, sol);

    sol.status = status;
    sol.message = status_message(status);
    return sol;
}

}  // namespace drumseg
