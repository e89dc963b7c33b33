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
    bool leaves = false;         // the flow at u = 0 or 1 points out of [0, 1]
    bool sensitivity = false;    // carry d u/d u0 and the loading integral's d/d u0 (5 components)
    bool explicit_stepper = false;  // the shell's transcendentals shared (shell_at)
};

// The shell at t: e^{-t}, |x| = sqrt(1 - e^{-t}) and q = 2x/(1-x^2) = 2 |x| e^{t} (pred2).
// For the explicit steppers each transcendental is computed once per right-hand side: q = 2 |x| / e^{-t}
// and, once e^{-t} <= 1/2 (t >= ln 2), 1 - e^{-t} exact to rounding in place of expm1 (size scene:
// 19% fewer instructions per point). The implicit steppers keep numerics.hpp's abs_x_of_t and
// q_of_t to the bit: rk4imp's Newton iteration fails on such 1-ulp changes (size theta = -0.8,
// rtol 1e-10, tests/cpp/test_species.cpp half fill).
struct Shell {
    double e = 0.0;      // e^{-t}
    double abs_x = 0.0;  // |x|, when asked for (or q is)
    double q = 0.0;      // q on the half `side`, when asked for
};

// |x| and (need_q) q into sh, whose e^{-t} is set (shared) or not needed (the implicit steppers').
void shell_x(Shell& sh, double t, bool need_q, int side, bool shared) {
    if (!shared) {
        sh.abs_x = abs_x_of_t(t);
        if (need_q) sh.q = q_of_t(t, side);
        return;
    }
    sh.abs_x = std::sqrt(t >= M_LN2 ? 1.0 - sh.e : -std::expm1(-t));
    if (need_q) sh.q = t > 700.0 ? side * HUGE_VAL : side * 2.0 * sh.abs_x / sh.e;
}

// Area weight of the shell at t: dA/2 = W(x) e^{-t}/2 dt (fill.hpp); W = pi/2 at half fill,
// where x(t) is not needed.
double bed_weight(const Fill& fill, const Shell& sh) {
    const double W = fill.half() ? M_PI / 2 : fill.weight(sh.abs_x);
    return W * 0.5 * sh.e;
}

// min(1, max(0, u)) without libm calls (NaN -> 0, as fmin(1, fmax(0, NaN))).
double clamp_unit(double u) { return u > 0.0 ? (u < 1.0 ? u : 1.0) : 0.0; }

// The loading integral is carried for the minority species (alpha when Phi <= 1/2, else beta):
// its error control is then relative to the trace's own inventory, which area_circ/2 - M1 would
// lose to cancellation when Phi -> 1 (p < 0 and general mixtures are not label-exchanged).
bool beta_is_minority(double Phi) { return Phi > 0.5; }

// The shell's quantities at t that this right-hand side needs: x for q (non-autonomous
// closures) and for the bed weight away from half fill; e^{-t} for the weight.
Shell shell_at(const Rhs& r, double t) {
    const bool autonomous = r.closure->equal_amplification();
    const bool need_x = r.fill && !r.fill->half();
    Shell sh;
    if (r.fill || (!autonomous && r.explicit_stepper)) sh.e = std::exp(-t);
    if (need_x || !autonomous) shell_x(sh, t, !autonomous, r.side, r.explicit_stepper);
    return sh;
}

// pred7 in t: du/dt = u - phi(u, x(t)); dM/dt = phi_min W e^{-t}/2 with phi_min = phi (Phi <= 1/2)
// or 1 - phi; dM2/dt = (phi-Phi)^2 W e^{-t}/2.
int species_rhs(double t, const double y[], double dydt[], void* params) {
    Rhs& r = *static_cast<Rhs*>(params);
    ++r.nfev;
    const double u = y[0];
    const Shell sh = shell_at(r, t);
    const double q = r.closure->equal_amplification() ? 0.0 : sh.q;
    // Beyond [0, 1] (a stage of a step overshooting a fixed point at 0 or 1) the right-hand
    // side is continued linearly from the boundary, so that it stays smooth and matches the
    // Jacobian: clamping would make u = 0 repelling for the implicit steppers.
    const double u_in = clamp_unit(u);
    // dphi/du only where the continuation or the sensitivity needs it.
    const ClosurePoint c = r.closure->at(u_in, q, false, u != u_in || r.sensitivity);
    if (!c.exists) {
        r.broke = true;
        return GSL_EBADFUNC;
    }
    // At u = 1 (only alpha rolling) a root phi < 1 would deposit beta grains the layer does
    // not hold (it needs F < 0); likewise at u = 0. The trajectory would leave [0, 1].
    if ((u_in == 1.0 && 1.0 - c.phi > 1e-12) || (u_in == 0.0 && c.phi > 1e-12)) {
        r.leaves = true;
        return GSL_EBADFUNC;
    }
    dydt[0] = u - c.phi - (u - u_in) * (std::isfinite(c.dphi_du) ? c.dphi_du : 0.0);
    if (r.fill) {
        const double w = bed_weight(*r.fill, sh);
        const double dphi = c.phi - r.Phi;
        dydt[1] = (beta_is_minority(r.Phi) ? 1.0 - c.phi : c.phi) * w;
        dydt[2] = dphi * dphi * w;
    } else {
        dydt[1] = dydt[2] = 0.0;
    }
    if (r.sensitivity) {
        // The variational equation of pred7 in t: d(delta)/dt = (1 - dphi/du) delta, delta = du/du0
        // (the same slope beyond [0, 1], where the rhs is continued linearly), and the loading
        // integral's derivative d/du0 int phi_min W e^{-t}/2 dt = int +-dphi/du delta W e^{-t}/2 dt.
        const double dphi = std::isfinite(c.dphi_du) ? c.dphi_du : 0.0;
        dydt[3] = (1.0 - dphi) * y[3];
        dydt[4] = r.fill ? (beta_is_minority(r.Phi) ? -dphi : dphi) * y[3] * bed_weight(*r.fill, sh) : 0.0;
    }
    return GSL_SUCCESS;
}

int species_jac(double t, const double y[], double* dfdy, double dfdt[], void* params) {
    Rhs& r = *static_cast<Rhs*>(params);
    const double u = y[0];
    const Shell sh = shell_at(r, t);
    const double q = r.closure->equal_amplification() ? 0.0 : sh.q;
    const ClosurePoint c = r.closure->at(clamp_unit(u), q, false);
    if (!c.exists || !std::isfinite(c.dphi_du)) {
        r.broke = !c.exists;
        return GSL_EBADFUNC;
    }
    // Row-major 3x3: only u drives the system; M1, M2 are quadratures.
    for (int k = 0; k < 9; ++k) dfdy[k] = 0.0;
    dfdy[0] = 1.0 - c.dphi_du;  // also beyond [0, 1], where the rhs is continued linearly
    if (r.fill) {
        const double w = bed_weight(*r.fill, sh);
        dfdy[3] = (beta_is_minority(r.Phi) ? -c.dphi_du : c.dphi_du) * w;
        dfdy[6] = 2.0 * (c.phi - r.Phi) * c.dphi_du * w;
    }
    // The explicit t-dependence is not needed by msbdf/rk4imp for accuracy; GSL uses
    // dfdt only in bsimp (not offered), so zero is safe here.
    dfdt[0] = dfdt[1] = dfdt[2] = 0.0;
    return GSL_SUCCESS;
}

// a_y such that rtol * a_y |y| = 4 DBL_EPSILON |y|.
double rounding_a_y(double rtol) { return 4.0 * 2.220446049250313e-16 / rtol; }

// driver_apply, restarted from the last good state when GSL reports a plain failure:
// the implicit steppers' Newton iteration can give up where the state barely moves
// (corrections at rounding level look divergent); a fresh start with a small step
// goes on. Step-limit and no-progress verdicts are final.
int advance(gsl_odeiv2_driver* d, double* t, double target, double y[]) {
    int s = gsl_odeiv2_driver_apply(d, t, target, y);
    for (int retry = 0; retry < 3 && s == GSL_FAILURE; ++retry) {
        gsl_odeiv2_driver_reset(d);
        gsl_odeiv2_driver_reset_hstart(d, std::fmax(d->hmin, 1e-6 * (target - *t)));
        s = gsl_odeiv2_driver_apply(d, t, target, y);
    }
    return s;
}

}  // namespace

struct SpeciesIntegrator::Impl {
    Rhs rhs;
    gsl_odeiv2_system sys{species_rhs, species_jac, 3, &rhs};
    // With the sensitivity (explicit steppers only: the implicit ones would need d2phi/du2 in the
    // Jacobian): two more components, in their own driver so that the 3-component work is unchanged.
    gsl_odeiv2_system sys_sens{species_rhs, nullptr, 5, &rhs};
    gsl_odeiv2_driver* driver = nullptr;
    gsl_odeiv2_driver* driver_sens = nullptr;
    ~Impl() {
        if (driver) gsl_odeiv2_driver_free(driver);
        if (driver_sens) gsl_odeiv2_driver_free(driver_sens);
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
    // A small a_y keeps the per-step tolerance above the rounding of u near 1 (4 ulp),
    // where an absolute floor rtol * min(Phi, 1-Phi) could never be met.
    // The loading integral's floor, 1e-4 atol per step (as M2's), adds up over the steps: at 1 atol a
    // thousand msbdf steps left u0 (from the loading) 800 rtol off the trace's composition
    // (p < 0, small Phi and fill); rk4imp's Newton test cannot meet the smaller floor (it
    // misreads rounding-level changes of M1) and keeps 1 atol.
    const double m1_floor = opts.stepper == Method::rk4imp ? 1.0 : 1e-4;
    // The sensitivities only steer the shooting's Newton steps (its stop rule looks at the
    // loading itself), so their scale is loose (1e3 atol): in the step control only where they
    // would otherwise go unstable (u pinned at a boundary fixed point, u - phi = 0 exactly, lets
    // the steps grow past the stability limit of d(delta)/dt = (1 - dphi/du) delta).
    const double scale_abs[5] = {1.0, m1_floor, 1e-4, 1e3, 1e3};
    hstart_ = std::fmax(1e-3, opts.hmin);  // GSL refuses an hmin above the starting step
    auto alloc = [&](gsl_odeiv2_system* sys) {
        gsl_odeiv2_driver* d = gsl_odeiv2_driver_alloc_scaled_new(sys, gsl_step_type(opts.stepper), 1e-3, opts.atol,
                                                                  opts.rtol, rounding_a_y(opts.rtol), 1.0, scale_abs);
        if (!d) throw std::runtime_error("GSL could not allocate the ODE driver");
        gsl_odeiv2_driver_set_nmax(d, opts.nmax);
        gsl_odeiv2_driver_reset_hstart(d, hstart_);
        if (gsl_odeiv2_driver_set_hmin(d, opts.hmin) != GSL_SUCCESS) {
            gsl_odeiv2_driver_free(d);
            throw std::invalid_argument("hmin must be >= 0");
        }
        return d;
    };
    impl_->driver = alloc(&impl_->sys);
    if (carries_sensitivity(opts.stepper)) impl_->driver_sens = alloc(&impl_->sys_sens);
}

bool SpeciesIntegrator::carries_sensitivity(Method stepper) {
    return stepper != Method::msbdf && stepper != Method::rk4imp;
}

SpeciesIntegrator::~SpeciesIntegrator() = default;

void SpeciesIntegrator::set_tolerances(double rtol, double atol) {
    if (!(rtol > 0) || !(atol > 0)) throw std::invalid_argument("rtol and atol must be > 0");
    if (rtol == opts_.rtol && atol == opts_.atol) return;
    opts_.rtol = rtol;
    opts_.atol = atol;
    gsl_odeiv2_control_init(impl_->driver->c, atol, rtol, rounding_a_y(rtol), 1.0);  // as in the constructor
    if (impl_->driver_sens) gsl_odeiv2_control_init(impl_->driver_sens->c, atol, rtol, rounding_a_y(rtol), 1.0);
}

double SpeciesIntegrator::t_freeze(double Phi) const {
    return std::fmin(t_bed_end(Phi), std::log(1e3 / (opts_.rtol * std::fmin(Phi, 1.0 - Phi))));
}

HalfResult SpeciesIntegrator::integrate(const Closure& closure, double u0, int side,
                                        const double* t_sorted, double* u_out, std::size_t n,
                                        const Fill* fill, double Phi, bool to_wall) {
    Impl& im = *impl_;
    // The sensitivity is what the shooting on u0 needs: the loading away from half fill.
    const bool sens = im.driver_sens && fill && !fill->half();
    im.rhs = Rhs{&closure, side, fill, Phi, 0, false, false, sens, carries_sensitivity(opts_.stepper)};
    gsl_odeiv2_driver* driver = sens ? im.driver_sens : im.driver;
    gsl_odeiv2_driver_reset(driver);
    gsl_odeiv2_driver_reset_hstart(driver, hstart_);
    double y[5] = {u0, 0.0, 0.0, 1.0, 0.0};
    double t = 0.0;
    HalfResult res;
    auto record_failure = [&](int gsl_status, std::size_t from) {
        res.gsl_status = gsl_status;
        if (im.rhs.leaves) res.status = STATUS_PROFILE_LEAVES;
        else if (im.rhs.broke) res.status = STATUS_CLOSURE_BREAKS;
        else if (gsl_status == GSL_EMAXITER) res.status = STATUS_NMAX;
        else if (gsl_status == GSL_ENOPROG) res.status = STATUS_HMIN;
        else res.status = STATUS_ODE_FAILED;
        for (std::size_t k = from; k < n; ++k) u_out[k] = std::numeric_limits<double>::quiet_NaN();
        res.t_stop = t;
    };
    // Stops: the targets, t_freeze (where the integrals stop), and the end.
    const double t_int = fill ? t_freeze(Phi) : 0.0;
    const double t_end = std::fmax(to_wall ? T_WALL : t_int, n ? t_sorted[n - 1] : 0.0);
    std::size_t k = 0;
    auto reached = [&](double target) { return !(target > t + 1e-13 * (1.0 + t)); };
    auto go = [&](double target) -> int {
        // Targets a few ulp apart (x and -x rounded differently) count as reached: a step
        // of 1e-17 makes the implicit steppers' Newton iteration fail, and u moves ~1e-17.
        if (reached(target)) return GSL_SUCCESS;
        return advance(driver, &t, target, y);
    };
    auto finish = [&](int s, std::size_t from) -> HalfResult {
        record_failure(s, from);
        res.u_end = y[0];
        res.nfev = im.rhs.nfev;
        return res;
    };
    bool frozen = fill == nullptr;
    while (true) {
        const double next_target = k < n ? t_sorted[k] : HUGE_VAL;
        if (!frozen && t_int <= next_target) {
            const int s = go(t_int);
            if (s != GSL_SUCCESS) return finish(s, k);
            // Past t_int the integrals are constant: drop them from the right-hand side
            // (the implicit steppers' Newton test misreads their rounding-level changes).
            im.rhs.fill = nullptr;
            frozen = true;
            gsl_odeiv2_driver_reset(driver);
            continue;
        }
        if (k == n) break;
        const int s = go(next_target);
        if (s != GSL_SUCCESS) return finish(s, k);
        u_out[k++] = std::fmin(1.0, std::fmax(0.0, y[0]));
    }
    {
        const int s = go(t_end);
        if (s != GSL_SUCCESS) record_failure(s, n);
    }
    if (res.status == STATUS_OK) res.t_stop = t;
    res.u_end = std::fmin(1.0, std::fmax(0.0, y[0]));
    const double half_circ = fill ? fill->area_circ / 2 : 0.0;
    res.M1 = !fill ? 0.0 : beta_is_minority(Phi) ? half_circ - y[1] : y[1];
    res.M2 = y[2];
    res.M1c = !fill ? 0.0 : beta_is_minority(Phi) ? y[1] : half_circ - y[1];
    if (sens) {
        res.dM1_du0 = beta_is_minority(Phi) ? -y[4] : y[4];
        res.dM1c_du0 = -res.dM1_du0;
    }
    res.nfev = im.rhs.nfev;
    return res;
}

}  // namespace drumseg
