// variance_table.hpp: the bed variance B(u0) of autonomous scenes from dB/du0 = g - B/g,
// against the surface scene's closed form (pred8 with its own bed quadrature, no ODE) on
// both sides of u_f = 0 and u_f = 1 and for a linear approach both stiff and slow; the
// metrics of VarianceTables against the closed forms; refusal where it cannot promise rtol.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "scenes.hpp"
#include "drumseg/closure.hpp"
#include "drumseg/solver.hpp"
#include "drumseg/variance_table.hpp"

using namespace drumseg;
using namespace drumseg::test_scenes;

namespace {

// B = index^2 Phi (1-Phi) from the closed-form path (half fill: u0 = Phi).
double closed_form_B(const Mixture& m, double Phi) {
    SolveOptions o;
    o.rtol = 1e-12;
    o.method = Method::closed_form;
    Wants w;
    w.loading = w.asymmetry = w.phi_wall = false;
    const Solution s = solve(m, Phi, 0.5, nullptr, {}, o, w);
    REQUIRE(s.status == 0);
    return s.metrics.index * s.metrics.index * Phi * (1 - Phi);
}

}  // namespace

TEST_CASE("variance table matches pred8's bed variance on the surface scene", "[variance_table]") {
    // s > 1: u -> 0 (from above); s < 1: u -> 1 (from below). s = 1.02: slow (w/|g| ~ 50),
    // s = 300: fast approach.
    for (double s : {1.02, 1.5, 10.0, 300.0, 0.5, 0.05}) {
        const Mixture m = surface(s);
        const Closure c(m);
        const double rtol = 1e-9;
        const double u_f = s > 1 ? 0.0 : 1.0;
        VarianceTable table(c, u_f, s > 1 ? +1 : -1, rtol);
        int served = 0;
        for (double Phi : {0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99}) {
            double B = NAN;
            std::size_t nfev = 0;
            if (!table.variance(Phi, &B, &nfev)) continue;
            ++served;
            const double ref = closed_form_B(m, Phi);
            INFO("s = " << s << ", Phi = " << Phi << ", B = " << B << ", pred8 " << ref);
            CHECK(std::fabs(B - ref) <= 10 * rtol * ref + 1e-300);
        }
        INFO("s = " << s);
        CHECK(served >= 5);
    }
}

TEST_CASE("variance tables give the closed-form metrics and refuse what they cannot serve", "[variance_table]") {
    VarianceTables tables;
    Metrics mt;
    std::size_t nfev = 0;
    const Mixture m = percolation(4.0);
    REQUIRE(tables.metrics(m, 0.3, 1e-8, &mt, &nfev));
    CHECK(mt.u0 == 0.3);
    const double e = std::exp(4.0 * 0.3);
    CHECK(mt.phi_core == Approx(0.3 * e / (0.3 * e + 0.7)).epsilon(1e-15));
    CHECK(mt.phi_wall == 0.0);  // p > 0: u -> 0 at the wall
    CHECK(mt.lacey == Approx(1 - mt.index * mt.index).epsilon(1e-15));
    CHECK(nfev < 100);
    // Not served: p <= 0 (surface and the p < 0 layer), asymmetric closures, Phi next to the
    // unstable fixed point u = 1 (too stiff to beat the per-point ODE).
    CHECK_FALSE(tables.metrics(percolation(-3.0), 0.3, 1e-8, &mt, &nfev));
    CHECK_FALSE(tables.metrics(surface(3.0), 0.3, 1e-8, &mt, &nfev));
    CHECK_FALSE(tables.metrics(size_scene(0.1), 0.3, 1e-8, &mt, &nfev));
    CHECK_FALSE(tables.metrics(m, 1 - 1e-6, 1e-8, &mt, &nfev));
}
