// One parameter point: the species profile, the loading shooting, the metrics and,
// when a Flow is given, the velocity. Model only what is asked for.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "drumseg/closure.hpp"
#include "drumseg/metrics.hpp"
#include "drumseg/methods.hpp"
#include "drumseg/velocity.hpp"

namespace drumseg {

class SpeciesPath;

struct SolveOptions {
    double rtol = 1e-8;
    double atol = -1.0;  // < 0: rtol scaled by min(Phi, 1-Phi)
    Method method = Method::automatic;
    std::size_t nmax = 200000;
    double hmin = 1e-14;
};

// What to compute beyond what every point needs: the bed integrals, the loading guard and the
// deposition half to the wall are always computed, so that the status does not depend on it.
struct Wants {
    bool asymmetry = true;  // the erosion half on a shared grid: only costs work in asymmetric scenes
};

struct Solution {
    std::vector<double> x, u_alpha, phi_alpha, F, psi;
    std::vector<unsigned char> valid;
    std::vector<double> v, R;  // empty unless a Flow was given
    Metrics metrics;
    std::string method;
    int status = 0;
    std::string message;
    std::size_t nfev = 0;
};

// Solves many points with the same options, keeping one GSL workspace per method
// (a map allocates one PointSolver per thread). Not thread-safe.
class PointSolver {
public:
    explicit PointSolver(const SolveOptions& options);  // validates the options
    ~PointSolver();
    PointSolver(const PointSolver&) = delete;
    PointSolver& operator=(const PointSolver&) = delete;

    // Throws std::invalid_argument on bad input (names the parameter and range).
    Solution solve(const Mixture& mixture, double Phi, double fill, const Flow* flow,
                   const std::vector<double>& x, const Wants& wants = Wants{});

private:
    SpeciesPath& path_for(Method method, double atol);
    // The same point with the species' labels exchanged (p = 0), mapped back.
    Solution solve_exchanged(const Mixture& mixture, double Phi, double fill, const Flow* flow,
                             const std::vector<double>& x, const Wants& wants);
    SolveOptions opts_;
    std::unique_ptr<SpeciesPath> paths_[METHOD_COUNT];
};

// One point with a fresh PointSolver.
Solution solve(const Mixture& mixture, double Phi, double fill, const Flow* flow,
               const std::vector<double>& x, const SolveOptions& options,
               const Wants& wants = Wants{});

// The method "auto" resolves to (documented in docs/methods.md).
Method choose_method(const Closure& closure, double Phi, double rtol);
// What solve() with method "auto" runs at this point (the labels exchanged for Phi > 1/2
// where solve() does so); validates Phi, fill, rtol and the mixture like solve().
Method resolved_method(const Mixture& mixture, double Phi, double fill, double rtol);

void validate_Phi(double Phi);
void validate_rtol(double rtol);

}  // namespace drumseg
