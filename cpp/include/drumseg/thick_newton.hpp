// Newton's method for the thick layer's steady state (thick_residual.hpp), with the exact sparse
// Jacobian in an Eigen::SparseMatrix and Eigen's SparseLU.
//
// The linear algebra (Eigen SparseLU, the unknowns' order, why that solver): thick_jacobian.hpp.
#pragma once

#include <memory>
#include <vector>

#include "drumseg/thick_grid.hpp"
#include "drumseg/thick_residual.hpp"

namespace drumseg {

struct ThickNewtonOptions {
    double tol = 1e-10;        // on the scaled residual max |R_k| / scale_k
    int max_iterations = 100;  // Newton steps of one damped Newton run
};

struct ThickField {
    int status = 0;
    int iterations = 0;         // steps taken (each a linear solve), all stages together
    int factorizations = 0;     // LU factorisations among them (the rest reuse one: chord steps)
    double residual = 0.0;      // scaled residual at the returned field
    std::vector<double> c;      // grid.cells(): the layer's field at cell centres
    std::vector<double> c_dep;  // grid.nh: composition deposited into each bed tube (x > 0)
};

// A workspace for one grid size: the Jacobian's pattern and its symbolic factorisation are made
// on the first solve and reused by every later solve of the same (nx, neta) (a thread of a batch
// keeps one). solve: damped Newton from c = Phi (or from a given start: a neighbour's field in a
// map); if that fails (Lambda > 0), pseudo-transient continuation from c = Phi, then Newton. A
// Newton step whose predecessor contracted the residual fast reuses that step's factorisation (a
// chord step) and is kept only if it contracts fast too. A failure leaves its status (< 0) and the
// last iterate.
class ThickNewton {
public:
    ThickNewton();
    ~ThickNewton();
    ThickNewton(const ThickNewton&) = delete;
    ThickNewton& operator=(const ThickNewton&) = delete;
    // start (grid.cells() values, or null): a first Newton run from it (a neighbour's field), its first
    // steps chord steps with the factorisation the last solve left (a neighbour's); if that fails, the path from c = Phi as without it, so a start changes where Newton begins, not the root.
    ThickField solve(const ThickGrid& grid, const ThickParams& params, const ThickNewtonOptions& options,
                     const std::vector<double>* start = nullptr);

private:
    struct Impl;
    // Damped Newton (with chord steps) from c, at most max_steps steps; reuse: the first step a chord
    // step with the factorisation left by the last call (if on this grid).
    ThickField newton(const ThickGrid& grid, const ThickParams& params, const ThickNewtonOptions& options,
                      const std::vector<double>& c, int max_steps, bool reuse = false);
    // Lambda Pe from 10 up to params' at fixed Pe, each Newton run from the last solution (c: in,
    // c = Phi; out, the solution at params), multiplied by up to 3 while that converges, by less
    // after a failure. false: the factor fell below 1.05. Steps and factorisations add to spent.
    // A converged f checked inside [0, 1] beyond rounding (else STATUS_THICK_BOUNDS) and clamped to it.
    static ThickField& bounded(ThickField& f, const ThickNewtonOptions& options);
    bool continuation(const ThickGrid& grid, const ThickParams& params, const ThickNewtonOptions& options,
                      std::vector<double>& c, ThickField& spent);
    std::unique_ptr<Impl> impl_;
};

}  // namespace drumseg
