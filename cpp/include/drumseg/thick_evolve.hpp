// The thick-layer transient (THICK_LAYER.md 3 and 5; issue 19): the layer's field c(x, eta, t) and
// the bed's tubes from a uniform start (or a given bed), against revolutions.
//
// - The layer: area_k dc_k/dt = R_k(c; inflow), the steady residual's flux part (thick_residual.hpp,
//   its transient mode): the composition entering column nh - 1 - k is what tube k releases, and
//   row 0 is an ordinary cell balance.
// - The bed: tube k (fed by column nh + k, feeding its mirror) is a delay line of transit time
//   tau_k = bed_area[k] / bed_flux[k] (thick_evolve_tube.hpp); the dead core keeps Phi.
// - Time: SDIRK2 (Alexander 1977; gamma = 1 - 1/sqrt 2: two implicit stages with the same matrix
//   J - area / (gamma dt), L-stable, second order, stiffly accurate), because the layer is stiff
//   (segregation and diffusion across a thin depth, advection where the layer thins at the ends)
//   while the approach to the steady state takes revolutions. The step is chosen for the requested
//   accuracy from the embedded first-order estimate gamma dt (f2 - f1), stiffly filtered
//   ((area - h J)^-1 area, Hairer & Wanner), RMS over cells <= rtol.
//   Each stage is a chord Newton on ThickJacobian (the factorisation kept over iterations, stages
//   and steps while it converges; refactorised when it does not or when dt moved by > 25 %).
// - Conservation: the layer's change over a step is dt (b1 F1 + b2 F2), F the net interface flux,
//   and each tube gets exactly b1 dep1 + b2 dep2 of the step and releases exactly the mean of its
//   oldest dt of content (both stage values that mean, b1 in1 + b2 in2 = it); the Newton residual's
//   leftover is put back uniformly, so layer + tubes + core is constant to rounding.
//   Where a tube is shorter than a step (tau_k < dt) part of what it releases is this step's own
//   deposit: that part is linear in the stage's deposit and is inside the implicit system.
#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace drumseg {

struct ThickEvolveOptions {
    int nx = 0, neta = 0;             // 0: the default grid (thick_solve.hpp)
    double rtol = 1e-3;               // local error per step, RMS over the layer's cells (composition)
    std::size_t n_out = 101;          // output times, evenly spaced from 0 to `revolutions`
    double dt_max = 1.0;              // largest step (1/omega, ~1/6 revolution): the tubes' history stays resolved
    std::size_t max_steps = 1000000;  // accepted + rejected steps
    const std::vector<double>* phi0 = nullptr;  // the bed tubes' starting composition (grid.nh), or uniform Phi
};

struct ThickEvolveResult {
    int status = 0;                    // status.hpp: >= 0 success
    std::string message;
    std::vector<double> revolution;    // n_out output times, t omega / (2 pi)
    std::vector<double> index;         // over the bed (tube means, dead core at Phi), MODEL.md 7
    std::vector<double> index_drum;    // over the cross-section (layer included)
    std::vector<double> x;             // bed labels of the tubes that have one (THICK_LAYER.md 5)
    std::vector<double> phi;           // n_out x x.size(): each labelled tube's mean content
    std::vector<double> r_inner;       // fill > 1/2: tubes without a label, by radius
    std::vector<double> phi_inner;     // n_out x r_inner.size()
    double index_start = NAN;
    // The steady state of the same grid and inventory (thick_solve), what the transient settles on.
    int steady_status = 0;
    std::vector<double> phi_steady;
    double index_steady = NAN, index_drum_steady = NAN;
    // Per tube k (fed at the interface point x1 = tube_x1[k]): bed area, flux, transit time.
    std::vector<double> tube_x1, tube_area, tube_flux, tube_tau;
    std::vector<double> c;             // the last layer field (nx * neta, i * neta + j)
    int nx = 0, neta = 0;
    double inventory_error = 0.0;      // max over steps of |inventory - start| / (min(Phi, 1 - Phi) grains)
    std::size_t steps = 0, rejected = 0, factorizations = 0, evaluations = 0;
    std::size_t failed = 0;            // of the rejected: a stage's Newton failed (the others: the error)
    double dt_min = NAN, dt_max = NAN; // over accepted steps (1/omega)
};

// Throws std::invalid_argument naming the parameter (validate_thick's checks, and revolutions
// finite in (0, 1e5], n_out in [2, 1e6], rtol in [1e-10, 0.1], dt_max in (0, 10], phi0 of grid.nh
// values in [0, 1] whose bed mean is Phi). A step that fails even at a tiny dt ends the run with a
// failure status, NaN outputs from that time on.
ThickEvolveResult thick_evolve(double eps, double Lambda, double Pe, double Phi, double fill, double revolutions,
                               const ThickEvolveOptions& options);

}  // namespace drumseg
