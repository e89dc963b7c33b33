#include "drumseg/velocity.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "drumseg/gsl_errors.hpp"
#include "drumseg/status.hpp"

namespace drumseg {

double Flow::C(double u) const {
    const double theta = theta_a * u + theta_b * (1.0 - u);
    const double mu = mu_a * u + mu_b * (1.0 - u);
    return g * (std::sin(theta) - mu * std::cos(theta));
}

void validate(const Flow& f) {
    auto bad = [](const std::string& what, double v) {
        throw std::invalid_argument(what + ", got " + std::to_string(v));
    };
    if (!(std::isfinite(f.g) && f.g > 0)) bad("g must be a finite number > 0 (g* = g/(omega^2 L))", f.g);
    for (double th : {f.theta_a, f.theta_b})
        if (!(std::isfinite(th) && th > 0 && th < M_PI / 2)) bad("theta_r must be in (0, pi/2) radians", th);
    for (double mu : {f.mu_a, f.mu_b})
        if (!(std::isfinite(mu) && mu >= 0)) bad("mu must be a finite number >= 0", mu);
    if (!(std::isfinite(f.lam) && f.lam >= 0)) bad("lam must be a finite number >= 0", f.lam);
    // C(u) must be positive at every composition, else the layer does not flow
    // (tan theta_r <= mu). tan is convex, so check a fine grid, not only the ends.
    for (int k = 0; k <= 200; ++k) {
        const double u = k / 200.0;
        if (!(f.C(u) > 0))
            throw std::invalid_argument(
                "flow: C = g (sin theta_r - mu cos theta_r) must be > 0, i.e. tan(theta_r) > mu, at every "
                "composition (the layer does not flow otherwise); got C = " + std::to_string(f.C(u)) +
                " at u_alpha = " + std::to_string(u));
    }
}

double velocity_closed_form(double C, double lam, double x) {
    const double one_plus_x = 1.0 + x;
    if (lam == 0.0) return std::sqrt(2.0 * C * one_plus_x);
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

// final5 with vR = (1-x^2)/2: d(v^2)/dx = 2 C(u(x)) - 2 lam v^2.
int v2_rhs(double x, const double y[], double dydx[], void* params) {
    auto& r = *static_cast<VelocityRhs*>(params);
    ++r.nfev;
    const double u = (*r.u_of_x)(x);
    if (!std::isfinite(u)) return GSL_EBADFUNC;
    dydx[0] = 2.0 * r.flow->C(u) - 2.0 * r.flow->lam * y[0];
    return GSL_SUCCESS;
}

int v2_jac(double, const double[], double* dfdy, double dfdt[], void* params) {
    auto& r = *static_cast<VelocityRhs*>(params);
    dfdy[0] = -2.0 * r.flow->lam;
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
    const double scale = flow.C(0.5) / std::fmax(1.0, flow.lam);  // size of v^2
    gsl_odeiv2_driver* d = gsl_odeiv2_driver_alloc_y_new(&sys, T, 1e-6, rtol * scale, rtol);
    if (!d) return STATUS_VELOCITY_FAILED;
    gsl_odeiv2_driver_set_nmax(d, 1000000);
    gsl_odeiv2_driver_set_hmin(d, 1e-15);
    double x = -1.0, y[1] = {0.0};
    int status = STATUS_OK;
    for (std::size_t k = 0; k < n; ++k) {
        if (x_sorted[k] > x) {
            const int s = gsl_odeiv2_driver_apply(d, &x, x_sorted[k], y);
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

}  // namespace drumseg
