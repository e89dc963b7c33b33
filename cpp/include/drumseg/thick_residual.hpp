// The thick layer's steady finite-volume residual (THICK_LAYER.md 3) and its exact Jacobian.
//
// Cell (i, j) balances, per unit time, the alpha carried through its four faces:
// - advection: the face's volume flux (ThickGrid::FX, FE: differences of Psi at the corners)
//   times the upwind value, reconstructed to the face from the upwind cell with a van Albada
//   limited slope (second order where smooth, no new extrema at fronts);
// - across eta faces, the downward flux -J dx = dx [S gamma_dot c(1 - c) - (D gamma_dot / delta) dc/deta]
//   (gamma_dot = 2 Q / delta^2, dc/dy = -(1/delta) dc/deta). The segregation part uses the monotone
//   two-point flux S gamma_dot c^- (1 - c^+) (c^- reconstructed from above, c^+ from below): small
//   grains move down into the room the large ones leave, increasing in c^-, decreasing in c^+, so
//   no cell leaves [0, 1]; the diffusion part is the central difference;
// - J = 0 at the surface and at the interface; through the interface only advection: out of the
//   layer for x > 0 with the composition c_dep deposited (the value at eta = 1 where J = 0, from the
//   bottom cell's by the exact solution of J = 0, see zero_flux_value), into it at the mirrored face
//   for x < 0 with that same c_dep (the bed circle carries it unchanged, steady state).
// The residual sums to zero over the layer identically (the loop conserves alpha), so row 0 is
// replaced by the closing condition: alpha in layer + bed (c_dep of each tube times its bed area)
// + dead core (at Phi) = Phi * fill * pi R^2.
#pragma once

#include <vector>

#include "drumseg/thick_grid.hpp"
#include "drumseg/thick_lin.hpp"

namespace drumseg {

// S/L = Lambda eps^2, D/L^2 = eps^3 / Pe (THICK_LAYER.md 4).
struct ThickParams {
    double Lambda = 0.0, Pe = 1.0, Phi = 0.5;
    bool limited = true;  // false: zero slopes, the first-order scheme (a start for strong segregation)
    // The transient's mode (thick_evolve.hpp), when both are given (grid.nh values each, read at every
    // evaluate): the composition entering column nh - 1 - k is inflow_a[k] + inflow_b[k] * (tube k's
    // deposit at c) (what the bed tube releases, in part this step's own deposit when the tube is
    // shorter than a step) instead of the deposit itself, and row 0 is a cell balance like every other
    // row (no inventory row: R is then the rate of change of alpha in each cell, d(area c)/dt).
    const double* inflow_a = nullptr;
    const double* inflow_b = nullptr;
    bool transient() const { return inflow_a && inflow_b; }
};

struct Triplet {
    int row, col;
    double value;
};

class ThickResidual {
public:
    ThickResidual(const ThickGrid& grid, const ThickParams& params);
    // R (grid.cells()) at c; c_dep (grid.nh) the composition deposited into each bed tube. With J,
    // the Jacobian's entries are appended in an order and pattern that depend only on the grid,
    // but of the inventory row (row 0) only its part in the two middle columns: the rest of that
    // row, dense (every cell, the deposits' cells), goes to `rest` (grid.cells() values), so that
    // the Jacobian is J + e_0 rest^T with J sparse (a dense row in a sparse LU fills it in).
    void evaluate(const double* c, double* R, double* c_dep, std::vector<Triplet>* J, double* rest = nullptr);
    // Per row: the sum of the magnitudes of its flux coefficients (row 0: Phi times the grains'
    // area), so that R / scale is a dimensionless change of composition.
    const std::vector<double>& scale() const { return scale_; }
    // The alpha inventory of layer, bed and core at c (c_dep from evaluate at the same c).
    double inventory(const double* c, const double* c_dep) const;

private:
    const ThickGrid& g_;
    ThickParams p_;
    std::vector<double> seg_, dif_, kb_;  // per column: S gamma dx, D gamma dx / delta, S delta / D
    std::vector<double> scale_;
    std::vector<Lin> cells_, ge_, gx_, dep_, in_;  // in_: what enters column nh - 1 - k

    void slopes(const double* c);
    void add(int row, double coef, const Lin& value, double* R, std::vector<Triplet>* J) const;
    void x_faces(double* R, std::vector<Triplet>* J) const;
    void eta_faces(double* R, std::vector<Triplet>* J) const;
    void interface_faces(double* R, std::vector<Triplet>* J) const;
    void inventory_row(double* R, std::vector<Triplet>* J, double* rest) const;
    void make_scale();
};

}  // namespace drumseg
