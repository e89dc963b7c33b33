// The two ways to obtain u(t) on one half of the surface and the deposition-half
// integrals M1 (loading) and M2 (index): the closed form of the surface scene
// (pred8, with adaptive Gauss-Kronrod quadrature for M1, M2) and the species ODE
// (species.hpp, the integrals carried as extra components). Both are reusable
// across parameter points (one per thread).
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "drumseg/closure.hpp"
#include "drumseg/fill.hpp"
#include "drumseg/methods.hpp"
#include "drumseg/species.hpp"

namespace drumseg {

// Which deposition-half integrals a call needs (bit mask).
enum Integrals : unsigned { NO_INTEGRALS = 0, LOADING_M1 = 1, INDEX_M2 = 2, BOTH_INTEGRALS = 3 };

class SpeciesPath {
public:
    virtual ~SpeciesPath() = default;
    // u at the n ascending t_sorted on the half `side` from u(0) = u0; the integrals
    // M1, M2 (relative to Phi) named by `integrals` (the ODE carries both at once).
    // to_wall: also integrate on to T_WALL so that u_end is u at the wall.
    virtual HalfResult half(const Closure& closure, double u0, int side, const double* t_sorted,
                            double* u_out, std::size_t n, const Fill& fill, double Phi,
                            unsigned integrals, bool to_wall = false) = 0;
    // Per point: the absolute tolerance scales with min(Phi, 1-Phi).
    virtual void set_tolerances(double rtol, double atol) = 0;
    // half() at the t in any order, u in the caller's order.
    HalfResult half_at(const Closure& closure, double u0, int side, const std::vector<double>& t,
                       std::vector<double>& u, const Fill& fill, double Phi, unsigned integrals,
                       bool to_wall = false);
    // du/dt at (t, u) on the half `side`: u - phi.
    double slope(const Closure& closure, double t, double u, int side) const;
};

// Method::closed_form requires closure.surface_closed_form(); the others are ODE steppers.
std::unique_ptr<SpeciesPath> make_path(Method method, const OdeOptions& options);

}  // namespace drumseg
