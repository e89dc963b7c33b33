// species.hpp (SpeciesIntegrator) and paths.hpp: the species ODE du/dt = u - phi
// against pred8 (independent bisection), the exact half-fill identity
// M1 = (pi/4) u0 in every scene, the autonomous-ODE time identity of the percolation
// scene, the bed integrals against a quadrature, and the failure reporting.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "scenes.hpp"
#include "drumseg/closure.hpp"
#include "drumseg/fill.hpp"
#include "drumseg/paths.hpp"
#include "drumseg/species.hpp"
#include "drumseg/status.hpp"
#include "reference.hpp"

using namespace drumseg;
using namespace drumseg::test_scenes;

namespace {

Mixture general_mixture() {
    Mixture m;
    m.g_aa = 0.8; m.g_ab = 1.7; m.g_ba = 0.6; m.g_bb = 1.2; m.c_a = 1.4; m.c_b = 0.9; m.p = 1.5; m.a = 2.5;
    return m;
}

OdeOptions options(Method m, double rtol = 1e-10, double atol = 1e-12) {
    OdeOptions o;
    o.stepper = m;
    o.rtol = rtol;
    o.atol = atol;
    return o;
}

const Method STEPPERS[] = {Method::rk8pd, Method::rkck, Method::rkf45, Method::rk4imp, Method::msbdf};
const std::vector<double> T_TARGETS = {0.0, 1e-4, 0.01, 0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 39.0};

}  // namespace

TEST_CASE("SpeciesIntegrator on the surface scene matches pred8 for every stepper", "[species]") {
    for (Method m : STEPPERS) {
        SpeciesIntegrator integ(options(m));
        for (double s : {3.0, 1.0 / 3.0}) {
            const Closure cl(surface(s));
            for (double u0 : {0.2, 0.5, 0.85}) {
                for (int side : {+1, -1}) {
                    std::vector<double> u(T_TARGETS.size(), -1.0);
                    const HalfResult r =
                        integ.integrate(cl, u0, side, T_TARGETS.data(), u.data(), u.size(), nullptr, 0.5, /*to_wall=*/true);
                    CAPTURE(method_name(m), s, u0, side, r.status);
                    REQUIRE(r.status == STATUS_OK);
                    CHECK(r.t_stop == T_WALL);
                    CHECK(r.nfev > 0);
                    // Global error in units of the local tolerance rtol u + atol: measured at
                    // 0.1 (rk8pd), 0.7 (rkck), 3 (rkf45), 12 (rk4imp) and ~180 (msbdf, whose
                    // global error runs two orders above its local tolerance; see the report).
                    const double factor = m == Method::msbdf ? 500.0 : m == Method::rk4imp ? 50.0 : 20.0;
                    for (std::size_t k = 0; k < u.size(); ++k) {
                        const double want = ref::pred8_u(s, u0, T_TARGETS[k]);
                        CAPTURE(T_TARGETS[k], u[k], want);
                        CHECK(std::fabs(u[k] - want) <= factor * (1e-10 * want + 1e-12));
                    }
                    // The end of the half: u -> 0 (s > 1) or 1 (s < 1).
                    CHECK(r.u_end == Approx(s > 1 ? 0.0 : 1.0).margin(1e-9));
                }
            }
        }
    }
}

TEST_CASE("implicit steppers on stiff surface scenes match pred8", "[species]") {
    // msbdf at s = 1e4 (the Jacobian 1 - s near u = 0), with a step count that shows it is
    // not stability-limited. rk4imp (Gauss, A- but not L-stable) pays ~1/s steps on
    // the decay, so it is checked at s = 300 for accuracy only.
    for (Method m : {Method::msbdf, Method::rk4imp}) {
        const double s = m == Method::msbdf ? 1e4 : 300.0;
        const Closure cl(surface(s));
        SpeciesIntegrator integ(options(m, 1e-9, 1e-12));
        const std::vector<double> t = {1e-5, 1e-4, 3e-4, 1e-3, 3e-3, 0.01, 0.03, 1.0};
        std::vector<double> u(t.size());
        const double u0 = 0.6;
        const HalfResult r = integ.integrate(cl, u0, +1, t.data(), u.data(), t.size(), nullptr, 0.5, /*to_wall=*/true);
        CAPTURE(method_name(m), s, r.status, r.nfev);
        REQUIRE(r.status == STATUS_OK);
        for (std::size_t k = 0; k < t.size(); ++k) {
            const double want = ref::pred8_u(s, u0, t[k]);
            CAPTURE(t[k], u[k], want);
            CHECK(std::fabs(u[k] - want) <= 500 * (1e-9 * want + 1e-12));
        }
        if (m == Method::msbdf) CHECK(r.nfev < 20000);
    }
}

TEST_CASE("half fill: M1 = (pi/4) u0 exactly, in every scene (u(0)/2 = int phi x dx)", "[species]") {
    const Fill half = make_fill(0.5);
    struct Scene {
        const char* name;
        Mixture m;
    };
    const Scene scenes[] = {{"surface s=3", surface(3.0)},   {"surface s=0.2", surface(0.2)},
                            {"percolation p=2", percolation(2.0)}, {"percolation p=-3", percolation(-3.0)},
                            {"size theta=0.3", size_scene(0.3)},  {"size theta=-0.4", size_scene(-0.4)},
                            {"size theta=0.8", size_scene(0.8)},  {"size theta=-0.8", size_scene(-0.8)},
                            {"general", general_mixture()},       {"identical", Mixture{}}};
    const double rtol = 1e-10;
    for (Method m : {Method::rk8pd, Method::rkck, Method::rk4imp, Method::msbdf}) {
        // GSL's msbdf has a global error 10^2 times its local tolerance (it does so on
        // y' = -y too): measured up to ~140 rtol here, so it gets its own bound.
        const double factor = m == Method::msbdf ? 300.0 : 10.0;
        SpeciesIntegrator integ(options(m, rtol, 1e-12));
        for (const Scene& sc : scenes) {
            const Closure cl(sc.m);
            for (double u0 : {0.1, 0.5, 0.8}) {
                const HalfResult r = integ.integrate(cl, u0, +1, nullptr, nullptr, 0, &half, u0, /*to_wall=*/true);
                CAPTURE(method_name(m), sc.name, u0, r.status, r.M1, M_PI / 4 * u0);
                REQUIRE(r.status == STATUS_OK);
                CHECK(r.t_stop == T_WALL);
                CHECK(std::fabs(r.M1 - M_PI / 4 * u0) <= factor * rtol * (M_PI / 4));
                CHECK(r.M2 >= 0.0);
            }
        }
    }
}

TEST_CASE("relabelling the species: size scene (theta, u0) and (-theta, 1-u0) give u' = 1 - u", "[species]") {
    // Swapping alpha and beta maps the size scene theta to -theta (g_ab <-> g_ba) and u to
    // 1 - u; the deposition half runs to the wall in both (MODEL.md section 2).
    const double rtol = 1e-10;
    SpeciesIntegrator integ(options(Method::rk8pd, rtol, 1e-12));
    const Fill half = make_fill(0.5);
    for (double th : {0.2, 0.5, 0.8})
        for (double u0 : {0.05, 0.5, 0.8}) {
            const Closure a(size_scene(th)), b(size_scene(-th));
            std::vector<double> ua(T_TARGETS.size()), ub(T_TARGETS.size());
            const HalfResult ra = integ.integrate(a, u0, +1, T_TARGETS.data(), ua.data(), ua.size(), &half, u0, /*to_wall=*/true);
            const HalfResult rb =
                integ.integrate(b, 1 - u0, +1, T_TARGETS.data(), ub.data(), ub.size(), &half, 1 - u0, /*to_wall=*/true);
            CAPTURE(th, u0, ra.status, ra.t_stop, rb.status, rb.t_stop);
            CHECK(ra.status == STATUS_OK);
            CHECK(rb.status == STATUS_OK);
            CHECK(rb.t_stop == T_WALL);
            for (std::size_t k = 0; k < T_TARGETS.size(); ++k) {
                CAPTURE(T_TARGETS[k], ua[k], ub[k]);
                CHECK(ub[k] == Approx(1.0 - ua[k]).margin(1e-8));
            }
            // Loading identity on both: M1 = (pi/4) u0 and (pi/4)(1 - u0).
            CHECK(std::fabs(ra.M1 - M_PI / 4 * u0) <= 10 * rtol);
            CHECK(std::fabs(rb.M1 - M_PI / 4 * (1 - u0)) <= 10 * rtol);
        }
}

TEST_CASE("percolation is autonomous: int_{u(t)}^{u0} du / (phi - u) = t", "[species]") {
    // phi - u = u (1-u) (e^{pu} - 1) / (u e^{pu} + 1 - u) for c_a = c_b.
    for (double p : {2.0, 8.0}) {
        const Closure cl(percolation(p));
        const std::vector<double> t = {0.3, 1.0, 5.0, 39.0};
        std::vector<double> u(t.size());
        SpeciesIntegrator integ(options(p > 5 ? Method::msbdf : Method::rk8pd, 1e-11, 1e-14));
        const double u0 = 0.5;
        const HalfResult r = integ.integrate(cl, u0, +1, t.data(), u.data(), t.size(), nullptr, 0.5, /*to_wall=*/true);
        REQUIRE(r.status == STATUS_OK);
        for (std::size_t k = 0; k < t.size(); ++k) {
            const double elapsed = ref::integrate(
                [p](double v) {
                    const double e = std::exp(p * v);
                    return (v * e + 1 - v) / (v * (1 - v) * std::expm1(p * v));
                },
                u[k], u0, 1e-13, 1e-12);
            CAPTURE(p, t[k], u[k], elapsed);
            // Sensitivity: dt = du / (phi - u), so an error du in u shows as du/(phi-u) in t.
            CHECK(elapsed == Approx(t[k]).epsilon(1e-7));
        }
        // Algebraic, not exponential, approach to 0: u ~ 1/(p t).
        CHECK(u.back() * p * t.back() == Approx(1.0).epsilon(0.15));
    }
}

TEST_CASE("bed integrals M1, M2 match a quadrature of pred8 at fills other than 1/2", "[species]") {
    const double s = 2.5, Phi = 0.4;
    const Closure cl(surface(s));
    for (double f : {0.25, 0.5, 0.75}) {
        const Fill fill = make_fill(f);
        for (double u0 : {0.3, 0.55}) {
            auto phi_of_t = [&](double t) { return ref::pred8_phi(s, ref::pred8_u(s, u0, t)); };
            auto w = [&](double t) {
                const double x = double(ref::x_of_t(t));
                return std::atan2(x, fill.cot_beta) * 0.5 * std::exp(-t);
            };
            const double M1 = ref::integrate_t([&](double t) { return phi_of_t(t) * w(t); }, 45.0, 1e-14, 1e-11);
            const double M2 = ref::integrate_t(
                [&](double t) {
                    const double d = phi_of_t(t) - Phi;
                    return d * d * w(t);
                },
                45.0, 1e-15, 1e-11);
            for (Method m : {Method::rk8pd, Method::msbdf, Method::closed_form}) {
                auto path = make_path(m, options(m, 1e-10, 1e-12));
                const HalfResult r = path->half(cl, u0, +1, nullptr, nullptr, 0, fill, Phi, BOTH_INTEGRALS);
                CAPTURE(f, u0, method_name(m), r.M1, M1, r.M2, M2);
                REQUIRE(r.status == STATUS_OK);
                CHECK(r.M1 == Approx(M1).epsilon(1e-8));
                CHECK(r.M2 == Approx(M2).epsilon(1e-7).margin(1e-12));
            }
        }
    }
}

TEST_CASE("closed-form path equals pred8 pointwise and its slope is u - phi", "[species]") {
    const double s = 7.0;
    const Closure cl(surface(s));
    auto path = make_path(Method::closed_form, options(Method::closed_form));
    std::vector<double> u(T_TARGETS.size());
    const HalfResult r =
        path->half(cl, 0.35, +1, T_TARGETS.data(), u.data(), u.size(), make_fill(0.5), 0.5, NO_INTEGRALS);
    REQUIRE(r.status == STATUS_OK);
    for (std::size_t k = 0; k < u.size(); ++k) {
        const double want = ref::pred8_u(s, 0.35, T_TARGETS[k]);
        CAPTURE(T_TARGETS[k], u[k], want);
        CHECK(u[k] == Approx(want).epsilon(1e-12).margin(1e-300));
        const double slope = path->slope(cl, T_TARGETS[k], want, +1);
        CHECK(slope == Approx(want - ref::pred8_phi(s, want)).epsilon(1e-12).margin(1e-300));
    }
}

TEST_CASE("SpeciesIntegrator is reusable: the same point twice gives the same answer", "[species]") {
    SpeciesIntegrator integ(options(Method::msbdf, 1e-9, 1e-11));
    const Fill fill = make_fill(0.3);
    const Closure a(surface(4.0)), b(size_scene(0.25));
    std::vector<double> u1(T_TARGETS.size()), u2(T_TARGETS.size()), junk(T_TARGETS.size());
    const HalfResult r1 = integ.integrate(a, 0.4, +1, T_TARGETS.data(), u1.data(), u1.size(), &fill, 0.4, /*to_wall=*/true);
    integ.integrate(b, 0.7, -1, T_TARGETS.data(), junk.data(), junk.size(), nullptr, 0.7, /*to_wall=*/true);
    const HalfResult r2 = integ.integrate(a, 0.4, +1, T_TARGETS.data(), u2.data(), u2.size(), &fill, 0.4, /*to_wall=*/true);
    REQUIRE(r1.status == STATUS_OK);
    REQUIRE(r2.status == STATUS_OK);
    CHECK(r1.M1 == r2.M1);
    CHECK(r1.M2 == r2.M2);
    CHECK(r1.nfev == r2.nfev);
    for (std::size_t k = 0; k < u1.size(); ++k) CHECK(u1[k] == u2[k]);
}

TEST_CASE("erosion half of the size scene: a closure break is reported, NaN past it", "[species]") {
    // MODEL.md section 2: on the erosion side the root collapses where a Q + q = 0.
    const Closure cl(size_scene(0.3));
    SpeciesIntegrator integ(options(Method::rk8pd, 1e-9, 1e-11));
    std::vector<double> u(T_TARGETS.size(), -1.0);
    const HalfResult r = integ.integrate(cl, 0.5, -1, T_TARGETS.data(), u.data(), u.size(), nullptr, 0.5, /*to_wall=*/true);
    CAPTURE(r.status, r.t_stop);
    REQUIRE(status_success(r.status));
    if (r.status > 0) {  // a model limit (closure break, profile leaving [0, 1]): NaN past it
        CHECK(r.t_stop < T_WALL);
        for (std::size_t k = 0; k < u.size(); ++k) {
            CAPTURE(T_TARGETS[k], u[k]);
            if (T_TARGETS[k] <= r.t_stop) {
                CHECK(u[k] >= 0.0);
                CHECK(u[k] <= 1.0);
            } else {
                CHECK(std::isnan(u[k]));
            }
        }
    } else {
        REQUIRE(r.status == STATUS_OK);
        for (double v : u) CHECK((v >= 0.0 && v <= 1.0));
    }
    // The deposition half of the same scene runs to the wall.
    const HalfResult d = integ.integrate(cl, 0.5, +1, T_TARGETS.data(), u.data(), u.size(), nullptr, 0.5, /*to_wall=*/true);
    CHECK(d.status == STATUS_OK);
    CHECK(d.t_stop == T_WALL);
}

TEST_CASE("an absurd step limit nmax = 1 returns STATUS_NMAX, not an abort", "[species]") {
    OdeOptions o = options(Method::rk8pd);
    o.nmax = 1;
    SpeciesIntegrator integ(o);
    const Closure cl(surface(3.0));
    std::vector<double> u(T_TARGETS.size(), -1.0);
    const Fill fill = make_fill(0.5);
    const HalfResult r = integ.integrate(cl, 0.5, +1, T_TARGETS.data(), u.data(), u.size(), &fill, 0.5, /*to_wall=*/true);
    CHECK(r.status == STATUS_NMAX);
    CHECK_FALSE(status_success(r.status));
    CHECK(r.t_stop < T_WALL);
    CHECK(u[0] == 0.5);  // t = 0 needs no step
    CHECK(std::isnan(u.back()));
}

TEST_CASE("hmin is honoured: a stiff surface scene on an explicit stepper stops with STATUS_HMIN", "[species]") {
    // s = 1e6: once u is small the Jacobian is 1 - s, so rk8pd is stability-limited to
    // steps of a few 1e-6; with hmin = 1e-4 or 1e-2 the driver must give up (STATUS_HMIN)
    // instead of creeping on until the step limit.
    const Closure cl(surface(1e6));
    for (double hmin : {1e-4, 0.01}) {
        OdeOptions o = options(Method::rk8pd, 1e-8, 1e-10);
        o.hmin = hmin;
        SpeciesIntegrator integ(o);
        std::vector<double> u(T_TARGETS.size());
        const HalfResult r = integ.integrate(cl, 0.5, +1, T_TARGETS.data(), u.data(), u.size(), nullptr, 0.5, /*to_wall=*/true);
        CAPTURE(hmin, r.status, r.nfev, r.t_stop);
        CHECK(r.status == STATUS_HMIN);
    }
}

TEST_CASE("SpeciesIntegrator rejects non-positive tolerances and a non-ODE method", "[species]") {
    CHECK_THROWS_AS(SpeciesIntegrator(options(Method::rk8pd, 0.0, 1e-8)), std::invalid_argument);
    CHECK_THROWS_AS(SpeciesIntegrator(options(Method::rk8pd, 1e-8, -1.0)), std::invalid_argument);
    CHECK_THROWS_AS(SpeciesIntegrator(options(Method::rk8pd, NAN, 1e-8)), std::invalid_argument);
    CHECK_THROWS_AS(SpeciesIntegrator(options(Method::closed_form)), std::invalid_argument);
    CHECK_THROWS_AS(SpeciesIntegrator(options(Method::automatic)), std::invalid_argument);
}
