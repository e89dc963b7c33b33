#include "drumseg/species.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "drumseg/gsl_errors.hpp"
#include "drumseg/numerics.hpp"
#include "drumseg/status.hpp"

namespace drumseg {

namespace {

// Parameters seen by the GSL callbacks for one half.
struct Rhs {
    const Closure* closure = nullptr;
    int side = 1;
    const Fill* fill = nullptr;  // carry M1, M2 when set
    double Phi = 0.5;
    std::size_t nfev = 0;
    bool broke = false;          // closure lost its root in [0, 1]
};

// pred7 in t: du/dt = u - phi(u, x(t)); dM1/dt = phi W e^{-t}/2; dM2/dt = (phi-Phi)^2 W e^{-t}/2.
int species_rhs(double t, const double y[], double dydt[], void* params) {
    Rhs& r = *static_cast<Rhs*>(params);
    ++r.nfev;
    const double u = y[0];
    const double q = r.closure->equal_amplification() ? 0.0 : q_of_t(t, r.side);
    const ClosurePoint c = r.closure->at(std::fmin(1.0, std::fmax(0.0, u)), q);
    if (!c.exists) {
        r.broke = true;
        return GSL_EBADFUNC;
    }
    dydt[0] = u - c.phi;
    if (r.fill) {
        const double w = r.fill->weight(abs_x_of_t(t)) * 0.5 * std::exp(-t);
        const double dphi = c.phi - r.Phi;
        dydt[1] = c.phi * w;
        dydt[2] = dphi * dphi * w;
    } else {
        dydt[1] = dydt[2] = 0.0;
    }
    return GSL_SUCCESS;
}

int species_jac(double t, const double y[], double* dfdy, double dfdt[], void* params) {
    Rhs& r = *static_cast<Rhs*>(params);
    const double u = y[0];
    const double q = r.closure->equal_amplification() ? 0.0 : q_of_t(t, r.side);
    const ClosurePoint c = r.closure->at(std::fmin(1.0, std::fmax(0.0, u)), q);
    if (!c.exists || !std::isfinite(c.dphi_du)) {
        r.broke = !c.exists;
        return GSL_EBADFUNC;
    }
    // Row-major 3x3: only u drives the system; M1, M2 are quadratures.
    for (int k = 0; k < 9; ++k) dfdy[k] = 0.0;
    dfdy[0] = 1.0 - c.dphi_du;
    if (r.fill) {
        const double w = r.fill->weight(abs_x_of_t(t)) * 0.5 * std::exp(-t);
        dfdy[3] = c.dphi_du * w;
        dfdy[6] = 2.0 * (c.phi - r.Phi) * c.dphi_du * w;
    }
    // The explicit t-dependence is not needed by msbdf/rk4imp for accuracy; GSL uses
    // dfdt only in bsimp (not offered), so zero is safe here.
    dfdt[0] = dfdt[1] = dfdt[2] = 0.0;
    return GSL_SUCCESS;
}

const gsl_odeiv2_step_type* step_type(Method m) {
    switch (m) {
        case Method::rk8pd: return gsl_odeiv2_step_rk8pd;
        case Method::rkck: return gsl_odeiv2_step_rkck;
        case Method::rkf45: return gsl_odeiv2_step_rkf45;
        case Method::rk4imp: return gsl_odeiv2_step_rk4imp;
        case Method::msbdf: return gsl_odeiv2_step_msbdf;
        default: throw std::invalid_argument("method must name an ODE stepper for the species ODE");
    }
}

}  // namespace

struct SpeciesIntegrator::Impl {
    Rhs rhs;
    gsl_odeiv2_system sys{species_rhs, species_jac, 3, &rhs};
    gsl_odeiv2_driver* driver = nullptr;
    ~Impl() {
        if (driver) gsl_odeiv2_driver_free(driver);
    }
};

SpeciesIntegrator::SpeciesIntegrator(const OdeOptions& opts) : opts_(opts), impl_(new Impl) {
    disable_gsl_abort();
    if (!(opts.rtol > 0) || !(opts.atol > 0)) throw std::invalid_argument("rtol and atol must be > 0");
    // The driver keeps a pointer to impl_->sys, whose params we update per point.
    // Error per step <= atol * scale_i + rtol * |h y_i'| (a_y = 0, a_dydt = 1): relative to
    // what the step adds, so the accumulating integrals M1, M2 keep relative accuracy rtol
    // overall (a control relative to |y_i| would allow rtol |M| per step); M2 ~ index^2 gets
    // a smaller floor so that a nearly mixed bed keeps its index digits.
    static const double scale_abs[3] = {1.0, 1.0, 1e-4};
    impl_->driver = gsl_odeiv2_driver_alloc_scaled_new(&impl_->sys, step_type(opts.stepper), 1e-3, opts.atol,
                                                       opts.rtol, 0.0, 1.0, scale_abs);
    if (!impl_->driver) throw std::runtime_error("GSL could not allocate the ODE driver");
    gsl_odeiv2_driver_set_nmax(impl_->driver, opts.nmax);
    gsl_odeiv2_driver_set_hmin(impl_->driver, opts.hmin);
}

SpeciesIntegrator::~SpeciesIntegrator() = default;

void SpeciesIntegrator::set_tolerances(double rtol, double atol) {
    if (!(rtol > 0) || !(atol > 0)) throw std::invalid_argument("rtol and atol must be > 0");
    if (rtol == opts_.rtol && atol == opts_.atol) return;
    opts_.rtol = rtol;
    opts_.atol = atol;
    gsl_odeiv2_control_init(impl_->driver->c, atol, rtol, 0.0, 1.0);  // as in the constructor
}

HalfResult SpeciesIntegrator::integrate(const Closure& closure, double u0, int side,
                                        const double* t_sorted, double* u_out, std::size_t n,
                                        const Fill* fill, double Phi) {
    Impl& im = *impl_;
    im.rhs = Rhs{&closure, side, fill, Phi, 0, false};
    gsl_odeiv2_driver_reset(im.driver);
    gsl_odeiv2_driver_reset_hstart(im.driver, 1e-3);
    double y[3] = {u0, 0.0, 0.0};
    double t = 0.0;
    HalfResult res;
    auto record_failure = [&](int gsl_status, std::size_t from) {
        if (im.rhs.broke) res.status = STATUS_CLOSURE_BREAKS;
        else if (gsl_status == GSL_EMAXITER) res.status = STATUS_NMAX;
        else if (gsl_status == GSL_ENOPROG) res.status = STATUS_HMIN;
        else res.status = STATUS_ODE_FAILED;
        for (std::size_t k = from; k < n; ++k) u_out[k] = std::numeric_limits<double>::quiet_NaN();
        res.t_stop = t;
    };
    std::size_t k = 0;
    for (; k < n; ++k) {
        const double target = t_sorted[k];
        if (target > t) {
            const int s = gsl_odeiv2_driver_apply(im.driver, &t, target, y);
            if (s != GSL_SUCCESS) {
                record_failure(s, k);
                res.u_end = y[0];
                res.nfev = im.rhs.nfev;
                return res;
            }
        }
        u_out[k] = std::fmin(1.0, std::fmax(0.0, y[0]));
    }
    if (t < T_WALL) {
        const int s = gsl_odeiv2_driver_apply(im.driver, &t, T_WALL, y);
        if (s != GSL_SUCCESS) record_failure(s, n);
    }
    if (res.status == STATUS_OK) res.t_stop = t;
    res.u_end = std::fmin(1.0, std::fmax(0.0, y[0]));
    res.M1 = y[1];
    res.M2 = y[2];
    res.nfev = im.rhs.nfev;
    return res;
}

}  // namespace drumseg
