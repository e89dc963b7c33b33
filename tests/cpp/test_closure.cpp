// closure.hpp: the two algebraic equations (A), (B) of MODEL.md section 2, the
// explicit equal-amplification phi, dphi/du, the x = 0 root, the validity band and
// the wall limit; every reference written here from the model, not from the code.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "scenes.hpp"
#include "drumseg/closure.hpp"
#include "reference.hpp"

using namespace drumseg;
using namespace drumseg::test_scenes;
using ld = long double;

namespace {


// Gamma_i / (vR) = a [F phi_i S_i - (1-F) c_i m_i u_i]  (e16), in long double.
struct Rates {
    ld Ga, Gb, scale;
};
Rates rates(const Mixture& m, double u, double phi, double F) {
    const ld U = u, PH = phi, FF = F;
    const ld Sa = m.g_aa * U + m.g_ab * (1 - U), Sb = m.g_bb * (1 - U) + m.g_ba * U;
    const ld ma = std::exp(ld(m.p) * U);
    const ld ga = FF * PH * Sa, ca = (1 - FF) * m.c_a * ma * U;
    const ld gb = FF * (1 - PH) * Sb, cb = (1 - FF) * m.c_b * (1 - U);
    Rates r;
    r.Ga = m.a * (ga - ca);
    r.Gb = m.a * (gb - cb);
    r.scale = m.a * (std::fabs(ga) + std::fabs(ca) + std::fabs(gb) + std::fabs(cb));
    return r;
}

// phi at x = 0 (q = 0): from (A) and (B) with F = P/(Q+P),
// phi = S_b G_a / (S_b G_a + S_a G_b), G_a = c_a m_a u, G_b = c_b (1-u).
double phi_at_x0(const Mixture& m, double u) {
    const ld U = u;
    const ld Sa = m.g_aa * U + m.g_ab * (1 - U), Sb = m.g_bb * (1 - U) + m.g_ba * U;
    const ld Ga = m.c_a * std::exp(ld(m.p) * U) * U, Gb = m.c_b * (1 - U);
    return double(Sb * Ga / (Sb * Ga + Sa * Gb));
}

// Equal amplification: logit(phi) = ln(c_a) + p u + ln u - ln(c_b) - ln(1-u).
ld logit_phi_equal(const Mixture& m, double u) {
    return std::log(ld(m.c_a)) + ld(m.p) * u + std::log(ld(u)) - std::log(ld(m.c_b)) - std::log1p(-ld(u));
}

const std::vector<Mixture>& general_mixtures() {
    static const std::vector<Mixture> mixes = [] {
        std::vector<Mixture> v;
        v.push_back(size_scene(0.3));
        v.push_back(size_scene(-0.2));
        Mixture a;
        a.g_aa = 0.8; a.g_ab = 1.7; a.g_ba = 0.6; a.g_bb = 1.2; a.c_a = 1.4; a.c_b = 0.9;
        v.push_back(a);
        Mixture b = a;
        b.p = 1.5; b.a = 2.5;
        v.push_back(b);
        Mixture c;
        c.g_aa = 2.0; c.g_ab = 0.5; c.g_ba = 1.1; c.g_bb = 0.7; c.c_a = 0.6; c.c_b = 1.3; c.p = -2.0; c.a = 0.7;
        v.push_back(c);
        return v;
    }();
    return mixes;
}

const double U_GRID[] = {0.003, 0.05, 0.2, 0.35, 0.5, 0.65, 0.8, 0.95, 0.997};
const double Q_GRID[] = {-0.9, -0.5, -0.2, -1e-3, 0.0, 1e-3, 0.1, 0.5, 1.0, 2.0, 5.0, 20.0, 100.0, 1e4};

}  // namespace

TEST_CASE("validate(Mixture) rejects non-positive or non-finite coefficients", "[closure]") {
    CHECK_NOTHROW(validate(Mixture{}));
    const double bad[] = {0.0, -1.0, NAN, HUGE_VAL};
    for (double v : bad) {
        CAPTURE(v);
        for (int k = 0; k < 7; ++k) {
            Mixture m;
            double* fields[] = {&m.g_aa, &m.g_ab, &m.g_ba, &m.g_bb, &m.c_a, &m.c_b, &m.a};
            *fields[k] = v;
            CAPTURE(k);
            CHECK_THROWS_AS(validate(m), std::invalid_argument);
            CHECK_THROWS_AS(Closure(m), std::invalid_argument);
        }
    }
    CHECK_THROWS_AS(validate(percolation(NAN)), std::invalid_argument);
    CHECK_THROWS_AS(validate(percolation(HUGE_VAL)), std::invalid_argument);
    CHECK_THROWS_AS(validate(percolation(-HUGE_VAL)), std::invalid_argument);
    CHECK_NOTHROW(validate(percolation(-5.0)));
    CHECK_NOTHROW(validate(percolation(0.0)));
}

TEST_CASE("scene classification: equal amplification and the surface closed form", "[closure]") {
    CHECK(Closure(surface(3.0)).equal_amplification());
    CHECK(Closure(surface(3.0)).surface_closed_form());
    CHECK(Closure(surface(3.0)).surface_ratio() == 3.0);
    CHECK(Closure(percolation(2.0)).equal_amplification());
    CHECK_FALSE(Closure(percolation(2.0)).surface_closed_form());
    CHECK_FALSE(Closure(size_scene(0.1)).equal_amplification());
    CHECK_FALSE(Closure(size_scene(0.1)).surface_closed_form());
    // g_aa = g_ba, g_ab = g_bb but not all equal: still equal amplification.
    Mixture m;
    m.g_aa = m.g_ba = 2.0;
    m.g_ab = m.g_bb = 0.5;
    CHECK(Closure(m).equal_amplification());
}

TEST_CASE("equal amplification: phi = c_a m u / (c_a m u + c_b (1-u)), also for p = 700 and p < 0", "[closure]") {
    const double ps[] = {-30.0, -3.0, 0.0, 0.5, 2.0, 20.0, 200.0, 700.0};
    const double cs[][2] = {{1.0, 1.0}, {3.0, 1.0}, {0.25, 2.0}, {1e3, 1e-2}};
    for (double p : ps)
        for (const auto& c : cs) {
            Mixture m;
            m.p = p;
            m.c_a = c[0];
            m.c_b = c[1];
            m.g_aa = m.g_ba = 1.3;
            m.g_ab = m.g_bb = 0.8;
            const Closure cl(m);
            REQUIRE(cl.equal_amplification());
            for (double u : U_GRID) {
                for (double q : {0.0, 0.4, -0.3, 7.0}) {
                    const ClosurePoint r = cl.at(u, q);
                    const ld lp = logit_phi_equal(m, u);
                    const ld want = ref::logistic(lp);
                    const ld want_1m = ref::logistic(-lp);
                    CAPTURE(p, c[0], c[1], u, q, r.phi, double(want));
                    REQUIRE(r.exists);
                    REQUIRE(std::isfinite(r.phi));
                    CHECK(std::fabs(r.phi - want) <= 1e-14 * want + 1e-300);
                    // ... and 1 - phi keeps its relative digits where phi is near 0 only;
                    // near 1 the double phi cannot, so compare it absolutely.
                    CHECK(std::fabs((1.0 - r.phi) - want_1m) <= 1e-14 * want_1m + 2.3e-16);
                    // dphi/du = phi (1-phi) (p + 1/u + 1/(1-u)) from the logit form.
                    const ld dwant = want * want_1m * (p + 1.0L / u + 1.0L / (1.0L - u));
                    CAPTURE(r.dphi_du, double(dwant));
                    REQUIRE(std::isfinite(r.dphi_du));
                    // Relative where phi is away from 1; near phi = 1 the double 1 - phi carries
                    // an absolute error ~1e-16, times d(c_a m u)/du / P ~ (1 + p u)/u: absolute
                    // there (the Jacobian 1 - dphi/du needs no more; see the report).
                    CHECK(std::fabs(r.dphi_du - dwant) <=
                          1e-12 * std::fabs(dwant) + 2.3e-16 * (1 + std::fabs(p) * u) / u);
                    REQUIRE(std::isfinite(r.F));
                }
            }
        }
}

TEST_CASE("identical species: phi = u and F = (1-q)/2", "[closure]") {
    const Closure cl{Mixture{}};
    for (double u : U_GRID)
        for (double q : Q_GRID) {
            const ClosurePoint r = cl.at(u, q);
            CAPTURE(u, q, r.phi, r.F);
            REQUIRE(r.exists);
            CHECK(r.phi == Approx(u).epsilon(1e-15));
            CHECK(r.dphi_du == Approx(1.0).epsilon(1e-13));
            CHECK(r.F == Approx((1.0 - q) / 2.0).epsilon(1e-14).margin(1e-15));
        }
}

TEST_CASE("general mixtures: phi and F satisfy (A) Gamma_a phi_b = Gamma_b phi_a and (B) sum = -q", "[closure]") {
    int checked = 0;
    for (const Mixture& m : general_mixtures()) {
        const Closure cl(m);
        REQUIRE_FALSE(cl.equal_amplification());
        for (double u : U_GRID)
            for (double q : Q_GRID) {
                const ClosurePoint r = cl.at(u, q);
                CAPTURE(m.g_aa, m.g_ab, m.g_ba, m.g_bb, m.c_a, m.c_b, m.p, m.a, u, q, r.exists, r.phi, r.F);
                if (q >= 0.0) CHECK(r.exists);  // deposition half: no break (MODEL.md section 2)
                if (!r.exists) continue;
                REQUIRE(r.phi >= 0.0);
                REQUIRE(r.phi <= 1.0);
                const Rates g = rates(m, u, r.phi, r.F);
                const ld resA = g.Ga * (1 - ld(r.phi)) - g.Gb * ld(r.phi);
                const ld resB = g.Ga + g.Gb + q;
                CAPTURE(double(resA), double(resB), double(g.scale));
                CHECK(std::fabs(resA) <= 1e-12 * g.scale);
                CHECK(std::fabs(resB) <= 1e-12 * (g.scale + std::fabs(q)));
                ++checked;
            }
    }
    CHECK(checked > 400);
}

TEST_CASE("general mixtures: at x = 0 phi = S_b G_a / (S_b G_a + S_a G_b)", "[closure]") {
    for (const Mixture& m : general_mixtures()) {
        const Closure cl(m);
        for (double u : U_GRID) {
            const ClosurePoint r = cl.at(u, 0.0);
            const double want = phi_at_x0(m, u);
            CAPTURE(m.g_ab, m.g_ba, m.p, u, r.phi, want);
            REQUIRE(r.exists);
            CHECK(r.phi == Approx(want).epsilon(1e-14));
            // and F = P/(Q+P) there: q = 0 in (B).
            const ld Sa = m.g_aa * u + m.g_ab * (1 - u), Sb = m.g_bb * (1 - u) + m.g_ba * u;
            const ld P = m.c_a * std::exp(ld(m.p) * u) * u + m.c_b * (1 - u);
            const ld Q = r.phi * Sa + (1 - r.phi) * Sb;
            CHECK(r.F == Approx(double(P / (Q + P))).epsilon(1e-14));
        }
    }
}

TEST_CASE("general mixtures: dphi/du equals a central difference at fixed q", "[closure]") {
    const double h = 1e-6;
    int checked = 0;
    for (const Mixture& m : general_mixtures()) {
        const Closure cl(m);
        for (double u : {0.05, 0.2, 0.35, 0.5, 0.65, 0.8, 0.95})
            for (double q : Q_GRID) {
                const ClosurePoint r = cl.at(u, q), rp = cl.at(u + h, q), rm = cl.at(u - h, q);
                if (!(r.exists && rp.exists && rm.exists)) continue;
                const double fd = (rp.phi - rm.phi) / (2 * h);
                CAPTURE(m.g_ab, m.g_ba, m.p, m.a, u, q, r.dphi_du, fd);
                REQUIRE(std::isfinite(r.dphi_du));
                CHECK(std::fabs(r.dphi_du - fd) <= 1e-6 * (std::fabs(fd) + 1e-3));
                ++checked;
            }
    }
    CHECK(checked > 300);
}

TEST_CASE("general mixtures: the root is continuous in q from x = 0 to the wall", "[closure]") {
    for (const Mixture& m : general_mixtures()) {
        const Closure cl(m);
        for (double u : {0.05, 0.5, 0.95}) {
            double prev = cl.at(u, 0.0).phi;
            // q from 1e-6 to 1e8 on a fine logarithmic grid (deposition half).
            for (double q = 1e-6; q < 1e8; q *= 1.02) {
                const ClosurePoint r = cl.at(u, q);
                CAPTURE(m.g_ab, m.g_ba, m.p, u, q, prev, r.phi);
                REQUIRE(r.exists);
                // |dphi/dq| is bounded by a small multiple of 1/q on this grid: a jump to
                // the other root of the quadratic is O(1).
                CHECK(std::fabs(r.phi - prev) < 0.05);
                prev = r.phi;
            }
            // q = +infinity is the limit x -> 1.
            const ClosurePoint wall = cl.at(u, HUGE_VAL);
            REQUIRE(wall.exists);
            CHECK(wall.phi == Approx(cl.at(u, 1e12).phi).epsilon(1e-9).margin(1e-12));
        }
    }
}

TEST_CASE("validity band: all coefficients 1 give 0 < F < 1 iff |x| < sqrt(2) - 1", "[closure]") {
    const Closure cl{Mixture{}};
    const double xb = std::sqrt(2.0) - 1.0;
    auto q_of = [](double x) { return 2 * x / (1 - x * x); };
    for (double u : {0.1, 0.5, 0.9}) {
        for (double x : {0.0, 0.1, 0.3, 0.4, xb * (1 - 1e-9)}) {
            for (double sx : {x, -x}) {
                const double F = cl.at(u, q_of(sx)).F;
                CAPTURE(u, sx, F);
                CHECK(F > 0.0);
                CHECK(F < 1.0);
            }
        }
        for (double x : {xb * (1 + 1e-9), 0.5, 0.9, 0.999}) {
            CAPTURE(u, x);
            CHECK(cl.at(u, q_of(x)).F < 0.0);   // deposition side: F -> 0 and below
            CHECK(cl.at(u, q_of(-x)).F > 1.0);  // erosion side: F past 1
        }
    }
}

TEST_CASE("wall_limit: 0 for a surface scene s > 1, 1 for s < 1, u for identical species", "[closure]") {
    const Closure rough(surface(3.0)), smooth(surface(1.0 / 3.0)), same{Mixture{}};
    for (double u : U_GRID) {
        CAPTURE(u);
        CHECK(rough.wall_limit(u) == 0.0);
        CHECK(smooth.wall_limit(u) == 1.0);
        CHECK(same.wall_limit(u) == Approx(u).epsilon(1e-14));
    }
    // Percolation with c_a = c_b: phi > u, u -> 0 at the wall (small grains in the core).
    const Closure perc(percolation(2.0));
    for (double u : U_GRID) CHECK(perc.wall_limit(u) == 0.0);
}

TEST_CASE("wall_limit finds an interior fixed point u* = ln(c_b/c_a)/p from either side", "[closure]") {
    // c_b - c_a e^{p u} = 0 at u* = 0.5 for c_a = 1, c_b = e, p = 2.
    Mixture m;
    m.c_a = 1.0;
    m.c_b = std::exp(1.0);
    m.p = 2.0;
    const Closure cl(m);
    const double ustar = std::log(m.c_b / m.c_a) / m.p;
    for (double u : {0.01, 0.2, 0.45, 0.55, 0.8, 0.99}) {
        CAPTURE(u, cl.wall_limit(u));
        CHECK(cl.wall_limit(u) == Approx(ustar).epsilon(1e-12));
    }
}

TEST_CASE("relabelling the species: (m, u) and (swapped m, 1 - u) give phi' = 1 - phi, F' = F", "[closure]") {
    // Swapping alpha and beta (p = 0) maps g_aa <-> g_bb, g_ab <-> g_ba, c_a <-> c_b;
    // (A) and (B) are unchanged, so phi_beta = 1 - phi_alpha and F are the same.
    int checked = 0;
    for (const Mixture& m : general_mixtures()) {
        if (m.p != 0.0) continue;
        Mixture w = m;
        w.g_aa = m.g_bb; w.g_bb = m.g_aa; w.g_ab = m.g_ba; w.g_ba = m.g_ab; w.c_a = m.c_b; w.c_b = m.c_a;
        const Closure cl(m), cw(w);
        for (double u : {0.0, 1e-12, 1e-6, 0.003, 0.2, 0.5, 0.8, 0.997, 1 - 1e-6, 1 - 1e-12, 1.0})
            for (double q : {0.0, 1e-6, 0.01, 0.3, 1.0, 3.0, 30.0, 1e3, 1e6, 1e12}) {
                const ClosurePoint r = cl.at(u, q), rw = cw.at(1.0 - u, q);
                CAPTURE(m.g_aa, m.g_ab, m.g_ba, m.g_bb, m.c_a, m.c_b, u, q, r.exists, rw.exists, r.phi, rw.phi);
                CHECK(r.exists);  // deposition half (q >= 0): no break, whatever u
                CHECK(rw.exists);
                if (!(r.exists && rw.exists)) continue;
                CHECK(rw.phi == Approx(1.0 - r.phi).margin(4e-16));
                CHECK(rw.F == Approx(r.F).epsilon(1e-12).margin(1e-15));
                ++checked;
            }
    }
    CHECK(checked > 0);
}

TEST_CASE("a pure layer deposits itself: u = 1 gives phi = 1, u = 0 gives phi = 0", "[closure]") {
    // At u = 1, G_b = c_b (1-u) = 0 and phi = 1 satisfies (A) for every F: the root
    // continuous from x = 0, where phi = S_b G_a / (S_b G_a + S_a G_b) = 1.
    for (const Mixture& m : general_mixtures()) {
        const Closure cl(m);
        for (double q : {0.0, 1e-6, 1e-3, 0.3, 1.0, 10.0, 1e4, 1e10, double(HUGE_VAL)}) {
            const ClosurePoint one = cl.at(1.0, q), zero = cl.at(0.0, q);
            CAPTURE(m.g_ab, m.g_ba, m.p, m.a, q, one.exists, one.phi, zero.exists, zero.phi);
            CHECK(one.exists);
            CHECK(one.phi == Approx(1.0).margin(4.5e-16));
            CHECK(zero.exists);
            CHECK(zero.phi == Approx(0.0).margin(1e-300));
        }
    }
}

TEST_CASE("a finite but huge q (|q| > 1e154) is the wall limit, not a break", "[closure]") {
    // q = 2x/(1-x^2) reaches 1e154 for t ~ 355 < 700, where q_of_t still returns a
    // finite q; the closure must not overflow in its discriminant there.
    for (const Mixture& m : general_mixtures()) {
        const Closure cl(m);
        for (double u : {0.05, 0.5, 0.95}) {
            const ClosurePoint wall = cl.at(u, HUGE_VAL);
            REQUIRE(wall.exists);
            for (double q : {1e100, 1e160, 1e200, 1e300}) {
                const ClosurePoint r = cl.at(u, q);
                CAPTURE(m.g_ab, m.g_ba, m.p, u, q, r.exists, r.phi, wall.phi);
                CHECK(r.exists);
                CHECK(r.phi == Approx(wall.phi).epsilon(1e-12).margin(1e-15));
            }
        }
    }
}
