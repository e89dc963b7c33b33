// The thick layer's Jacobian as an Eigen sparse matrix and its LU factorisation, shared by the
// steady Newton (thick_newton.cpp) and the implicit transient (a step's matrix is the same
// Jacobian plus area / dt on the diagonal).
//
// The factorisation is ~90 % of a Newton step at the default grid (bench/README_thick.md): 768
// unknowns, ~5,900 entries, ~28,000 in L + U with COLAMD; an order pairing each column x < 0 with
// its mirror (to keep the bed's coupling inside a band) was tried and gave the same time, since
// COLAMD reorders the columns anyway.
//
// Why SparseLU: the Jacobian is unsymmetric (upwind advection, the segregation flux) and not
// definite, so Cholesky/LDLT do not apply; SparseLU (supernodal, partial pivoting) is Eigen's own
// direct solver for general square sparse systems, needs no external library (UmfPack/SuperLU
// would), and splits into analyzePattern (once per grid size: the pattern does not depend on the
// values) and factorize (each Newton step). The dense inventory row is kept out of the matrix
// (Sherman-Morrison in solve_bordered).
#pragma once

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <vector>

#include "drumseg/thick_grid.hpp"
#include "drumseg/thick_residual.hpp"

namespace drumseg {

class ThickJacobian {
public:
    // Writes the triplets' values (the first call for a grid size fixes the pattern and the
    // symbolic factorisation; later calls must bring the same triplets in the same order, which
    // ThickResidual guarantees). diagonal: added to J(k, k) for every k (area / dt in a transient
    // step), or null.
    void load(const std::vector<Triplet>& triplets, const ThickGrid& grid, const double* diagonal = nullptr);
    // false if the LU fails (a singular matrix).
    bool factorize();
    // x = J^-1 b, with the current factorisation.
    Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
    // x = (J + e_0 u^T)^-1 b by Sherman-Morrison (two solves with J): the steady system, whose row 0
    // is the inventory, dense (u). false if that matrix is singular or x is not finite.
    bool solve_bordered(const Eigen::VectorXd& b, const std::vector<double>& u, Eigen::VectorXd& x) const;

private:
    using SpMat = Eigen::SparseMatrix<double>;
    int nx_ = 0, neta_ = 0;
    SpMat J_;
    std::vector<int> position_;  // triplet t -> its slot in J_.valuePtr() (duplicates share one)
    std::vector<int> diagonal_;  // cell k -> the slot of its diagonal entry
    Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> lu_;
    mutable Eigen::VectorXd z_;  // J^-1 e_0 at the current factorisation, made by the first solve_bordered
    mutable bool z_valid_ = false;
    void make_pattern(const std::vector<Triplet>& triplets, const ThickGrid& grid);
};

}  // namespace drumseg
