#include "drumseg/velocity.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "drumseg/format.hpp"
#include "drumseg/gsl_errors.hpp"
#include "drumseg/hermite.hpp"
#include "drumseg/numerics.hpp"
#include "drumseg/paths.hpp"
#include "drumseg/status.hpp"

namespace drumseg {

double Flow::C(double u) const {
    const double theta = theta_a * u + theta_b * (1.0 - u);
    const double mu = mu_a * u + mu_b * (1.0 - u);
    return g * (std::sin(theta) - mu * std::cos(theta));
}

void validate(const Flow& f) {
    auto bad = [](const std::string& what, double v) {
        throw std::invalid_argument(what + ", got " + format_number(v));
    };
    if (!(std::isfinite(f.g) && f.g > 0)) bad("g must be a finite number > 0 (g* = g/(omega^2 L))", f.g);
    for (double th : {f.theta_a, f.theta_b})
        if (!(std::isfinite(th) && th > 0 && th < M_PI / 2)) bad("theta_r must be in (0, pi/2) radians", th);
    for (double mu : {f.mu_a, f.mu_b})
        if (!(std::isfinite(mu) && mu >= 0)) bad("mu must be a finite number >= 0", mu);
    if (!(std::isfinite(f.lam) && f.lam >= 0)) bad("lam must be a finite number >= 0", f.lam);
    // C(u) > 0 at every composition, else the layer does not flow (tan theta_r <= mu).
    // h(u) = tan(theta(u)) - mu(u) is convex (tan is convex on (0, pi/2), mu linear): its
    // minimum, found by golden section, decides.
    auto h = [&f](double u) { return std::tan(f.theta_a * u + f.theta_b * (1 - u)) - (f.mu_a * u + f.mu_b * (1 - u)); };
    double lo = 0.0, hi = 1.0;
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
        const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
        if (h(a) < h(b)) hi = b; else lo = a;
    }
    for (double u : {0.0, 1.0, 0.5 * (lo + hi)}) {
        if (!(h(u) > 0) || !(f.C(u) > 0))
            throw std::invalid_argument(
                "flow: C = g (sin theta_r - mu cos theta_r) must be > 0, i.e. tan(theta_r) > mu, at every "
                "composition (the layer does not flow otherwise); got C = " + format_number(f.C(u)) +
                " at u_alpha = " + format_number(u));
    }
}

double velocity_closed_form(double C, double lam, double x) {
    const double one_plus_x = 1.0 + x;
    const double z = 2.0 * lam * one_plus_x;
    // Series where z is tiny (also keeps a subnormal z from losing digits): 1 - z/2 + z^2/6.
    if (z < 1e-5) return std::sqrt(2.0 * C * one_plus_x * (1.0 - z / 2 + z * z / 6));
    // v^2 = -(C/lam) expm1(-2 lam (1+x)): exact as lam -> 0, C/lam as lam -> infinity.
    return std::sqrt(-C * std::expm1(-2.0 * lam * one_plus_x) / lam);
}

double layer_content(double v, double x) {
    return (1.0 - x) * (1.0 + x) / (2.0 * v);
}

namespace {

struct VelocityRhs {
    const Flow* flow;
    const std::function<double(double)>* u_of_x;
    std::size_t nfev = 0;
};

// final5 with vR = (1-x^2)/2: d(v^2)/dx = 2 C(u(x)) - 2 lam v^2, written in
// sigma = ln(1+x) (x = -1 + e^sigma): d(v^2)/dsigma = e^sigma (2 C - 2 lam v^2). Near the
// upper end v^2 ~ 2 C (1+x) and u(x) may approach its limit only like 1/ln(1+x)
// (percolation): smooth in sigma, singular in x.
int v2_rhs(double sigma, const double y[], double dyds[], void* params) {
    auto& r = *static_cast<VelocityRhs*>(params);
    ++r.nfev;
    const double e = std::exp(sigma);
    const double u = (*r.u_of_x)(-1.0 + e);
    if (!std::isfinite(u)) return GSL_EBADFUNC;
    dyds[0] = e * (2.0 * r.flow->C(u) - 2.0 * r.flow->lam * y[0]);
    return GSL_SUCCESS;
}

int v2_jac(double sigma, const double[], double* dfdy, double dfdt[], void* params) {
    auto& r = *static_cast<VelocityRhs*>(params);
    dfdy[0] = -2.0 * r.flow->lam * std::exp(sigma);
    dfdt[0] = 0.0;
    return GSL_SUCCESS;
}

}  // namespace

int velocity_ode(const Flow& flow, const std::function<double(double)>& u_of_x, const double* x_sorted,
                 double* v_out, std::size_t n, double rtol, std::size_t* nfev) {
    disable_gsl_abort();
    VelocityRhs r{&flow, &u_of_x, 0};
    gsl_odeiv2_system sys{v2_rhs, v2_jac, 1, &r};
    // Large lam makes the equation stiff (rate 2 lam): BDF with the exact Jacobian.
    const gsl_odeiv2_step_type* T = flow.lam > 50.0 ? gsl_odeiv2_step_msbdf : gsl_odeiv2_step_rk8pd;
    // Relative control: v^2 -> 0 at x = -1 and must keep its digits there.
    gsl_odeiv2_driver* d = gsl_odeiv2_driver_alloc_standard_new(&sys, T, 1e-2, 1e-300, rtol, 1.0, 1.0);
    if (!d) return STATUS_VELOCITY_FAILED;
    gsl_odeiv2_driver_set_nmax(d, 1000000);
    gsl_odeiv2_driver_set_hmin(d, 1e-12);
    // Start at 1+x = 1e-300 with v^2 = 2 C (1+x): what the first 1e-300 adds is far below
    // any v^2 at a representable x > -1.
    double sigma = std::log(1e-300);
    double y[1] = {2.0 * flow.C(u_of_x(-1.0 + 1e-300)) * 1e-300};
    int status = STATUS_OK;
    for (std::size_t k = 0; k < n; ++k) {
        const double target = std::log1p(x_sorted[k]);  // 1 + x is exact near x = -1
        if (target > sigma) {
            const int s = gsl_odeiv2_driver_apply(d, &sigma, target, y);
            if (s != GSL_SUCCESS) {
                status = STATUS_VELOCITY_FAILED;
                for (; k < n; ++k) v_out[k] = NAN;
                break;
            }
        }
        v_out[k] = std::sqrt(std::fmax(0.0, y[0]));
    }
    gsl_odeiv2_driver_free(d);
    if (nfev) *nfev += r.nfev;
    return status;
}

int composition_dependent_velocity(const Flow& flow, SpeciesPath& path, const Closure& closure, double u0,
                                   const Fill& fill, double Phi, bool symmetric, const std::vector<double>& x,
                                   double rtol, std::vector<double>& v, std::size_t* nfev) {
    // u(x) between solver points: Hermite in t on each half, exact slopes.
    const int N = 2000;
    std::vector<double> tg(N + 1);
    for (int k = 0; k <= N; ++k) tg[k] = T_WALL * k / N;
    bool closure_breaks = false;
    auto build = [&](int side) {
        std::vector<double> ug, dg(N + 1);
        const HalfResult r = path.half_at(closure, u0, side, tg, ug, fill, Phi, NO_INTEGRALS);
        if (nfev) *nfev += r.nfev;
        closure_breaks = closure_breaks || r.status == STATUS_CLOSURE_BREAKS;
        for (int k = 0; k <= N; ++k) dg[k] = path.slope(closure, tg[k], ug[k], side);
        return Hermite(tg, ug, dg);
    };
    const Hermite h_dep = build(+1);
    const Hermite h_ero = symmetric ? h_dep : build(-1);
    // v(x) integrates C(u) from x = -1: undefined wherever u is upstream-undefined.
    if (closure_breaks) return STATUS_VELOCITY_UNDEFINED;
    const std::function<double(double)> u_of_x = [&](double xx) {
        return xx >= 0 ? h_dep(t_of_x(xx)) : h_ero(t_of_x(xx));
    };
    const std::size_t n = x.size();
    const auto idx = argsort(x);
    std::vector<double> xs(n), vs(n);
    for (std::size_t k = 0; k < n; ++k) xs[k] = x[idx[k]];
    const int status = velocity_ode(flow, u_of_x, xs.data(), vs.data(), n, rtol, nfev);
    for (std::size_t k = 0; k < n; ++k) v[idx[k]] = vs[k];
    return status;
}

}  // namespace drumseg
