#include "drumseg/thick_jacobian.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace drumseg {

void ThickJacobian::make_pattern(const std::vector<Triplet>& t, const ThickGrid& g) {
    const int n = static_cast<int>(g.cells());
    nx_ = g.nx;
    neta_ = g.neta;
    std::vector<Eigen::Triplet<double>> e;
    e.reserve(t.size() + n);
    for (const Triplet& x : t) e.emplace_back(x.row, x.col, 1.0);
    for (int k = 0; k < n; ++k) e.emplace_back(k, k, 1.0);  // every diagonal present (row 0 too)
    J_.resize(n, n);
    J_.setFromTriplets(e.begin(), e.end());
    J_.makeCompressed();
    auto slot = [&](int row, int col) {
        const int* begin = J_.innerIndexPtr() + J_.outerIndexPtr()[col];
        const int* end = J_.innerIndexPtr() + J_.outerIndexPtr()[col + 1];
        return static_cast<int>(std::lower_bound(begin, end, row) - J_.innerIndexPtr());
    };
    position_.resize(t.size());
    for (std::size_t k = 0; k < t.size(); ++k) position_[k] = slot(t[k].row, t[k].col);
    diagonal_.resize(n);
    for (int k = 0; k < n; ++k) diagonal_[k] = slot(k, k);
    lu_.analyzePattern(J_);
}

void ThickJacobian::load(const std::vector<Triplet>& t, const ThickGrid& g, const double* diagonal) {
    if (g.nx != nx_ || g.neta != neta_) make_pattern(t, g);
    double* v = J_.valuePtr();
    std::fill(v, v + J_.nonZeros(), 0.0);
    for (std::size_t k = 0; k < t.size(); ++k) v[position_[k]] += t[k].value;
    if (diagonal)
        for (std::size_t k = 0; k < diagonal_.size(); ++k) v[diagonal_[k]] += diagonal[k];
}

bool ThickJacobian::factorize() {
    lu_.factorize(J_);
    z_valid_ = false;
    return lu_.info() == Eigen::Success;
}

Eigen::VectorXd ThickJacobian::solve(const Eigen::VectorXd& b) const {
    return lu_.solve(b);
}

bool ThickJacobian::solve_bordered(const Eigen::VectorXd& b, const std::vector<double>& u, Eigen::VectorXd& x) const {
    const int n = static_cast<int>(b.size());
    if (!z_valid_) {  // J^-1 e_0: once per factorisation (chord steps solve several right-hand sides)
        Eigen::VectorXd e0 = Eigen::VectorXd::Zero(n);
        e0[0] = 1.0;
        z_ = solve(e0);
        z_valid_ = true;
    }
    const Eigen::VectorXd y = solve(b);
    const Eigen::VectorXd& z = z_;
    double uy = 0.0, uz = 0.0;
    for (int k = 0; k < n; ++k) {
        uy += u[k] * y[k];
        uz += u[k] * z[k];
    }
    const double denom = 1.0 + uz;
    if (!(std::fabs(denom) > 1e-14 * (1.0 + std::fabs(uz)))) return false;
    x = y - z * (uy / denom);
    return x.allFinite();
}

}  // namespace drumseg
