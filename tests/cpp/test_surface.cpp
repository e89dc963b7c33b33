// surface.hpp: the pred8 closed form u/(1-u)^s = C1 e^{-(s-1) t} in logit form, against the
// identity itself (long double) and an independent bisection; surface_integrals.hpp: its bed integrals.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "drumseg/fill.hpp"
#include "drumseg/surface.hpp"
#include "drumseg/surface_integrals.hpp"
#include "reference.hpp"

using namespace drumseg;
using ld = long double;

namespace {
const double S_GRID[] = {1e-6, 1e-3, 0.1, 0.5, 0.9, 1.0 - 1e-9, 1.0 + 1e-9, 1.1, 2.0, 3.0, 10.0, 1e3, 1e6};
const double T_GRID[] = {0.0, 1e-8, 1e-3, 0.1, 0.7, 1.0, 3.0, 10.0, 25.0, 40.0};
const double Y0_GRID[] = {-30.0, -5.0, -1.0, 0.0, 0.4, 2.0, 8.0, 30.0};
}  // namespace

TEST_CASE("surface_logit satisfies ln u - s ln(1-u) = ln C1 - (s-1) t", "[surface]") {
    for (double s : S_GRID)
        for (double y0 : Y0_GRID)
            for (double t : T_GRID) {
                int it = 0;
                const double y = surface_logit(s, y0, t, &it);
                CAPTURE(s, y0, t, y, it);
                REQUIRE(std::isfinite(y));
                const ld lhs = ref::pred8_lhs(s, y);
                const ld rhs = ref::pred8_lhs(s, y0) - (ld(s) - 1) * ld(t);
                // Relative to the size of the terms that make up the right-hand side.
                const ld scale = std::fabs(ref::pred8_lhs(s, y0)) + std::fabs((ld(s) - 1) * t) + 1;
                CAPTURE(double(lhs), double(rhs), double(scale));
                CHECK(std::fabs(lhs - rhs) <= 1e-13L * scale);
                CHECK(it >= 1);
                CHECK(it <= 100);
            }
}

TEST_CASE("surface_logit agrees with an independent bisection of pred8", "[surface]") {
    for (double s : S_GRID)
        for (double y0 : Y0_GRID)
            for (double t : T_GRID) {
                const double y = surface_logit(s, y0, t);
                const double want = ref::pred8_logit(s, y0, t);
                // d(lhs)/dy = 1 + (s-1) sigmoid(y): the unavoidable error of y is the rounding
                // of the right-hand side divided by that slope.
                const ld slope = 1 + (ld(s) - 1) * ref::logistic(want);
                const ld scale = std::fabs(ref::pred8_lhs(s, y0)) + std::fabs((ld(s) - 1) * t) + 1;
                CAPTURE(s, y0, t, y, want);
                CHECK(std::fabs(ld(y) - want) <= 1e-13L * scale / slope + 1e-14L * std::fabs(want));
            }
}

TEST_CASE("surface_logit: s = 1 returns u0 exactly, t = 0 returns u0", "[surface]") {
    for (double y0 : Y0_GRID)
        for (double t : T_GRID) {
            CAPTURE(y0, t);
            CHECK(surface_logit(1.0, y0, t) == y0);
        }
    for (double s : S_GRID)
        for (double y0 : Y0_GRID) {
            CAPTURE(s, y0);
            CHECK(surface_logit(s, y0, 0.0) == Approx(y0).epsilon(1e-13).margin(1e-13));
        }
}

TEST_CASE("surface_logit: the rougher species is depleted toward the wall, monotonically", "[surface]") {
    // s > 1: u decreases with t (rough alpha leaves the ends); s < 1: u increases.
    for (double s : {0.2, 5.0}) {
        double prev = surface_logit(s, 0.3, 0.0);
        for (double t = 0.05; t <= 40.0; t += 0.05) {
            const double y = surface_logit(s, 0.3, t);
            CAPTURE(s, t, prev, y);
            if (s > 1) CHECK(y < prev);
            else CHECK(y > prev);
            prev = y;
        }
    }
    // Exponential approach: ln u ~ -(s-1) t for s > 1 at large t.
    const double s = 4.0, y40 = surface_logit(s, 0.0, 40.0), y39 = surface_logit(s, 0.0, 39.0);
    CHECK(y40 - y39 == Approx(-(s - 1)).epsilon(1e-12));
    // s < 1: 1-u ~ e^{-(1/s - 1) t} (species beta with 1/s).
    const double sb = 0.25, z40 = surface_logit(sb, 0.0, 40.0), z39 = surface_logit(sb, 0.0, 39.0);
    CHECK(z40 - z39 == Approx(1.0 / sb - 1).epsilon(1e-12));
}

TEST_CASE("surface_logit: the reciprocal scene is the mirror image (species beta with 1/s)", "[surface]") {
    // Swapping the species maps s -> 1/s and logit u -> -logit u, so species beta obeys
    // ln u_b - (1/s) ln(1-u_b) = ln C1' - (1/s - 1) t on the same trajectory.
    for (double s : {0.01, 0.3, 3.0, 100.0})
        for (double y0 : {-3.0, 0.5, 4.0})
            for (double t : {0.2, 2.0, 20.0}) {
                const double y = surface_logit(s, y0, t);
                const double yb = -y, yb0 = -y0, sb = 1.0 / s;
                const ld lhs = ref::pred8_lhs(sb, yb), rhs = ref::pred8_lhs(sb, yb0) - (ld(sb) - 1) * t;
                const ld scale = std::fabs(ref::pred8_lhs(sb, yb0)) + std::fabs((ld(sb) - 1) * t) + 1;
                CAPTURE(s, y0, t, y);
                CHECK(std::fabs(lhs - rhs) <= 1e-12L * scale);
            }
}

namespace {
// M1 = int phi W e^{-t}/2 dt and M2 = int (phi - Phi)^2 W e^{-t}/2 dt over the deposition
// half, by quadrature in t of the bisection pred8 profile.
struct RefIntegrals {
    double M1, M2;
};
RefIntegrals ref_integrals(double s, double u0, const Fill& fill, double Phi) {
    auto w = [&](double t) { return std::atan2(double(ref::x_of_t(t)), fill.cot_beta) * 0.5 * std::exp(-t); };
    auto phi = [&](double t) { return ref::pred8_phi(s, ref::pred8_u(s, u0, t)); };
    const double M1 = ref::integrate_t([&](double t) { return phi(t) * w(t); }, 45.0, 1e-15, 1e-12);
    const double M2 = ref::integrate_t(
        [&](double t) {
            const double d = phi(t) - Phi;
            return d * d * w(t);
        },
        45.0, 1e-16, 1e-12);
    return {M1, M2};
}
struct Workspace {
    gsl_integration_workspace* ws = gsl_integration_workspace_alloc(1000);
    ~Workspace() { gsl_integration_workspace_free(ws); }
};
}  // namespace

TEST_CASE("surface_integrals: M1, M2 of the pred8 profile against a quadrature in t", "[surface]") {
    Workspace W;
    const double rtol = 1e-9;
    for (double s : {1.0 + 2e-4, 1.01, 3.0, 30.0, 0.7, 0.05})
        for (double f : {0.3, 0.75})
            for (double u0 : {0.2, 0.6}) {
                const Fill fill = make_fill(f);
                const double Phi = 0.45;
                const double y0 = std::log(u0) - std::log1p(-u0);
                const SurfaceIntegrals I = surface_integrals(s, y0, fill, Phi, true, true, rtol, W.ws, 1000);
                const RefIntegrals R = ref_integrals(s, u0, fill, Phi);
                CAPTURE(s, f, u0, I.status, I.M1, R.M1, I.M2, R.M2);
                REQUIRE(I.status == 0);
                CHECK(I.M1 == Approx(R.M1).epsilon(10 * rtol));
                CHECK(I.M2 == Approx(R.M2).epsilon(10 * rtol).margin(1e-14));
                // Only what is asked for: M1 alone gives the same M1.
                const SurfaceIntegrals J = surface_integrals(s, y0, fill, Phi, true, false, rtol, W.ws, 1000);
                CHECK(J.M1 == I.M1);
            }
}

TEST_CASE("surface_integrals: u0 so small that phi is below the tail cut everywhere", "[surface]") {
    // y0 = logit(u0) = -60 with s = 2: phi < 1e-25 on the whole half, so M1 ~ 0 and
    // M2 = Phi^2 int_0^1 W x dx = Phi^2 area_circ / 2 (the tail of the quadrature).
    Workspace W;
    for (double f : {0.5, 0.3}) {
        const Fill fill = make_fill(f);
        const double Phi = 0.5;
        for (double y0 : {-40.0, -60.0, -200.0}) {
            const SurfaceIntegrals I = surface_integrals(2.0, y0, fill, Phi, true, true, 1e-8, W.ws, 1000);
            CAPTURE(f, y0, I.status, I.M1, I.M2);
            CHECK(I.status == 0);
            CHECK(std::fabs(I.M1) <= 1e-15);
            CHECK(I.M2 == Approx(Phi * Phi * fill.area_circ / 2).epsilon(1e-10));
        }
        // The mirror case s < 1 with u0 -> 1: M1 = area_circ / 2, M2 = (1 - Phi)^2 area_circ / 2.
        const SurfaceIntegrals K = surface_integrals(0.5, 60.0, fill, Phi, true, true, 1e-8, W.ws, 1000);
        CAPTURE(K.M1, K.M2);
        CHECK(K.M1 == Approx(fill.area_circ / 2).epsilon(1e-10));
        CHECK(K.M2 == Approx((1 - Phi) * (1 - Phi) * fill.area_circ / 2).epsilon(1e-10));
    }
}
