// thick_evolve.hpp (THICK_LAYER.md 3, 5): Lambda = 0 keeps c = Phi; the inventory, recomputed here
// from the returned layer and bed, holds to rounding (also with tubes shorter than a step, and with
// a dead core); the transient settles on thick_solve's steady state of the same grid; the index(t)
// converges as rtol is tightened, at second order in the number of steps; bad input is refused by
// name.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "drumseg/status.hpp"
#include "drumseg/thick_evolve.hpp"
#include "drumseg/thick_geometry.hpp"
#include "drumseg/thick_grid.hpp"
#include "drumseg/thick_solve.hpp"

using namespace drumseg;

namespace {

ThickEvolveOptions small_grid(std::size_t n_out = 5) {
    ThickEvolveOptions o;
    o.nx = 24;
    o.neta = 8;
    o.n_out = n_out;
    return o;
}

double max_abs_diff(const double* a, const double* b, std::size_t n) {
    double m = 0.0;
    for (std::size_t k = 0; k < n; ++k) m = std::max(m, std::fabs(a[k] - b[k]));
    return m;
}

}  // namespace

TEST_CASE("thick_evolve: Lambda = 0 keeps c = Phi", "[thick_evolve]") {
    for (double fill : {0.3, 0.5034, 0.7}) {
        INFO("fill " << fill);
        // Steps below 0.1 / omega: to rounding. (At the default dt_max = 1 the limited scheme at a
        // step's CFL >> 1 in the thin ends lets a rounding seed grow to a noise of ~1e-5: below.)
        ThickEvolveOptions o = small_grid(9);
        o.dt_max = 0.1;
        const ThickEvolveResult r = thick_evolve(0.3, 0.0, 10.0, 0.4, fill, 2.0, o);
        REQUIRE(r.status == STATUS_OK);
        for (double c : r.c) CHECK(std::fabs(c - 0.4) <= 1e-13);
        for (double p : r.phi) CHECK(std::fabs(p - 0.4) <= 1e-13);
        for (double p : r.phi_inner) CHECK(std::fabs(p - 0.4) <= 1e-13);
        for (double i : r.index) CHECK(i <= 1e-12);
        // The default steps: within the requested local error.
        ThickEvolveOptions d = small_grid(9);
        const ThickEvolveResult q = thick_evolve(0.3, 0.0, 10.0, 0.4, fill, 5.0, d);
        REQUIRE(q.status == STATUS_OK);
        for (double c : q.c) CHECK(std::fabs(c - 0.4) <= 0.1 * d.rtol);
        for (double p : q.phi) CHECK(std::fabs(p - 0.4) <= 0.01 * d.rtol);
    }
}

TEST_CASE("thick_evolve: the inventory holds to rounding, tubes shorter than a step included", "[thick_evolve]") {
    struct Case { double eps, Lambda, Pe, Phi, fill; };
    for (const Case& k : {Case{0.36, 0.458, 11.4, 0.5, 0.5034}, Case{0.2, 1.0, 5.0, 0.5, 0.3},
                          Case{0.3, 0.5, 8.0, 0.4, 0.7}}) {
        INFO("fill " << k.fill);
        ThickEvolveOptions o = small_grid();
        const ThickEvolveResult r = thick_evolve(k.eps, k.Lambda, k.Pe, k.Phi, k.fill, 3.0, o);
        REQUIRE(r.status == STATUS_OK);
        CHECK(r.inventory_error <= 1e-13);
        // Recomputed from what is returned: the last layer field on the grid's own cell areas, each
        // tube's mean content at the last output, the dead core at Phi, against Phi times the
        // grains' area.
        const ThickGeometry geo = make_thick_geometry(k.eps, k.fill);
        const ThickGrid g = make_thick_grid(geo, o.nx, o.neta);
        std::vector<double> tube_mean;
        const std::size_t last = o.n_out - 1, ni = r.r_inner.size(), nl = r.x.size();
        for (std::size_t q = 0; q < ni; ++q) tube_mean.push_back(r.phi_inner[last * ni + q]);
        for (std::size_t q = 0; q < nl; ++q) tube_mean.push_back(r.phi[last * nl + q]);
        REQUIRE(static_cast<int>(tube_mean.size()) == g.nh);
        REQUIRE(r.c.size() == g.cells());
        double alpha = k.Phi * geo.area_core();
        for (int t = 0; t < g.nh; ++t) alpha += g.bed_area[t] * tube_mean[t];
        for (std::size_t c = 0; c < g.cells(); ++c) alpha += g.area[c] * r.c[c];
        const double grains = geo.fill * M_PI * geo.R * geo.R;
        CHECK(std::fabs(alpha - k.Phi * grains) <= 1e-13 * k.Phi * grains);
        if (k.fill < 0.5) CHECK(*std::min_element(r.tube_tau.begin(), r.tube_tau.end()) < r.dt_max);
    }
}

TEST_CASE("thick_evolve: the transient settles on thick_solve's steady state", "[thick_evolve]") {
    struct Case { double eps, Lambda, Pe, Phi, fill, revolutions; int nx, neta; };
    for (const Case& k : {Case{0.36, 0.458, 11.4, 0.5, 0.5034, 30.0, 0, 0},  // the DEM-like point, default grid
                          Case{0.2, 1.0, 5.0, 0.5, 0.3, 40.0, 24, 8}, Case{0.3, 0.5, 8.0, 0.4, 0.7, 60.0, 24, 8}}) {
        INFO("fill " << k.fill);
        ThickEvolveOptions o;
        o.nx = k.nx;
        o.neta = k.neta;
        o.n_out = 3;
        const ThickEvolveResult r = thick_evolve(k.eps, k.Lambda, k.Pe, k.Phi, k.fill, k.revolutions, o);
        REQUIRE(r.status == STATUS_OK);
        // The steady state found directly (same grid and inventory), not the run's own field.
        ThickOptions so;
        so.nx = k.nx;
        so.neta = k.neta;
        const ThickSolution s = thick_solve(k.eps, k.Lambda, k.Pe, k.Phi, k.fill, nullptr, so);
        REQUIRE(s.status == STATUS_OK);
        REQUIRE(s.phi_alpha.size() == r.x.size());
        const std::size_t nl = r.x.size();
        CHECK(max_abs_diff(&r.phi[2 * nl], s.phi_alpha.data(), nl) <= 1e-6);
        CHECK(std::fabs(r.index[2] - s.index) <= 1e-6);
        CHECK(std::fabs(r.index_drum[2] - s.index_drum) <= 1e-6);
        CHECK(r.index_steady == s.index);
        // ... and it did move: the start is uniform
        CHECK(r.index[0] <= 1e-12);
        CHECK(s.index > 0.3);
    }
}

TEST_CASE("thick_evolve: index(t) converges as rtol is tightened, second order in the steps", "[thick_evolve]") {
    ThickEvolveOptions o = small_grid(11);
    o.rtol = 1e-6;  // its own error ~1e-7 (0.1 rtol, below), 1 % of the tightest run's below
    const ThickEvolveResult ref = thick_evolve(0.36, 0.458, 11.4, 0.5, 0.5034, 1.0, o);
    REQUIRE(ref.status == STATUS_OK);
    std::vector<double> err, steps;
    for (double rtol : {1e-2, 1e-3, 1e-4}) {
        o.rtol = rtol;
        const ThickEvolveResult r = thick_evolve(0.36, 0.458, 11.4, 0.5, 0.5034, 1.0, o);
        REQUIRE(r.status == STATUS_OK);
        err.push_back(max_abs_diff(r.index.data(), ref.index.data(), r.index.size()));
        steps.push_back(static_cast<double>(r.steps));
        INFO("rtol " << rtol << " steps " << r.steps << " index error " << err.back());
        CHECK(err.back() <= 0.3 * rtol);  // the global error of the index within the local tolerance
    }
    for (int q = 0; q + 1 < 3; ++q) {
        const double order = std::log(err[q] / err[q + 1]) / std::log(steps[q + 1] / steps[q]);
        INFO("observed order " << order);
        CHECK(order >= 1.6);
        CHECK(order <= 2.6);
    }
}

TEST_CASE("thick_evolve: bad input is refused by name", "[thick_evolve]") {
    auto refuses = [](const std::string& name, auto&& call) {
        try {
            call();
        } catch (const std::invalid_argument& e) {
            return std::string(e.what()).find(name) != std::string::npos;
        }
        return false;
    };
    ThickEvolveOptions o = small_grid();
    CHECK(refuses("revolutions", [&] { thick_evolve(0.3, 1.0, 5.0, 0.5, 0.5, 0.0, o); }));
    CHECK(refuses("revolutions", [&] { thick_evolve(0.3, 1.0, 5.0, 0.5, 0.5, NAN, o); }));
    CHECK(refuses("Lambda", [&] { thick_evolve(0.3, -1.0, 5.0, 0.5, 0.5, 1.0, o); }));
    CHECK(refuses("Pe", [&] { thick_evolve(0.3, 1.0, 0.0, 0.5, 0.5, 1.0, o); }));
    CHECK(refuses("Phi", [&] { thick_evolve(0.3, 1.0, 5.0, 1.0, 0.5, 1.0, o); }));
    CHECK(refuses("eps", [&] { thick_evolve(0.9, 1.0, 5.0, 0.5, 0.5, 1.0, o); }));
    CHECK(refuses("fill", [&] { thick_evolve(0.3, 1.0, 5.0, 0.5, 1.0, 1.0, o); }));
    ThickEvolveOptions b = o;
    b.n_out = 1;
    CHECK(refuses("n_out", [&] { thick_evolve(0.3, 1.0, 5.0, 0.5, 0.5, 1.0, b); }));
    b = o;
    b.rtol = 0.5;
    CHECK(refuses("rtol", [&] { thick_evolve(0.3, 1.0, 5.0, 0.5, 0.5, 1.0, b); }));
    b = o;
    b.dt_max = 0.0;
    CHECK(refuses("dt_max", [&] { thick_evolve(0.3, 1.0, 5.0, 0.5, 0.5, 1.0, b); }));
    b = o;
    b.nx = 7;
    CHECK(refuses("nx", [&] { thick_evolve(0.3, 1.0, 5.0, 0.5, 0.5, 1.0, b); }));
    std::vector<double> phi0(5, 0.5);  // the grid has 12 tubes
    b = o;
    b.phi0 = &phi0;
    CHECK(refuses("phi0", [&] { thick_evolve(0.3, 1.0, 5.0, 0.5, 0.5, 1.0, b); }));
    phi0.assign(12, 0.7);  // mean 0.7, not Phi
    CHECK(refuses("phi0", [&] { thick_evolve(0.3, 1.0, 5.0, 0.5, 0.5, 1.0, b); }));
    phi0.assign(12, 0.5);
    phi0[3] = 1.5;
    CHECK(refuses("phi0", [&] { thick_evolve(0.3, 1.0, 5.0, 0.5, 0.5, 1.0, b); }));
}

TEST_CASE("thick_evolve: a non-uniform start of mean Phi keeps its inventory and settles", "[thick_evolve]") {
    // A bed tube at a time: 0.7 on the inner half of the bed area, the rest balancing to Phi = 0.5.
    const ThickGeometry geo = make_thick_geometry(0.3, 0.5);
    const ThickGrid g = make_thick_grid(geo, 24, 8);
    std::vector<double> phi0(g.nh);
    double total = 0.0, inner = 0.0;
    for (double a : g.bed_area) total += a;
    for (int k = 0; k < g.nh; ++k) {
        phi0[k] = inner < 0.5 * total ? 0.7 : 0.0;
        inner += g.bed_area[k];
    }
    double alpha = 0.0, hi_area = 0.0;
    for (int k = 0; k < g.nh; ++k) {
        alpha += g.bed_area[k] * phi0[k];
        if (phi0[k] > 0.5) hi_area += g.bed_area[k];
    }
    const double low = (0.5 * total - alpha) / (total - hi_area);  // the outer tubes' value for mean 0.5
    for (double& p : phi0)
        if (p < 0.5) p = low;
    ThickEvolveOptions o = small_grid(3);
    o.phi0 = &phi0;
    const ThickEvolveResult r = thick_evolve(0.3, 1.0, 5.0, 0.5, 0.5, 30.0, o);
    REQUIRE(r.status == STATUS_OK);
    CHECK(r.index[0] > 0.3);  // the start is segregated the other way
    CHECK(r.inventory_error <= 1e-13);
    CHECK(max_abs_diff(&r.phi[2 * r.x.size()], r.phi_steady.data(), r.x.size()) <= 1e-6);
}

TEST_CASE("thick_evolve: a run that cannot finish fails, NaN from then on", "[thick_evolve]") {
    ThickEvolveOptions o = small_grid(5);
    o.max_steps = 4;  // far too few for 2 revolutions at rtol 1e-3
    const ThickEvolveResult r = thick_evolve(0.36, 0.458, 11.4, 0.5, 0.5034, 2.0, o);
    CHECK(!status_success(r.status));
    CHECK(r.message.find("max_steps") != std::string::npos);
    REQUIRE(r.index.size() == 5);
    CHECK(r.index[0] <= 1e-12);  // the start was recorded
    for (std::size_t j = 1; j < 5; ++j) CHECK(std::isnan(r.index[j]));
    for (std::size_t q = r.x.size(); q < r.phi.size(); ++q) CHECK(std::isnan(r.phi[q]));
    for (double c : r.c) CHECK(std::isnan(c));
}
