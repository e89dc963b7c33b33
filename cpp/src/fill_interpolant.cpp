#include "drumseg/fill_interpolant.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <atomic>
#include <cfloat>
#include <stdexcept>

#include "drumseg/chebyshev.hpp"
#include "drumseg/gsl_errors.hpp"
#include "drumseg/label_exchange.hpp"
#include "drumseg/numerics.hpp"
#include "drumseg/phi_interpolant.hpp"
#include "drumseg/species.hpp"
#include "drumseg/status.hpp"

namespace drumseg {

namespace {

std::atomic<std::size_t> total_evaluations{0};

// The nodes' own tolerance: their error stays well below the interpolant's budget, and their
// noise sets the floor of the coefficient tail.
constexpr double NODE_RTOL_FACTOR = 1.0 / 8;
// The nodes' error on g = logit Phi - y, in node rtol: measured up to 0.35 (served u0 against
// the per-point path at rtol 1e-12, nodes at rtol/32 ... rtol, every scene, fill 0.05 - 0.95,
// rtol 1e-6 - 1e-10); counted as 2.
constexpr double NODE_ERROR_G = 2.0;
// Per step the integrals may err by A_Y rtol of their value besides rtol of the step's
// increment (a_y of GSL's control): ~50 steps keep 0.5 rtol overall, and the steps may grow in
// the e^{-t} tail (15 % fewer right-hand sides).
constexpr double A_Y = 1e-2;
// The first step, in sigma.
constexpr double H_START = 0.05;
// A served point's u0 is promised to this many rtol in logit(u0) (the per-point guarantee is
// 1000 rtol of min(Phi, 1-Phi): tests/python/test_honesty_core.py).
constexpr double Y_BUDGET = 2.0;
// Below this rtol the nodes would need tolerances near rounding: points go per point.
constexpr double RTOL_MIN = 1e-11;


// What one deposition half from u0 gives (the components of NodeRhs).
struct NodeIntegrals {
    bool ok = false;
    double M1 = NAN, M1c = NAN, S1 = NAN, S2 = NAN;
    std::size_t nfev = 0;
};

struct NodeRhs {
    const Closure* closure = nullptr;
    const Fill* fill = nullptr;
    double u0 = 0.5;
    bool symmetric = true;
    std::size_t nfev = 0;
    bool failed = false;  // the closure lost its root, or the profile would leave [0, 1]
};

// pred7 on the deposition half in sigma = sqrt(t), du/dsigma = 2 sigma (u - phi(u, x)), with the
// bed integrals dM1 = phi w, dM1c = (1 - phi) w, dS1 = (phi - u0) w, dS2 = (phi - u0)^2 w,
// w = 2 sigma W(x) e^{-t}/2 (the right-hand side of species.cpp, continued linearly beyond
// [0, 1] in the same way). In t the weight W(x) = atan2(x, cot beta) and q = 2x/(1-x^2) go like
// sqrt(t) at the centre (x = sqrt(1 - e^{-t})), which costs the steppers ~half their steps
// there; in sigma both are analytic.
int node_rhs(double sigma, const double y[], double dydt[], void* params) {
    NodeRhs& r = *static_cast<NodeRhs*>(params);
    ++r.nfev;
    const double t = sigma * sigma, dt = 2.0 * sigma;
    // The shell's transcendentals once: e^{-t}, x = sqrt(1 - e^{-t}) (expm1 only where 1 - e^{-t}
    // would lose digits), q = 2x e^t.
    const double E = std::exp(-t);
    const double x = std::sqrt(t < M_LN2 ? -std::expm1(-t) : 1.0 - E);
    const double u = y[0];
    const double q = r.symmetric ? 0.0 : t > 700.0 ? HUGE_VAL : 2.0 * x / E;
    const double u_in = std::fmin(1.0, std::fmax(0.0, u));
    const ClosurePoint c = r.closure->at(u_in, q, false, u != u_in);
    if (!c.exists || (u_in == 1.0 && 1.0 - c.phi > 1e-12) || (u_in == 0.0 && c.phi > 1e-12)) {
        r.failed = true;  // (species.cpp: STATUS_CLOSURE_BREAKS, STATUS_PROFILE_LEAVES)
        return GSL_EBADFUNC;
    }
    dydt[0] = dt * (u - c.phi - (u - u_in) * (std::isfinite(c.dphi_du) ? c.dphi_du : 0.0));
    const double w = dt * r.fill->weight(x) * 0.5 * E;
    const double d = c.phi - r.u0;
    dydt[1] = c.phi * w;
    dydt[2] = (1.0 - c.phi) * w;
    dydt[3] = d * w;
    dydt[4] = d * d * w;
    return GSL_SUCCESS;
}

// One GSL rk8pd driver for the nodes of one interpolant: error per step <= atol scale_i +
// rtol (a_y |y_i| + |h y_i'|), relative to what the step adds (as species.cpp), with floors
// on the integrals scaled by the bed variance's size (M2 ~ index^2) so that a nearly mixed
// bed keeps the index's digits.
class NodeIntegrator {
public:
    NodeIntegrator(const Closure& closure, const Fill& fill, double rtol, std::size_t nmax, double variance_floor)
        : rtol_(rtol) {
        disable_gsl_abort();
        rhs_.closure = &closure;
        rhs_.fill = &fill;
        rhs_.symmetric = closure.equal_amplification();
        const double f = std::fmin(1.0, variance_floor);
        const double scale_abs[5] = {1.0, 1e-4, 1e-4, 1e-4 * std::sqrt(f), 1e-4 * f};
        const double a_y = std::fmax(A_Y, 4.0 * DBL_EPSILON / rtol);  // (and the rounding of u near 1: species.cpp)
        driver_ = gsl_odeiv2_driver_alloc_scaled_new(&sys_, gsl_odeiv2_step_rk8pd, H_START, rtol * 1e-3, rtol, a_y,
                                                     1.0, scale_abs);
        if (!driver_) throw std::runtime_error("GSL could not allocate the ODE driver");
        gsl_odeiv2_driver_set_nmax(driver_, nmax);
        gsl_odeiv2_driver_set_hmin(driver_, 1e-14);
    }
    ~NodeIntegrator() { gsl_odeiv2_driver_free(driver_); }
    NodeIntegrator(const NodeIntegrator&) = delete;
    NodeIntegrator& operator=(const NodeIntegrator&) = delete;

    NodeIntegrals run(double u0) {
        const double m = std::fmin(u0, 1.0 - u0);
        const double atol = rtol_ * m;  // as the per-point path's rtol min(Phi, 1-Phi)
        gsl_odeiv2_control_init(driver_->c, atol, rtol_, std::fmax(A_Y, 4.0 * DBL_EPSILON / rtol_), 1.0);
        gsl_odeiv2_driver_reset(driver_);
        gsl_odeiv2_driver_reset_hstart(driver_, H_START);
        rhs_.u0 = u0;
        rhs_.nfev = 0;
        rhs_.failed = false;
        // The integrands are <= pi e^{-t}/4: past t_int they add < 1e-5 rtol of a trace 100x
        // rarer than u0's minority. Non-autonomous scenes go on to the wall, as the per-point
        // path does (a model limit there fails its point).
        const double t_int = std::fmin(t_bed_end(m) + std::log(100.0), std::log(1e3 / (rtol_ * 1e-2 * m)));
        const double t_end = rhs_.symmetric ? t_int : std::fmax(t_int, T_WALL);
        double y[5] = {u0, 0.0, 0.0, 0.0, 0.0};
        double sigma = 0.0;
        int s = gsl_odeiv2_driver_apply(driver_, &sigma, std::sqrt(t_end), y);
        NodeIntegrals out;
        out.nfev = rhs_.nfev;
        if (s != GSL_SUCCESS || rhs_.failed) return out;
        out.ok = true;
        out.M1 = y[1];
        out.M1c = y[2];
        out.S1 = y[3];
        out.S2 = y[4];
        return out;
    }

private:
    double rtol_;
    NodeRhs rhs_;
    gsl_odeiv2_system sys_{node_rhs, nullptr, 5, &rhs_};
    gsl_odeiv2_driver* driver_ = nullptr;
};

// The functions sampled at a node: logit Phi, and r = ln(M2 / (Phi (1-Phi))^2).
struct NodeValues {
    bool ok = false;
    double F = NAN, r = NAN, index2 = NAN;
};

NodeValues node_values(const NodeIntegrals& n, const Fill& fill) {
    NodeValues v;
    if (!n.ok || !(n.M1 > 0.0 && n.M1c > 0.0)) return v;
    const double W = n.M1 + n.M1c;
    const double M2 = n.S2 - n.S1 * n.S1 / W;  // the variance about Phi = u0 + S1 / W
    if (!(M2 > 0.0) || !std::isfinite(M2)) return v;  // (identical species: no segregation to interpolate)
    v.F = std::log(n.M1) - std::log(n.M1c);
    const double Phi = sigmoid(v.F), Phi_c = sigmoid(-v.F);
    v.r = std::log(M2) - 2.0 * (std::log(Phi) + std::log(Phi_c));
    v.index2 = bed_variance(M2, fill) / (Phi * Phi_c);
    v.ok = std::isfinite(v.F) && std::isfinite(v.r);
    return v;
}

}  // namespace

std::size_t fill_interpolant_evaluations() { return total_evaluations.load(); }

bool fill_interpolant_applies(const Closure& closure) {
    return closure.equal_amplification() || phi_interpolant_applies(closure);
}

FillInterpolant::FillInterpolant(const Mixture& m, double fill, double rtol, bool lower, std::size_t nmax)
    : m_(m), fill_(make_fill(fill)), rtol_(rtol), lower_(lower), closure_(m) {
    const double node_rtol = rtol * NODE_RTOL_FACTOR;
    node_error_g_ = NODE_ERROR_G * node_rtol;
    auto finish = [&] { total_evaluations += nfev_; };
    // A probe at u0 = 1/2: where Phi = 1/2 lies in logit(u0) (so that the nodes cover the
    // wanted span of logit Phi), and the size of the bed variance (the integrals' floors).
    double g0 = 0.0, index2 = 1.0;
    {
        NodeIntegrator probe(closure_, fill_, node_rtol, nmax, 1.0);
        const NodeIntegrals n = probe.run(0.5);
        nfev_ += n.nfev;
        const NodeValues v = node_values(n, fill_);
        if (!v.ok) { finish(); return; }
        g0 = v.F;  // (y = 0)
        index2 = v.index2;
    }
    // logit Phi ~ y + g0: the nodes span logit Phi from -L to 1 (lower) or from -1 to L.
    a_ = (lower ? -L : -1.0) - g0;
    b_ = (lower ? 1.0 : L) - g0;
    NodeIntegrator node(closure_, fill_, node_rtol, nmax, 10.0 * index2);
    const double mid = 0.5 * (a_ + b_), half = 0.5 * (b_ - a_);
    std::vector<double> F_fine(N_MAX + 1, NAN), r_fine(N_MAX + 1, NAN);
    const double tol_g = 0.25 * rtol, tol_r = 0.5 * rtol;
    for (int n = N_FIRST; n <= N_MAX; n *= 2) {
        const int stride = N_MAX / n;
        std::vector<double> g(n + 1), r(n + 1), F(n + 1);
        for (int j = 0; j <= n; ++j) {
            const double y = mid + half * std::cos(M_PI * j / n);
            if (std::isnan(F_fine[j * stride])) {
                const NodeIntegrals ni = node.run(sigmoid(y));
                nfev_ += ni.nfev;
                const NodeValues v = node_values(ni, fill_);
                if (!v.ok) { finish(); return; }  // a node the interpolant cannot use: no interpolant
                F_fine[j * stride] = v.F;
                r_fine[j * stride] = v.r;
            }
            F[j] = F_fine[j * stride];
            g[j] = F[j] - y;
            r[j] = r_fine[j * stride];
        }
        // The loading increases with u0 (the shooting's premise): F must rise along the nodes.
        for (int j = 1; j <= n; ++j)
            if (!(F[j] < F[j - 1])) { finish(); return; }
        std::vector<double> cg = lobatto_coefficients(g), cr = lobatto_coefficients(r);
        const ChebyshevTail tg = chebyshev_tail(cg, tol_g), tr = chebyshev_tail(cr, tol_r);
        tail_g_ = tg.estimate;
        tail_r_ = tr.estimate;
        if (tg.accepted && tr.accepted) {
            g_ = std::move(cg);
            r_ = std::move(cr);
            dg_ = chebyshev_derivative(g_);
            F_nodes_ = std::move(F);
            usable_ = true;
            break;
        }
    }
    finish();
}

bool FillInterpolant::matches(const Mixture& m, double fill, double rtol, bool lower) const {
    return m_ == m && fill_.f == fill && rtol_ == rtol && lower_ == lower;
}

double FillInterpolant::F(double y) const {
    const double s = (2.0 * y - (a_ + b_)) / (b_ - a_);
    return y + clenshaw(g_, s);
}

double FillInterpolant::dF(double y) const {
    const double s = (2.0 * y - (a_ + b_)) / (b_ - a_);
    return 1.0 + clenshaw(dg_, s) * 2.0 / (b_ - a_);
}

bool FillInterpolant::metrics(double Phi, Metrics* out) const {
    if (!usable_) return false;
    if (lower_ ? !(Phi <= 0.5) : !(Phi > 0.5)) return false;
    const double T = logit(Phi);
    // The bracket among the nodes (F_nodes_ falls with j: y_j falls), then Newton safeguarded
    // by bisection on the series.
    const int n = static_cast<int>(F_nodes_.size()) - 1;
    if (!(T >= F_nodes_[n] && T <= F_nodes_[0])) return false;  // outside the nodes' span
    int lo_j = n, hi_j = 0;  // F_nodes_[lo_j] <= T <= F_nodes_[hi_j]
    while (lo_j - hi_j > 1) {
        const int j = (lo_j + hi_j) / 2;
        (F_nodes_[j] <= T ? lo_j : hi_j) = j;
    }
    const double mid = 0.5 * (a_ + b_), half = 0.5 * (b_ - a_);
    double y_lo = mid + half * std::cos(M_PI * lo_j / n), y_hi = mid + half * std::cos(M_PI * hi_j / n);
    double f_lo = F(y_lo) - T, f_hi = F(y_hi) - T;
    if (f_lo > 0.0 || f_hi < 0.0) {
        // The series differs from the node values by rounding: widen to the neighbours.
        if (lo_j < n) ++lo_j;
        if (hi_j > 0) --hi_j;
        y_lo = mid + half * std::cos(M_PI * lo_j / n), y_hi = mid + half * std::cos(M_PI * hi_j / n);
        f_lo = F(y_lo) - T, f_hi = F(y_hi) - T;
        if (f_lo > 0.0 || f_hi < 0.0) return false;
    }
    double y = y_lo + (y_hi - y_lo) * (-f_lo) / (f_hi - f_lo);
    bool converged = false;
    for (int it = 0; it < 60; ++it) {
        const double f = F(y) - T;
        if (f == 0.0) { converged = true; break; }
        (f < 0.0 ? y_lo : y_hi) = y;
        double next = y - f / dF(y);
        if (!(next > y_lo && next < y_hi)) next = 0.5 * (y_lo + y_hi);
        // Done when the step is below 1e-3 rtol in logit(u0) (Newton's next error is then its
        // square), or the bracket at rounding.
        if (std::fabs(next - y) <= 1e-3 * rtol_ || y_hi - y_lo <= 1e-15 * (1.0 + std::fabs(y))) {
            y = next;
            converged = true;
            break;
        }
        y = next;
    }
    if (!converged) return false;
    // The error of y from g's error over the loading's slope (where the loading hardly depends
    // on u0 the same error moves u0 further: the per-point path's loading_sensitivity).
    const double slope = dF(y);
    if (!(slope > 0.0) || !((tail_g_ + node_error_g_) / slope <= Y_BUDGET * rtol_)) return false;
    const double s = (2.0 * y - (a_ + b_)) / (b_ - a_);
    const double M2 = std::exp(clenshaw(r_, s)) * (Phi * (1.0 - Phi)) * (Phi * (1.0 - Phi));
    // As PointSolver::solve's metrics from u0 and M2 (MODEL.md section 7).
    out->u0 = sigmoid(y);
    out->phi_core = closure_.at(out->u0, 0.0).phi;
    out->phi_wall = closure_.at(closure_.wall_limit(out->u0), HUGE_VAL).phi;
    out->index = index_of_variance(bed_variance(M2, fill_), Phi);
    out->asymmetry = 0.0;  // (checked finite by check_metrics; the caller asks for none)
    out->loading_residual = NAN;
    const bool ok = check_metrics(*out, rtol_) == STATUS_OK;
    out->asymmetry = NAN;
    return ok;
}

const FillInterpolant& FillInterpolants::get(const Mixture& m, double fill, double rtol, bool lower,
                                             std::size_t nmax) {
    for (auto& t : cache_)
        if (t->matches(m, fill, rtol, lower)) return *t;
    auto fresh = std::make_unique<FillInterpolant>(m, fill, rtol, lower, nmax);
    const FillInterpolant& made = *fresh;
    if (cache_.size() < CAPACITY) cache_.push_back(std::move(fresh));
    else cache_[next_++ % CAPACITY] = std::move(fresh);
    return made;
}

bool FillInterpolants::metrics(const Mixture& m, double Phi, double fill, const SolveOptions& options,
                               Metrics* out) {
    if (!(options.rtol >= RTOL_MIN) || options.atol > 0.0 || options.method != Method::automatic) return false;
    validate_Phi(Phi);
    if (make_fill(fill).half()) return false;  // (half fill: u0 = Phi, the Phi interpolant's case)
    const Closure closure(m);                   // validates
    if (!fill_interpolant_applies(closure)) return false;
    // As the per-point ODE path (the closed form of the surface scene does not exchange; this
    // interpolant is an ODE path, for which the exchange is exact).
    if (exchanges_labels(m, closure, Phi, false)) {
        // As PointSolver::solve_exchanged: beta's point at 1 - Phi, mapped back.
        Metrics e;
        if (!get(labels_exchanged(m), fill, options.rtol, true, options.nmax).metrics(1.0 - Phi, &e)) return false;
        out->u0 = 1.0 - e.u0;
        out->phi_core = 1.0 - e.phi_core;
        out->phi_wall = 1.0 - e.phi_wall;
        out->index = e.index;
        out->lacey = e.lacey;
        out->asymmetry = out->loading_residual = NAN;
        return true;
    }
    return get(m, fill, options.rtol, Phi <= 0.5, options.nmax).metrics(Phi, out);
}

}  // namespace drumseg
