// variance_table.hpp: the bed variance B(u0) of autonomous scenes from dB/du0 = g - B/g,
// against the surface scene's closed form (pred8 with its own bed quadrature, no ODE) on
// both sides of u_f = 0 and u_f = 1 and for a linear approach both stiff and slow; the
// metrics of VarianceTables against the closed forms; refusal where it cannot promise rtol.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "drumseg/batch.hpp"
#include "drumseg/status.hpp"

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
    w.asymmetry = false;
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
    // Not served: p < 0 (its layer), asymmetric closures, Phi next to the unstable fixed point
    // u = 1 (too stiff to beat the per-point ODE). The surface scene (p = 0) is served
    // (test_surface_map_table.cpp holds it to pred8).
    CHECK_FALSE(tables.metrics(percolation(-3.0), 0.3, 1e-8, &mt, &nfev));
    CHECK(tables.metrics(surface(3.0), 0.3, 1e-8, &mt, &nfev));
    CHECK_FALSE(tables.metrics(size_scene(0.1), 0.3, 1e-8, &mt, &nfev));
    CHECK_FALSE(tables.metrics(m, 1 - 1e-6, 1e-8, &mt, &nfev));
}

TEST_CASE("batch with variance tables: random percolation-like mixtures against the per-point ODE", "[variance_table]") {
    // Rows of 32 Phi values (Phi in (1e-6, 1 - 1e-6)) at random mixtures: c_a, c_b over six
    // decades (interior fixed points included), p log-uniform in (1e-3, 700). Every point
    // returns; tables on and off agree to the requested accuracy; on, the result does not
    // depend on the thread count.
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    auto log_uniform = [&](double lo, double hi) { return lo * std::pow(hi / lo, unit(rng)); };
    std::vector<double> g, ca, cb, p, a, Phi, fill;
    for (int row = 0; row < 24; ++row) {
        const double c_a = log_uniform(1e-3, 1e3), c_b = log_uniform(1e-3, 1e3), pp = log_uniform(1e-3, 700);
        for (int k = 0; k < 32; ++k) {
            const double f = (k + 0.5) / 32;
            g.push_back(1.0), ca.push_back(c_a), cb.push_back(c_b), p.push_back(pp), a.push_back(1.0);
            Phi.push_back(k == 0 ? 1e-6 : (k == 31 ? 1 - 1e-6 : f)), fill.push_back(0.5);
        }
    }
    const BatchParams P{g.data(), g.data(), g.data(), g.data(), ca.data(), cb.data(), p.data(), a.data(),
                        Phi.data(), fill.data(), g.size()};
    SolveOptions o;
    o.rtol = 1e-8;
    const std::vector<Output> outs = {Output::index, Output::phi_core, Output::phi_wall, Output::nfev};
    auto run = [&](bool tables, int workers) {
        std::vector<std::vector<double>> cols(outs.size(), std::vector<double>(P.n));
        std::vector<double*> ptrs;
        for (auto& c : cols) ptrs.push_back(c.data());
        std::vector<int> status(P.n);
        solve_batch(P, o, outs, ptrs.data(), status.data(), workers, tables);
        return std::make_pair(cols, status);
    };
    const auto on = run(true, 2), on1 = run(true, 1), off = run(false, 2);
    std::size_t served = 0, compared = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
        INFO("point " << i << ": c_a " << ca[i] << ", c_b " << cb[i] << ", p " << p[i] << ", Phi " << Phi[i]);
        CHECK(on.second[i] == on1.second[i]);
        for (std::size_t j = 0; j < outs.size(); ++j)
            CHECK((on.first[j][i] == on1.first[j][i] || (std::isnan(on.first[j][i]) && std::isnan(on1.first[j][i]))));
        if (off.second[i] != STATUS_OK) continue;
        REQUIRE(on.second[i] == STATUS_OK);
        ++compared;
        served += on.first[3][i] < 200;
        const double io = on.first[0][i], ip = off.first[0][i];
        CHECK(std::isfinite(io));
        CHECK(std::fabs(io - ip) <= 10 * o.rtol * ip + 1e-14);  // both paths within ~rtol (seen: 1.1e-8)
        // closed forms either way (for Phi > 1/2 the per-point path exchanges the labels: 1 - phi')
        CHECK(std::fabs(on.first[1][i] - off.first[1][i]) <= 1e-15);
        CHECK(std::fabs(on.first[2][i] - off.first[2][i]) <= 1e-12);
    }
    CHECK(compared > P.n / 2);
    CHECK(served > compared / 3);
}
