// The thick-layer model's steady state (THICK_LAYER.md): checks, the Newton solve and its outputs
// (the bed profile at the measured profile's labels, the metrics of MODEL.md section 7 over the bed
// and over the whole section, the layer's field, the areas and the inventory's error).
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "drumseg/thick_newton.hpp"

namespace drumseg {

// The default grid: a speed choice, within 2.2e-3 of a 256 x 96 grid's bed profile at the DEM point
// (Lambda 0.458, Pe 11.4) but NOT within 1e-3; the cheapest grid that is, 96 x 24, costs 5x as much
// per solve, and where the bed is strongly segregated (Lambda Pe = 30) no grid up to 128 x 48 is
// (a front along x whose position converges slowly): docs/methods.md, "The thick layer",
// bench/thick_convergence.py.
constexpr int THICK_DEFAULT_NX = 48;
constexpr int THICK_DEFAULT_NETA = 16;
// Bed labels this close outside [x_min, 1] are rounding, taken at the end they belong to.
constexpr double THICK_LABEL_SLACK = 1e-12;

struct ThickOptions {
    int nx = 0, neta = 0;      // 0: the default grid
    double tol = 1e-10;        // Newton's tolerance on the scaled residual
    int max_iterations = 100;
};

struct ThickSolution {
    int status = 0;
    std::string message;
    std::vector<double> x, phi_alpha;        // bed labels and the bed's composition there
    double x_min = 0.0;                      // label of the innermost circle reaching the layer
    std::vector<double> r_inner, phi_inner;  // fill > 1/2: circles without a label, by radius / L
    double r_core = 0.0;
    double index = NAN, lacey = NAN, phi_core = NAN, phi_wall = NAN, index_drum = NAN;
    std::vector<double> x_layer, eta, c;     // c: nx * neta, row i (x) major
    std::vector<double> x_dep, c_dep;
    double area_layer = NAN, area_bed = NAN, area_core = NAN, area_total = NAN;
    double inventory_error = NAN;
    int newton_iterations = 0;               // steps (linear solves), all stages
    int factorizations = 0;                  // LU factorisations among them
    double residual = NAN;
    int nx = 0, neta = 0;
};

// Throws std::invalid_argument naming the parameter and its range (THICK_LAYER.md 1, 4): eps in
// (0, (R - d)/2), Lambda >= 0, Pe > 0, Phi and fill in (0, 1), all finite; tol in [1e-14, 1e-2];
// nx, neta 0 or in their ranges (thick_grid.hpp); max_iterations >= 1.
void validate_thick(double eps, double Lambda, double Pe, double Phi, double fill, const ThickOptions& options);

// One steady solve. labels: the bed labels to report at (each finite, in [x_min, 1]; checked, refused
// with std::invalid_argument), or null for the grid's bed circles. workspace: reused between calls of
// the same grid size (a batch thread's), or null. start: a field on the same grid (a neighbouring
// point's c) for Newton to begin from, or null (ThickNewton::solve). A failure (status < 0) has NaN outputs.
ThickSolution thick_solve(double eps, double Lambda, double Pe, double Phi, double fill,
                          const std::vector<double>* labels, const ThickOptions& options,
                          ThickNewton* workspace = nullptr, const std::vector<double>* start = nullptr);

}  // namespace drumseg
