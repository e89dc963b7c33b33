// phi_interpolant.hpp: the index of size/general mixtures (p = 0) of a half-filled drum as a
// Chebyshev interpolant in logit(Phi), served by solve_batch(phi_tables = true). Checked against
// an accurate per-point reference (rtol 1e-12 with the profile stops of the asymmetry grid,
// which keep the index's own integration error far below the tolerances tested here), over
// theta near +-1, gamma_c/gamma_a over three decades, Phi up to the interpolant's ends and
// beyond (served per point); other outputs bitwise those of the per-point path; results
// independent of the thread count and of how a map is cut into batches.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "drumseg/batch.hpp"
#include "drumseg/numerics.hpp"
#include "drumseg/phi_interpolant.hpp"
#include "drumseg/status.hpp"

using namespace drumseg;

namespace {

struct Columns {
    std::vector<double> g_aa, g_ab, g_ba, g_bb, c_a, c_b, p, a, Phi, fill;
    void add(const Mixture& m, double phi) {
        g_aa.push_back(m.g_aa), g_ab.push_back(m.g_ab), g_ba.push_back(m.g_ba), g_bb.push_back(m.g_bb);
        c_a.push_back(m.c_a), c_b.push_back(m.c_b), p.push_back(m.p), a.push_back(m.a);
        Phi.push_back(phi), fill.push_back(0.5);
    }
    BatchParams params(std::size_t from = 0, std::size_t to = std::size_t(-1)) const {
        to = std::min(to, g_aa.size());
        return {g_aa.data() + from, g_ab.data() + from, g_ba.data() + from, g_bb.data() + from,
                c_a.data() + from,  c_b.data() + from,  p.data() + from,    a.data() + from,
                Phi.data() + from,  fill.data() + from, to - from};
    }
};

Mixture size_mixture(double theta, double gc_over_ga, double ga = 1.0) {
    return Mixture{ga, ga * (1 + theta), ga * (1 - theta), ga, gc_over_ga * ga, gc_over_ga * ga, 0.0, 1.0};
}

const std::vector<Output> OUTS = {Output::index, Output::lacey, Output::phi_core, Output::phi_wall, Output::u0,
                                  Output::nfev};

struct Result {
    std::vector<std::vector<double>> out;
    std::vector<int> status;
};

Result run(const Columns& c, double rtol, bool phi_tables, int workers, std::size_t from = 0,
           std::size_t to = std::size_t(-1)) {
    const BatchParams P = c.params(from, to);
    Result r;
    r.out.assign(OUTS.size(), std::vector<double>(P.n));
    std::vector<double*> ptrs;
    for (auto& o : r.out) ptrs.push_back(o.data());
    r.status.assign(P.n, 0);
    SolveOptions opt;
    opt.rtol = rtol;
    solve_batch(P, opt, OUTS, ptrs.data(), r.status.data(), workers, false, BatchControl{}, phi_tables);
    return r;
}

// The accurate index: rtol 1e-12 with 96 profile stops on the deposition half (t from 1e-8
// to 36, as the asymmetry metric's grid), which keep the steps short enough for the bed
// integral to meet the tolerance (without stops the per-point index errs by up to ~400 rtol
// where the index is small, bench/README_map.md).
double reference_index(const Mixture& m, double Phi) {
    SolveOptions o;
    o.rtol = 1e-12;
    Wants w;
    w.asymmetry = false;
    std::vector<double> x;
    for (int k = 0; k < 96; ++k) x.push_back(abs_x_of_t(1e-8 * std::pow(36.0 / 1e-8, k / 95.0)));
    const Solution s = solve(m, Phi, 0.5, nullptr, x, o, w);
    REQUIRE(s.status == STATUS_OK);
    return s.metrics.index;
}

bool same_bits(double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; }

}  // namespace

TEST_CASE("phi interpolant: index within rtol of an accurate reference, extremes included", "[phi_interpolant]") {
    std::mt19937_64 rng(20261216);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    // theta near 0 and near +-1, gamma_c/gamma_a from 0.5 to 300 (below ~0.4 the deposition
    // profile leaves [0, 1] for large theta: status 3, tested below), a general mixture.
    std::vector<Mixture> mixtures = {size_mixture(0.01, 1.0),   size_mixture(-0.05, 10.0), size_mixture(0.5, 1.0),
                                     size_mixture(-0.97, 2.0),  size_mixture(0.99, 300.0), size_mixture(0.3, 0.5, 7.0),
                                     Mixture{2.0, 0.5, 1.5, 1.0, 3.0, 2.0, 0.0, 1.5},
                                     Mixture{1.0, 1.4, 0.6, 1.0, 2.0, 2.0, 1.5, 1.0},   // general, p = 1.5
                                     Mixture{1.0, 1.3, 0.8, 1.1, 0.6, 1.0, 0.5, 1.0}};  // p = 0.5, stable interior u*
    int served = 0, checked = 0;
    for (double rtol : {1e-6, 1e-8, 1e-10}) {
        Columns c;
        for (const Mixture& m : mixtures) {
            // Phi log-uniform towards both ends, up to |logit Phi| = 9 (beyond L = 7: per point).
            for (int k = 0; k < 6; ++k) c.add(m, sigmoid(18.0 * (unit(rng) - 0.5)));
            c.add(m, sigmoid(PhiInterpolant::L));  // the interpolant's ends themselves
            c.add(m, sigmoid(-PhiInterpolant::L));
        }
        const Result r = run(c, rtol, true, 2);
        for (std::size_t i = 0; i < c.Phi.size(); ++i) {
            const Mixture m{c.g_aa[i], c.g_ab[i], c.g_ba[i], c.g_bb[i], c.c_a[i], c.c_b[i], c.p[i], c.a[i]};
            REQUIRE(r.status[i] == STATUS_OK);
            const bool by_table = r.out[5][i] == 0.0;
            const double ref = reference_index(m, c.Phi[i]);
            INFO("rtol " << rtol << " mixture g_ab " << m.g_ab << " c " << m.c_a << " Phi " << c.Phi[i] << " index "
                         << r.out[0][i] << " ref " << ref << " by table " << by_table);
            if (by_table) {
                ++served;
                CHECK(std::fabs(r.out[0][i] - ref) <= rtol * ref);
                CHECK(std::fabs(logit(c.Phi[i])) <= PhiInterpolant::L);
            }
            ++checked;
        }
    }
    INFO("served " << served << " of " << checked);
    CHECK(served >= checked * 2 / 3);
}

TEST_CASE("phi interpolant: other outputs are the per-point path's, statuses too", "[phi_interpolant]") {
    Columns c;
    // (the fourth: p = 0.5 with a single stable interior fixed point at the wall, phi_wall 0.586)
    for (const Mixture& m : {size_mixture(0.4, 3.0), size_mixture(-0.8, 1.0), Mixture{1.0, 1.3, 0.8, 1.1, 0.6, 1.0, 0.5, 1.0},
                             size_mixture(0.5, 0.3)})
        for (int k = 0; k < 9; ++k) c.add(m, 0.02 + 0.12 * k);
    const Result fast = run(c, 1e-8, true, 1), slow = run(c, 1e-8, false, 1);
    for (std::size_t i = 0; i < c.Phi.size(); ++i) {
        INFO("point " << i << " Phi " << c.Phi[i] << " status " << slow.status[i]);
        CHECK(fast.status[i] == slow.status[i]);
        if (slow.status[i] != STATUS_OK) continue;
        for (std::size_t j : {2u, 3u, 4u}) CHECK(same_bits(fast.out[j][i], slow.out[j][i]));  // phi_core, phi_wall, u0
        CHECK(fast.out[1][i] == 1.0 - fast.out[0][i] * fast.out[0][i]);                     // lacey
    }
    // gamma_c/gamma_a = 0.3, theta = 0.5: the profile leaves [0, 1] on the deposition half at
    // every Phi (no bed: -9): no interpolant, the points keep the per-point path's status.
    CHECK(slow.status.back() == STATUS_BED_UNDEFINED);
}

TEST_CASE("phi interpolant: results do not depend on threads or on how a map is cut", "[phi_interpolant]") {
    Columns c;
    for (double theta : {-0.6, 0.2, 0.9})
        for (int k = 0; k < 40; ++k) c.add(size_mixture(theta, 2.0), 0.001 + 0.998 * k / 39.0);
    const Result one = run(c, 1e-8, true, 1), two = run(c, 1e-8, true, 2);
    // the same points in three uneven batches, each cutting a mixture's run
    Result cut;
    for (auto [a, b] : {std::pair<std::size_t, std::size_t>{0, 17}, {17, 61}, {61, c.Phi.size()}}) {
        const Result part = run(c, 1e-8, true, 2, a, b);
        cut.status.insert(cut.status.end(), part.status.begin(), part.status.end());
        if (cut.out.empty()) cut.out.resize(OUTS.size());
        for (std::size_t j = 0; j < OUTS.size(); ++j) cut.out[j].insert(cut.out[j].end(), part.out[j].begin(), part.out[j].end());
    }
    int served = 0;
    for (std::size_t i = 0; i < c.Phi.size(); ++i) {
        INFO("point " << i);
        REQUIRE(one.status[i] == STATUS_OK);
        CHECK(two.status[i] == one.status[i]);
        CHECK(cut.status[i] == one.status[i]);
        for (std::size_t j = 0; j < OUTS.size(); ++j) {
            CHECK(same_bits(two.out[j][i], one.out[j][i]));
            CHECK(same_bits(cut.out[j][i], one.out[j][i]));
        }
        served += one.out[5][i] == 0.0;
    }
    CHECK(served >= 100);
}

TEST_CASE("phi interpolant: applies only where phi_wall is a closed form of Phi", "[phi_interpolant]") {
    CHECK(phi_interpolant_applies(Closure(size_mixture(0.3, 1.0))));
    CHECK_FALSE(phi_interpolant_applies(Closure(Mixture{})));                           // identical
    CHECK_FALSE(phi_interpolant_applies(Closure(Mixture{1, 1, 1, 1, 2, 1, 0, 1})));     // surface
    CHECK(phi_interpolant_applies(Closure(Mixture{1, 1.3, 0.7, 1, 1, 1, 0.5, 1})));  // h < 0 on [0, 1]
    // general, p = 0, an interior fixed point u* = 1/2 of the wall's closure: stable (the wall
    // limit is u* from both sides) applies, unstable (0 below, 1 above) does not
    const Closure stable(Mixture{2, 1, 1, 1, 2, 2.5, 0, 1}), unstable(Mixture{1, 1, 2, 1, 2.5, 2, 0, 1});
    CHECK(stable.wall_limit(0.4) == stable.wall_limit(0.6));
    CHECK(unstable.wall_limit(0.4) != unstable.wall_limit(0.6));
    CHECK(phi_interpolant_applies(stable));
    CHECK_FALSE(phi_interpolant_applies(unstable));
    // p != 0 with an interior root of h = c_b - D - c_a e^{pu}: applies when it is stable (the
    // wall limit the same from both sides; the bench's general mixture at c_a = 0.6), not when
    // it is unstable (0 below, 1 above)
    const Closure stable_p(Mixture{1.0, 1.3, 0.8, 1.1, 0.6, 1.0, 0.5, 1.0});
    const Closure unstable_p(Mixture{1.0, 1.3, 0.8, 1.0, 0.8, 1.0, -0.5, 1.0});
    CHECK(stable_p.wall_limit(0.1) == Approx(stable_p.wall_limit(0.9)).epsilon(1e-14));
    CHECK(stable_p.wall_limit(0.1) > 0.01);
    CHECK(unstable_p.wall_limit(0.1) != unstable_p.wall_limit(0.9));
    CHECK(phi_interpolant_applies(stable_p));
    CHECK_FALSE(phi_interpolant_applies(unstable_p));
}
