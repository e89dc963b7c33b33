// Randomized test of the batch entry over wide parameter ranges (issue: extremes):
// every point returns (no abort, no hang), outputs are physical or NaN with a status
// that says why, the thread count does not change a bit, and a batch point equals solve().
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <map>
#include <random>
#include <vector>

#include "drumseg/batch.hpp"
#include "drumseg/status.hpp"

using namespace drumseg;

namespace {

struct Columns {
    std::vector<double> g_aa, g_ab, g_ba, g_bb, c_a, c_b, p, a, Phi, fill;
    BatchParams params() const {
        return {g_aa.data(), g_ab.data(), g_ba.data(), g_bb.data(), c_a.data(), c_b.data(),
                p.data(),    a.data(),    Phi.data(),  fill.data(), g_aa.size()};
    }
};

// Surface, size, percolation and general points, coefficients over six decades.
Columns random_columns(std::size_t n, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    auto log_uniform = [&](double lo, double hi) { return lo * std::pow(hi / lo, unit(rng)); };
    Columns c;
    for (std::size_t i = 0; i < n; ++i) {
        const int scene = static_cast<int>(i % 4);
        const double g = log_uniform(1e-3, 1e3), gc = log_uniform(1e-3, 1e3);
        double gaa = g, gab = g, gba = g, gbb = g, ca = gc, cb = gc, p = 0.0;
        if (scene == 0) ca = gc * log_uniform(1e-6, 1e6);
        if (scene == 1) {
            const double th = (unit(rng) < 0.5 ? -1 : 1) * log_uniform(1e-9, 0.9);
            gab = g * (1 + th);
            gba = g * (1 - th);
        }
        if (scene == 2) p = (unit(rng) < 0.8 ? 1 : -1) * log_uniform(1e-3, 700);
        if (scene == 3) {
            gaa = log_uniform(1e-3, 1e3), gab = log_uniform(1e-3, 1e3), gba = log_uniform(1e-3, 1e3);
            gbb = log_uniform(1e-3, 1e3), ca = log_uniform(1e-3, 1e3), cb = log_uniform(1e-3, 1e3);
            p = 4 * (unit(rng) - 0.5);
        }
        c.g_aa.push_back(gaa), c.g_ab.push_back(gab), c.g_ba.push_back(gba), c.g_bb.push_back(gbb);
        c.c_a.push_back(ca), c.c_b.push_back(cb), c.p.push_back(p), c.a.push_back(log_uniform(0.1, 10));
        double Phi = log_uniform(1e-9, 0.5);
        if (unit(rng) < 0.5) Phi = 1.0 - Phi;
        c.Phi.push_back(Phi);
        c.fill.push_back(unit(rng) < 0.3 ? 0.5 : 1e-3 + (1 - 2e-3) * unit(rng));
    }
    return c;
}

const std::vector<Output> OUTPUTS = {Output::u0,       Output::index,     Output::phi_core,
                                     Output::phi_wall, Output::asymmetry, Output::loading_residual};

std::vector<std::vector<double>> run(const Columns& c, int workers, std::vector<int>& status) {
    const std::size_t n = c.g_aa.size();
    std::vector<std::vector<double>> out(OUTPUTS.size(), std::vector<double>(n));
    std::vector<double*> ptrs;
    for (auto& o : out) ptrs.push_back(o.data());
    status.assign(n, 0);
    SolveOptions opt;
    opt.rtol = 1e-6;
    opt.nmax = 20000;  // keeps the slowest points bounded
    solve_batch(c.params(), opt, OUTPUTS, ptrs.data(), status.data(), workers);
    return out;
}

}  // namespace

TEST_CASE("batch over wide random parameters: physical or flagged, thread-independent", "[batch][random]") {
    const Columns c = random_columns(96, 20261212);
    std::vector<int> s1, s2;
    const auto one = run(c, 1, s1);
    const auto two = run(c, 2, s2);
    REQUIRE(s1 == s2);
    for (std::size_t j = 0; j < OUTPUTS.size(); ++j)
        for (std::size_t i = 0; i < s1.size(); ++i) {
            CAPTURE(j, i);
            REQUIRE(std::memcmp(&one[j][i], &two[j][i], sizeof(double)) == 0);  // bitwise, NaN included
        }
    std::map<int, int> outcomes;
    for (std::size_t i = 0; i < s1.size(); ++i) {
        CAPTURE(i, s1[i], c.g_aa[i], c.g_ab[i], c.g_ba[i], c.g_bb[i], c.c_a[i], c.c_b[i], c.p[i], c.a[i], c.Phi[i],
                c.fill[i]);
        ++outcomes[s1[i]];
        const double u0 = one[0][i], index = one[1][i], core = one[2][i], wall = one[3][i];
        if (s1[i] < 0) {
            if (s1[i] != STATUS_BED_UNDEFINED)  // which extremes fail: shown, not hidden
                WARN("status " << s1[i] << " at g = " << c.g_aa[i] << ", " << c.g_ab[i] << ", " << c.g_ba[i] << ", "
                               << c.g_bb[i] << " c = " << c.c_a[i] << ", " << c.c_b[i] << " p = " << c.p[i]
                               << " a = " << c.a[i] << " Phi = " << c.Phi[i] << " fill = " << c.fill[i]);
            REQUIRE(std::isnan(index));  // a failed solve is NaN and says so
            continue;
        }
        // A success carries its metrics (a model limit on the deposition half is -9, a failure);
        // status 1-3 describe the erosion half only.
        REQUIRE(std::isfinite(index));
        REQUIRE(std::isfinite(one[5][i]));
        REQUIRE(u0 >= 0.0);
        REQUIRE(u0 <= 1.0);
        REQUIRE(index >= 0.0);
        REQUIRE(index <= 1.0 + 1e-6);
        REQUIRE(core >= 0.0);
        REQUIRE(core <= 1.0);
        REQUIRE(wall >= 0.0);
        REQUIRE(wall <= 1.0);
        if (c.g_aa[i] == c.g_ba[i] && c.g_ab[i] == c.g_bb[i]) REQUIRE(one[4][i] == 0.0);
    }
    // Numerical failures (status < 0, not the model limit -9) must stay rare even at these extremes.
    int failed = 0;
    for (const auto& kv : outcomes) {
        if (kv.first < 0 && kv.first != STATUS_BED_UNDEFINED) failed += kv.second;
        WARN("status " << kv.first << ": " << kv.second << " points");
    }
    CHECK(failed <= 8);
}

TEST_CASE("a random batch point equals solve() of the same point", "[batch][random]") {
    const Columns c = random_columns(12, 7);
    std::vector<int> status;
    const auto out = run(c, 2, status);
    SolveOptions opt;
    opt.rtol = 1e-6;
    opt.nmax = 20000;
    Wants wants;
    for (std::size_t i = 0; i < status.size(); ++i) {
        const Mixture m{c.g_aa[i], c.g_ab[i], c.g_ba[i], c.g_bb[i], c.c_a[i], c.c_b[i], c.p[i], c.a[i]};
        const Solution s = solve(m, c.Phi[i], c.fill[i], nullptr, {}, opt, wants);
        CAPTURE(i);
        REQUIRE(s.status == status[i]);
        if (s.status != STATUS_OK) continue;
        REQUIRE(s.metrics.u0 == out[0][i]);
        REQUIRE(s.metrics.index == out[1][i]);
    }
}
