// velocity.hpp: the corrected pred4 closed form, its lam -> 0 and lam -> infinity
// limits, the ODE d(v^2)/dx = 2 C - 2 lam v^2 against it, and validate(Flow).
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "drumseg/status.hpp"
#include "drumseg/velocity.hpp"

using namespace drumseg;
using ld = long double;

namespace {
std::vector<double> x_grid() {
    std::vector<double> x;
    for (double v : {-0.99, -0.9, -0.7, -0.5, -0.2, 0.0, 0.1, 0.4, 0.6, 0.8, 0.95, 0.999}) x.push_back(v);
    return x;
}
}  // namespace

TEST_CASE("velocity_closed_form: v^2 = (C/lam)(1 - exp(-2 lam (1+x)))", "[velocity]") {
    for (double C : {0.05, 1.0, 7.5})
        for (double lam : {1e-3, 0.1, 1.0, 4.0, 30.0})
            for (double x : {-0.999, -0.5, 0.0, 0.3, 0.99}) {
                const ld v2 = ld(C) / lam * (1 - std::exp(-2 * ld(lam) * (1 + ld(x))));
                CAPTURE(C, lam, x);
                CHECK(velocity_closed_form(C, lam, x) == Approx(double(std::sqrt(v2))).epsilon(1e-14));
            }
    CHECK(velocity_closed_form(1.0, 0.5, -1.0) == 0.0);
}

TEST_CASE("velocity_closed_form: lam -> 0 is the series 2 C (1+x)(1 - lam (1+x) + ...)", "[velocity]") {
    for (double C : {0.2, 3.0})
        for (double x : {-0.9, 0.0, 0.8}) {
            const double X = 1 + x;
            CHECK(velocity_closed_form(C, 0.0, x) == Approx(std::sqrt(2 * C * X)).epsilon(1e-15));
            for (double lam : {1e-300, 1e-16, 1e-10, 1e-6}) {
                // v^2 = 2 C X [1 - lam X + (2/3) lam^2 X^2 - (1/3) lam^3 X^3 + ...]
                const ld L = ld(lam) * X;
                const ld v2 = 2 * ld(C) * X * (1 - L + 2 * L * L / 3 - L * L * L / 3);
                CAPTURE(C, x, lam);
                CHECK(velocity_closed_form(C, lam, x) == Approx(double(std::sqrt(v2))).epsilon(1e-15));
            }
        }
}

TEST_CASE("velocity_closed_form: large lam gives the terminal speed sqrt(C/lam)", "[velocity]") {
    for (double lam : {1e3, 1e6, 1e12})
        for (double x : {-0.9, 0.0, 0.9}) {
            CAPTURE(lam, x);
            CHECK(velocity_closed_form(2.0, lam, x) == Approx(std::sqrt(2.0 / lam)).epsilon(1e-15));
        }
}

TEST_CASE("layer_content R = (1 - x^2) / (2 v)", "[velocity]") {
    for (double x : {-0.9, 0.0, 0.5, 1.0 - 1e-12}) {
        const double v = 0.7;
        const ld want = (1 - ld(x) * ld(x)) / (2 * ld(v));
        CHECK(layer_content(v, x) == Approx(double(want)).epsilon(1e-12));
    }
}

TEST_CASE("velocity_ode with constant composition matches the closed form, stiff branch too", "[velocity]") {
    const std::vector<double> xs = x_grid();
    for (double lam : {0.0, 0.3, 2.0, 20.0, 80.0, 400.0}) {
        Flow flow;
        flow.lam = lam;
        flow.theta_a = 0.9;  // composition dependent: the ODE path ...
        flow.theta_b = 0.5;
        flow.mu_a = 0.2;
        flow.mu_b = 0.4;
        REQUIRE_NOTHROW(validate(flow));
        const double u = 0.3;  // ... but u(x) is constant, so C is too
        const double C = flow.g * (std::sin(0.9 * u + 0.5 * (1 - u)) - (0.2 * u + 0.4 * (1 - u)) *
                                                                            std::cos(0.9 * u + 0.5 * (1 - u)));
        REQUIRE(flow.C(u) == Approx(C).epsilon(1e-15));
        std::vector<double> v(xs.size(), -1.0);
        std::size_t nfev = 0;
        const int status = velocity_ode(flow, [u](double) { return u; }, xs.data(), v.data(), xs.size(), 1e-10,
                                        &nfev);
        REQUIRE(status == STATUS_OK);
        CHECK(nfev > 0);
        const double scale = C / std::fmax(1.0, lam);
        for (std::size_t k = 0; k < xs.size(); ++k) {
            const double want = velocity_closed_form(C, lam, xs[k]);
            CAPTURE(lam, xs[k], v[k], want);
            CHECK(std::fabs(v[k] * v[k] - want * want) <= 1e-8 * (want * want) + 1e-8 * scale);
        }
    }
}

TEST_CASE("velocity_ode with a varying composition: v^2 = 2 int C(u) e^{-2 lam (x - s)} ds", "[velocity]") {
    Flow flow;
    flow.theta_a = 0.8;
    flow.theta_b = 0.55;
    flow.mu_a = 0.1;
    flow.mu_b = 0.35;
    auto u_of_x = [](double x) { return 0.5 + 0.4 * std::sin(2 * x); };
    for (double lam : {0.0, 1.5}) {
        flow.lam = lam;
        const std::vector<double> xs = x_grid();
        std::vector<double> v(xs.size());
        REQUIRE(velocity_ode(flow, u_of_x, xs.data(), v.data(), xs.size(), 1e-11, nullptr) == STATUS_OK);
        for (std::size_t k = 0; k < xs.size(); ++k) {
            // Composite Simpson on [-1, x] with 4000 panels (integrand smooth).
            const int N = 4000;
            const double a = -1.0, b = xs[k], h = (b - a) / N;
            ld sum = 0;
            for (int j = 0; j <= N; ++j) {
                const double s = a + j * h;
                const double w = (j == 0 || j == N) ? 1 : (j % 2 ? 4 : 2);
                const double us = u_of_x(s);
                const double th = 0.8 * us + 0.55 * (1 - us), mu = 0.1 * us + 0.35 * (1 - us);
                sum += w * 2 * (std::sin(th) - mu * std::cos(th)) * std::exp(-2 * lam * (b - s));
            }
            const double v2 = double(sum * h / 3);
            CAPTURE(lam, xs[k], v[k] * v[k], v2);
            CHECK(v[k] * v[k] == Approx(v2).epsilon(1e-8).margin(1e-10));
        }
    }
}

TEST_CASE("velocity_ode reports a failed status, not an abort, when u(x) is not finite", "[velocity]") {
    Flow flow;
    const std::vector<double> xs = {-0.5, 0.0, 0.5};
    std::vector<double> v(3);
    const int status = velocity_ode(flow, [](double x) { return x > -0.2 ? NAN : 0.5; }, xs.data(), v.data(), 3,
                                    1e-8, nullptr);
    CHECK(status == STATUS_VELOCITY_FAILED);
    CHECK(std::isfinite(v[0]));
    CHECK(std::isnan(v[1]));
    CHECK(std::isnan(v[2]));
}

TEST_CASE("validate(Flow): the layer must flow, tan(theta) > mu at every composition", "[velocity]") {
    Flow ok;
    CHECK_NOTHROW(validate(ok));
    for (double th : {0.3, 0.6, 1.2}) {
        Flow f;
        f.theta_a = f.theta_b = th;
        f.mu_a = f.mu_b = std::tan(th) * (1 + 1e-9);
        CAPTURE(th);
        CHECK_THROWS_AS(validate(f), std::invalid_argument);
        f.mu_a = f.mu_b = 2 * std::tan(th);
        CHECK_THROWS_AS(validate(f), std::invalid_argument);
        f.mu_a = f.mu_b = std::tan(th) * (1 - 1e-9);
        CHECK_NOTHROW(validate(f));
    }
    // Only one species fails to flow: still rejected.
    Flow one;
    one.theta_a = 0.2;
    one.mu_a = 0.5;
    CHECK_THROWS_AS(validate(one), std::invalid_argument);
    // Out-of-range parameters.
    auto bad = [](auto set) {
        Flow f;
        set(f);
        return f;
    };
    CHECK_THROWS_AS(validate(bad([](Flow& f) { f.g = 0; })), std::invalid_argument);
    CHECK_THROWS_AS(validate(bad([](Flow& f) { f.g = NAN; })), std::invalid_argument);
    CHECK_THROWS_AS(validate(bad([](Flow& f) { f.theta_a = 0; })), std::invalid_argument);
    CHECK_THROWS_AS(validate(bad([](Flow& f) { f.theta_b = M_PI / 2; })), std::invalid_argument);
    CHECK_THROWS_AS(validate(bad([](Flow& f) { f.mu_b = -0.1; })), std::invalid_argument);
    CHECK_THROWS_AS(validate(bad([](Flow& f) { f.lam = -1; })), std::invalid_argument);
    CHECK_THROWS_AS(validate(bad([](Flow& f) { f.lam = HUGE_VAL; })), std::invalid_argument);
    CHECK_NOTHROW(validate(bad([](Flow& f) { f.mu_a = f.mu_b = 0; })));
}

TEST_CASE("validate(Flow): a mixture whose C(u) dips below zero between the ends is rejected", "[velocity]") {
    // theta(u) linear, mu(u) the tangent line of tan(theta(u)) at u* plus eps: then
    // tan(theta) - mu = (convex function >= 0, zero at u*) - eps is negative only on a
    // narrow interval around u* = 0.5025, between two points of a 1/200 grid.
    const double ta = 0.9, tb = 0.5, us = 0.5025, eps = 1e-7;
    const double th = ta * us + tb * (1 - us);
    const double slope = (ta - tb) / (std::cos(th) * std::cos(th));
    Flow f;
    f.theta_a = ta;
    f.theta_b = tb;
    f.mu_a = std::tan(th) + slope * (1 - us) + eps;
    f.mu_b = std::tan(th) + slope * (0 - us) + eps;
    REQUIRE(f.mu_b > 0);
    // The reference: C < 0 at u*, C > 0 at both ends.
    REQUIRE(f.C(us) < 0);
    REQUIRE(f.C(0.0) > 0);
    REQUIRE(f.C(1.0) > 0);
    REQUIRE(f.C(0.5) > 0);
    REQUIRE(f.C(0.505) > 0);
    CHECK_THROWS_AS(validate(f), std::invalid_argument);
}
