// Velocity of the active layer from the momentum balance final5 with vR = (1-x^2)/2
// (pred2): v v' = C - lam v^2, v(-1) = 0. Only solved when a Flow is given.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

namespace drumseg {

class Closure;
class SpeciesPath;
struct Fill;

struct Flow {
    double g = 1.0;                          // g* = g / (omega^2 L)
    double theta_a = 0.6, theta_b = 0.6;     // dynamic repose angle of each species, radians
    double mu_a = 0.3, mu_b = 0.3;           // Coulomb friction of each species
    double lam = 0.0;                        // collisional loss lambda* = L lambda / d_p

    // Angle and friction mixed linearly in u_alpha (the paper allows theta_r(u)).
    bool composition_dependent() const { return theta_a != theta_b || mu_a != mu_b; }
    // C = g (sin theta_r - mu cos theta_r) at composition u.
    double C(double u) const;
};

// Throws std::invalid_argument naming the parameter: g > 0, 0 < theta < pi/2,
// mu >= 0, lam >= 0, and C(u) > 0 for every u in [0, 1] (else the layer does not flow).
void validate(const Flow& flow);

// pred4 corrected (erratum 1): v^2 = (C/lam)(1 - exp(-2 lam (1+x))), via expm1 so
// that lam -> 0 gives 2 C (1+x) without cancellation.
double velocity_closed_form(double C, double lam, double x);
// Active-layer content R = (1 - x^2) / (2 v) (pred2).
double layer_content(double v, double x);

// d(v^2)/dx = 2 C(u(x)) - 2 lam v^2 from v(-1) = 0, with GSL odeiv2 (msbdf with the
// exact Jacobian when lam is large), evaluated at the n ascending x_sorted.
// Returns a status code (status.hpp); nfev counts right-hand-side evaluations.
int velocity_ode(const Flow& flow, const std::function<double(double)>& u_of_x,
                 const double* x_sorted, double* v_out, std::size_t n, double rtol,
                 std::size_t* nfev);

// v at the x (any order, v in the caller's order) when C depends on u (theta_r(u), mu(u),
// MODEL.md section 5): u(x) between the species path's points as a cubic Hermite in t on each
// half (hermite.hpp, with the exact slopes u - phi of pred7) from u(0) = u0, then velocity_ode.
// symmetric: the erosion half is the deposition half's mirror image. Returns
// STATUS_VELOCITY_UNDEFINED (v left NaN) where the closure breaks on a half, since v
// integrates C(u) from x = -1 through it; else velocity_ode's status.
int composition_dependent_velocity(const Flow& flow, SpeciesPath& path, const Closure& closure, double u0,
                                   const Fill& fill, double Phi, bool symmetric, const std::vector<double>& x,
                                   double rtol, std::vector<double>& v, std::size_t* nfev);

}  // namespace drumseg
