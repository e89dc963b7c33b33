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
    int iterations = 0;
    double residual = 0.0;      // scaled residual at the returned field
    std::vector<double> c;      // grid.cells(): the layer's field at cell centres
    std::vector<double> c_dep;  // grid.nh: composition deposited into each bed tube (x > 0)
};

// A workspace for one grid size: the Jacobian's pattern and its symbolic factorisation are made
// on the first solve and reused by every later solve of the same (nx, neta) (a thread of a batch
// keeps one). Starts from c = Phi; if that fails (Lambda > 0), from the first-order scheme's solutions
// along Lambda Pe = 1, 3, 9, ... (see solve). A failure leaves its status (< 0) and the last iterate.
class ThickNewton {
public:
    ThickNewton();
    ~ThickNewton();
    ThickNewton(const ThickNewton&) = delete;
    ThickNewton& operator=(const ThickNewton&) = delete;
    ThickField solve(const ThickGrid& grid, const ThickParams& params, const ThickNewtonOptions& options);

private:
    struct Impl;
    // Damped Newton from start (the pattern and symbolic factorisation reused).
    ThickField newton(const ThickGrid& grid, const ThickParams& params, const ThickNewtonOptions& options,
                      const std::vector<double>& start);
    std::unique_ptr<Impl> impl_;
};

}  // namespace drumseg
