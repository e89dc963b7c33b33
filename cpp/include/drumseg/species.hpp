// The species balance pred7 in the regular variable t = -ln(1 - x^2):
// du/dt = u - phi(u, x(t)), integrated outward from x = 0 on one half
// (MODEL.md section 3), with GSL odeiv2 steppers. Optionally carries the
// loading and segregation integrals over the deposition half as extra components:
//   M1 = int_0^inf phi W(x) e^{-t}/2 dt   (loading: = Phi * area_circ / 2)
//   M2 = int_0^inf (phi - Phi)^2 W(x) e^{-t}/2 dt   (index)
#pragma once

#include <cmath>
#include <cstddef>
#include <memory>

#include "drumseg/closure.hpp"
#include "drumseg/fill.hpp"
#include "drumseg/methods.hpp"

namespace drumseg {

struct OdeOptions {
    Method stepper = Method::rk8pd;
    double rtol = 1e-8;
    double atol = 1e-8;
    std::size_t nmax = 200000;  // step limit per target, so no point can run away
    double hmin = 1e-14;        // smallest step before giving up
};

// Past this t, x = 1 in double precision (the wall, for profiles and phi_wall).
constexpr double T_WALL = 40.0;
// The bed integrals run further: relative to a trace species' inventory min(Phi, 1-Phi)
// the shells within e^{-40} of the wall still count (a trace of alpha that lives only
// there, s < 1 with Phi = 1e-12, has all its segregation beyond t = 40).
inline double t_bed_end(double Phi) { return T_WALL + std::log(1.0 / std::fmin(Phi, 1.0 - Phi)); }

struct HalfResult {
    int status = 0;        // 0 ok; see status.hpp for the codes
    double t_stop = 0.0;   // where the integration ended (T_WALL, or a closure failure)
    double u_end = 0.0;    // u at t_stop
    double M1 = 0.0, M2 = 0.0;
    double M1c = 0.0;      // int (1-phi) W e^{-t}/2 dt (beta's loading; the ODE carries the minority's one
                           // and gives the other as area_circ/2 minus it)
    // d M1/d u0 and d M1c/d u0 (= -d M1/d u0), from the variational equation: carried away from half
    // fill by the explicit steppers (SpeciesIntegrator::carries_sensitivity), else NaN.
    double dM1_du0 = NAN, dM1c_du0 = NAN;
    std::size_t nfev = 0;  // right-hand-side evaluations
    int gsl_status = 0;    // GSL's code where the integration stopped (0: it did not)
};

// Owns one GSL driver: reuse it across points (one per thread); not thread-safe.
class SpeciesIntegrator {
public:
    explicit SpeciesIntegrator(const OdeOptions& opts);
    ~SpeciesIntegrator();
    SpeciesIntegrator(const SpeciesIntegrator&) = delete;
    SpeciesIntegrator& operator=(const SpeciesIntegrator&) = delete;

    void set_tolerances(double rtol, double atol);

    // Integrate the half `side` (+1 deposition, -1 erosion) from u(0) = u0 to each
    // of the n ascending targets t_sorted (writing u there; NaN past a closure
    // failure), and on to T_WALL when `to_wall` (u_end is then u at the wall). The
    // integrals are carried when `fill` is given (deposition half only), relative to
    // composition Phi, up to t_freeze(), past which they cannot change by rtol.
    HalfResult integrate(const Closure& closure, double u0, int side, const double* t_sorted,
                         double* u_out, std::size_t n, const Fill* fill, double Phi, bool to_wall);
    // ln(1e3 / (rtol min(Phi, 1-Phi))), at most t_bed_end(Phi): the integrands
    // (<= pi e^{-t}/2) add less than 1e-3 rtol of the trace species' inventory past it.
    double t_freeze(double Phi) const;
    // Whether `stepper` carries the loading's sensitivity to u0 (the explicit ones).
    static bool carries_sensitivity(Method stepper);

private:
    struct Impl;
    OdeOptions opts_;
    double hstart_ = 1e-3;
    std::unique_ptr<Impl> impl_;
};

}  // namespace drumseg
