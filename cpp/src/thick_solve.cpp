#include "drumseg/thick_solve.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "drumseg/format.hpp"
#include "drumseg/status.hpp"
#include "drumseg/thick_outputs.hpp"

namespace drumseg {

namespace {

void require(bool ok, const std::string& what, double value) {
    if (!ok) throw std::invalid_argument(what + ", got " + format_number(value));
}

int grid_size(int n, int fallback) { return n == 0 ? fallback : n; }

// A failure: every output NaN, the arrays keep their shapes.
void fail(ThickSolution& s, int status) {
    s.status = status;
    s.message = status_message(status);
    for (auto* v : {&s.phi_alpha, &s.phi_inner, &s.c, &s.c_dep})
        for (double& x : *v) x = NAN;
    s.index = s.lacey = s.phi_core = s.phi_wall = s.index_drum = NAN;
    s.inventory_error = NAN;
}

void layer_field(const ThickGrid& g, const ThickField& f, ThickSolution& s) {
    s.nx = g.nx;
    s.neta = g.neta;
    s.x_layer = g.xc;
    s.eta = g.ec;
    s.c = f.c;
    s.x_dep.assign(g.xc.begin() + g.nh, g.xc.end());
    s.c_dep = f.c_dep;
    s.newton_iterations = f.iterations;
    s.factorizations = f.factorizations;
    s.residual = f.residual;
}

}  // namespace

void validate_thick(double eps, double Lambda, double Pe, double Phi, double fill, const ThickOptions& o) {
    require(std::isfinite(Lambda) && Lambda >= 0.0, "Lambda must be >= 0 and finite (S L / delta0^2)", Lambda);
    require(std::isfinite(Pe) && Pe > 0.0, "Pe must be > 0 and finite (delta0^3 / (D L))", Pe);
    require(std::isfinite(Phi) && Phi > 0.0 && Phi < 1.0, "Phi must be in (0, 1) (the drum's mean composition)", Phi);
    make_thick_geometry(eps, fill);  // fill in (0, 1), eps in (0, (R - d)/2)
    require(std::isfinite(o.tol) && o.tol >= 1e-14 && o.tol <= 1e-2, "tol must be in [1e-14, 1e-2]", o.tol);
    if (o.nx != 0 && !(o.nx >= 8 && o.nx <= 4096 && o.nx % 2 == 0))
        throw std::invalid_argument("nx must be 0 (default) or an even number in [8, 4096], got " + std::to_string(o.nx));
    if (o.neta != 0 && !(o.neta >= 4 && o.neta <= 1024))
        throw std::invalid_argument("neta must be 0 (default) or in [4, 1024], got " + std::to_string(o.neta));
    if (o.max_iterations < 1)
        throw std::invalid_argument("max_iterations must be >= 1, got " + std::to_string(o.max_iterations));
}

ThickSolution thick_solve(double eps, double Lambda, double Pe, double Phi, double fill,
                          const std::vector<double>* labels, const ThickOptions& o, ThickNewton* workspace,
                          const std::vector<double>* start) {
    validate_thick(eps, Lambda, Pe, Phi, fill, o);
    const ThickGeometry geo = make_thick_geometry(eps, fill);
    if (labels)
        for (double x : *labels)
            // labels within rounding of the ends are taken (clamped where used): a caller's x_min
            // from its own geometry may differ from this one in the last bits
            require(std::isfinite(x) && x >= geo.x_min() - THICK_LABEL_SLACK && x <= 1.0 + THICK_LABEL_SLACK,
                    "x must be bed labels in [x_min, 1] = [" + format_number(geo.x_min()) + ", 1]", x);
    ThickSolution s;
    ThickGrid grid;
    try {
        grid = make_thick_grid(geo, grid_size(o.nx, THICK_DEFAULT_NX), grid_size(o.neta, THICK_DEFAULT_NETA));
    } catch (const std::runtime_error&) {
        s.nx = grid_size(o.nx, THICK_DEFAULT_NX);
        s.neta = grid_size(o.neta, THICK_DEFAULT_NETA);
        fail(s, STATUS_THICK_GEOMETRY);
        return s;
    }
    ThickNewton own;
    ThickNewton& newton = workspace ? *workspace : own;
    const ThickParams p{Lambda, Pe, Phi};
    const ThickField f = newton.solve(grid, p, ThickNewtonOptions{o.tol, o.max_iterations}, start);
    layer_field(grid, f, s);
    int status = f.status;
    if (status_success(status)) status = thick_outputs(grid, p, f, labels, o.tol, s);
    else thick_outputs(grid, p, f, labels, o.tol, s);  // shapes and geometry, then NaN
    if (status_success(status)) {
        s.status = status;
        s.message = status_message(status);
    } else {
        fail(s, status);
    }
    return s;
}

}  // namespace drumseg
