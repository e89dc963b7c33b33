// solver.hpp: one parameter point end to end. Oracles: u0 = Phi at half fill
// (MODEL.md section 4), pred8 by independent bisection, the loading condition and
// the index by independent quadrature, the first-order size-difference solution
// (section 5, O(theta^2)), identical species, the velocity closed form, and the
// input validation / failure reporting.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "scenes.hpp"
#include "drumseg/fill.hpp"
#include "drumseg/methods.hpp"
#include "drumseg/solver.hpp"
#include "drumseg/status.hpp"
#include "reference.hpp"

using namespace drumseg;
using namespace drumseg::test_scenes;

namespace {


SolveOptions opts(double rtol, Method m = Method::automatic) {
    SolveOptions o;
    o.rtol = rtol;
    o.method = m;
    return o;
}

double t_of(double x) { return double(ref::t_of_x(std::fabs(x))); }

const std::vector<double> X_SYM = {-0.999999, -0.9, -0.6, -0.3, -0.05, 0.0, 0.05, 0.3, 0.6, 0.9, 0.999999,
                                   1.0 - 1e-12};

// Loading of the surface scene from u0, by quadrature in t of pred8 (section 4):
// returns int phi w / int w - Phi with w = W(x) e^{-t}/2.
double loading_residual_pred8(double s, double u0, double Phi, const Fill& fill) {
    auto w = [&](double t) { return std::atan2(double(ref::x_of_t(t)), fill.cot_beta) * 0.5 * std::exp(-t); };
    const double num = ref::integrate_t([&](double t) { return ref::pred8_phi(s, ref::pred8_u(s, u0, t)) * w(t); },
                                      45.0, 1e-15, 1e-12);
    const double den = ref::integrate_t(w, 45.0, 1e-15, 1e-13);
    return num / den - Phi;
}

// First-order size-difference solution (MODEL.md section 5, a = g_a = g_c = 1):
// u' = Phi (1-Phi) int_0^t K0 dtau, phi' = u' - K0 Phi (1-Phi), K0 = (1-q)/(1+q).
struct FirstOrder {
    double du, dphi;
};
FirstOrder first_order(double x, double Phi) {
    const int side = x >= 0 ? 1 : -1;
    auto K0 = [side](double tau) {
        const double q = side * 2.0 * double(ref::x_of_t(tau)) * std::exp(tau);
        return (1.0 - q) / (1.0 + q);
    };
    const double t = t_of(x);
    const double I = t > 0 ? ref::integrate(K0, 0.0, t, 1e-15, 1e-13) : 0.0;
    const double P = Phi * (1 - Phi);
    const double q = 2 * x / ((1 - x) * (1 + x));
    return {P * I, P * I - (1 - q) / (1 + q) * P};
}

}  // namespace

TEST_CASE("solve at half fill: u0 == Phi exactly, and the loading holds, in every scene", "[solver]") {
    const Mixture scenes[] = {surface(3.0), surface(0.4), percolation(2.0), percolation(-1.5), size_scene(0.2),
                              Mixture{}};
    const std::vector<double> x = {-0.3, 0.0, 0.2, 0.8};
    const double rtol = 1e-9;
    for (const Mixture& m : scenes)
        for (double Phi : {0.2, 0.5, 0.73}) {
            const Solution sol = solve(m, Phi, 0.5, nullptr, x, opts(rtol));
            CAPTURE(m.c_a, m.p, m.g_ab, Phi, sol.method, sol.status, sol.message);
            REQUIRE(status_success(sol.status));
            CHECK(sol.metrics.u0 == Phi);
            // The loading is not imposed at half fill: M1 = (pi/4) u0 is an identity of the
            // species ODE, so this checks the integration (closed form or ODE).
            CHECK(std::fabs(sol.metrics.loading_residual) <= 10 * rtol);
        }
}

TEST_CASE("surface scene: profile equals pred8 on both halves, symmetric, for each method", "[solver]") {
    const double s = 3.0, Phi = 0.3;
    for (Method m : {Method::automatic, Method::closed_form, Method::rk8pd, Method::msbdf, Method::rk4imp}) {
        const Solution sol = solve(surface(s), Phi, 0.5, nullptr, X_SYM, opts(1e-10, m));
        CAPTURE(method_name(m), sol.method, sol.status);
        REQUIRE(sol.status == STATUS_OK);
        if (m == Method::automatic) CHECK(sol.method == "closed-form");
        REQUIRE(sol.u_alpha.size() == X_SYM.size());
        for (std::size_t k = 0; k < X_SYM.size(); ++k) {
            const double x = X_SYM[k];
            const double u = ref::pred8_u(s, Phi, t_of(x));
            const double phi = ref::pred8_phi(s, u);
            CAPTURE(x, sol.u_alpha[k], u, sol.phi_alpha[k], phi);
            CHECK(std::fabs(sol.u_alpha[k] - u) <= 1e-8 * u + 1e-11);
            CHECK(std::fabs(sol.phi_alpha[k] - phi) <= 1e-8 * phi + 3e-11);
            // F from (B) with S = 1: F = (P - q) / (1 + P), P = s u + (1-u); valid iff 0 < F < 1.
            const double q = 2 * x / ((1 - std::fabs(x)) * (1 + std::fabs(x)));
            const double P = s * sol.u_alpha[k] + (1 - sol.u_alpha[k]);
            CHECK(sol.F[k] == Approx((P - q) / (1 + P)).epsilon(1e-10).margin(1e-12));
            CHECK(bool(sol.valid[k]) == (sol.F[k] > 0 && sol.F[k] < 1));
        }
        // Symmetric scene: phi(-x) = phi(x).
        for (std::size_t k = 0; k < 5; ++k) CHECK(sol.u_alpha[k] == sol.u_alpha[X_SYM.size() - 2 - k]);
        CHECK(sol.metrics.asymmetry == 0.0);
        // Rough species depleted at the ends: phi_wall = 0, phi_core = pred8 phi at u0.
        CHECK(sol.metrics.phi_wall == Approx(0.0).margin(1e-12));
        CHECK(sol.metrics.phi_core == Approx(ref::pred8_phi(s, Phi)).epsilon(1e-12));
    }
}

TEST_CASE("surface scene at small Phi: relative accuracy kept (atol scales with Phi)", "[solver]") {
    const double s = 2.0, Phi = 1e-5;
    const std::vector<double> x = {0.0, 0.3, 0.7, 0.95};
    for (Method m : {Method::closed_form, Method::msbdf, Method::rk8pd}) {
        const Solution sol = solve(surface(s), Phi, 0.5, nullptr, x, opts(1e-8, m));
        REQUIRE(sol.status == STATUS_OK);
        for (std::size_t k = 0; k < x.size(); ++k) {
            const double u = ref::pred8_u(s, Phi, t_of(x[k]));
            CAPTURE(method_name(m), x[k], sol.u_alpha[k], u);
            CHECK(sol.u_alpha[k] == Approx(u).epsilon(1e-6));
        }
    }
}

TEST_CASE("identical species: u = phi = Phi everywhere, index 0, Lacey 1", "[solver]") {
    for (double f : {0.5, 0.3, 0.8}) {
        const double Phi = 0.37;
        const Solution sol = solve(Mixture{}, Phi, f, nullptr, X_SYM, opts(1e-9));
        CAPTURE(f, sol.status, sol.message, sol.metrics.u0);
        REQUIRE(status_success(sol.status));
        CHECK(sol.metrics.u0 == Approx(Phi).epsilon(1e-9));
        for (std::size_t k = 0; k < X_SYM.size(); ++k) {
            CHECK(sol.u_alpha[k] == Approx(Phi).epsilon(1e-9));
            CHECK(sol.phi_alpha[k] == Approx(Phi).epsilon(1e-9));
        }
        CHECK(sol.metrics.index == Approx(0.0).margin(1e-6));
        CHECK(sol.metrics.lacey == Approx(1.0).margin(1e-9));
        CHECK(sol.metrics.phi_core == Approx(Phi).epsilon(1e-9));
        CHECK(sol.metrics.phi_wall == Approx(Phi).epsilon(1e-9));
        CHECK(std::fabs(sol.metrics.loading_residual) <= 1e-8);
    }
}

TEST_CASE("fill != 1/2: the shooting meets the loading condition (checked by an independent quadrature)",
          "[solver]") {
    const double s = 3.0, Phi = 0.4, rtol = 1e-9;
    for (double f : {0.3, 0.7}) {
        const Fill fill = make_fill(f);
        for (Method m : {Method::closed_form, Method::rk8pd}) {
            const Solution sol = solve(surface(s), Phi, f, nullptr, {0.0, 0.5}, opts(rtol, m));
            CAPTURE(f, method_name(m), sol.status, sol.metrics.u0, sol.metrics.loading_residual);
            REQUIRE(sol.status == STATUS_OK);
            CHECK(std::fabs(sol.metrics.loading_residual) <= 10 * rtol);
            const double indep = loading_residual_pred8(s, sol.metrics.u0, Phi, fill);
            CAPTURE(indep);
            CHECK(std::fabs(indep) <= 10 * rtol);
        }
    }
    // Other scenes: the reported residual (the conservation check).
    for (const Mixture& m : {percolation(2.0), size_scene(0.2)}) {
        const Solution sol = solve(m, Phi, 0.3, nullptr, {0.1}, opts(rtol));
        CAPTURE(m.p, m.g_ab, sol.status, sol.message);
        REQUIRE(status_success(sol.status));
        CHECK(std::fabs(sol.metrics.loading_residual) <= 10 * rtol);
    }
}

TEST_CASE("index and Lacey equal an independent quadrature of (phi - Phi)^2 over the bed", "[solver]") {
    const double s = 3.0, Phi = 0.4;
    for (double f : {0.5, 0.3, 0.75}) {
        const Fill fill = make_fill(f);
        const Solution sol = solve(surface(s), Phi, f, nullptr, {0.0}, opts(1e-10));
        REQUIRE(sol.status == STATUS_OK);
        const double u0 = sol.metrics.u0;
        // Whole-bed mean of (phi - Phi)^2, the dead core (at Phi) contributing 0:
        // dA = 2 W x dx = W e^{-t} dt on the circulating part.
        const double var_int = ref::integrate_t(
            [&](double t) {
                const double d = ref::pred8_phi(s, ref::pred8_u(s, u0, t)) - Phi;
                return d * d * std::atan2(double(ref::x_of_t(t)), fill.cot_beta) * std::exp(-t);
            },
            45.0, 1e-15, 1e-12);
        const double R = 1 / std::sin(fill.beta);
        const double index = std::sqrt(var_int / (f * M_PI * R * R) / (Phi * (1 - Phi)));
        CAPTURE(f, sol.metrics.index, index);
        CHECK(sol.metrics.index == Approx(index).epsilon(1e-7));
        CHECK(sol.metrics.lacey == Approx(1 - index * index).epsilon(1e-7));
        CHECK(sol.metrics.index > 0.0);
        CHECK(sol.metrics.index < 1.0);
    }
}

TEST_CASE("size scene: the nonlinear solution converges to the first-order one as O(theta^2)", "[solver]") {
    const double Phi = 0.35;
    // Deposition half, and the erosion half inside the band |x| < sqrt(2) - 1.
    const std::vector<double> x = {-0.3, -0.2, -0.05, 0.05, 0.2, 0.4, 0.7, 0.9};
    std::vector<double> eu[2], ephi[2];
    const double thetas[2] = {0.02, 0.01};
    for (int j = 0; j < 2; ++j) {
        const double th = thetas[j];
        const Solution sol = solve(size_scene(th), Phi, 0.5, nullptr, x, opts(1e-12, Method::rk8pd));
        CAPTURE(th, sol.status, sol.message);
        REQUIRE(status_success(sol.status));
        for (std::size_t k = 0; k < x.size(); ++k) {
            const FirstOrder fo = first_order(x[k], Phi);
            const double du = sol.u_alpha[k] - Phi - th * fo.du;
            const double dphi = sol.phi_alpha[k] - Phi - th * fo.dphi;
            CAPTURE(x[k], sol.u_alpha[k], sol.phi_alpha[k], fo.du, fo.dphi, du, dphi);
            REQUIRE(std::isfinite(sol.u_alpha[k]));
            REQUIRE(std::isfinite(sol.phi_alpha[k]));
            // valid marks the band 0 < F < 1 (|x| < sqrt(2) - 1 + O(theta) here).
            CHECK(bool(sol.valid[k]) == (sol.F[k] > 0 && sol.F[k] < 1));
            if (std::fabs(x[k]) < 0.35) CHECK(sol.valid[k]);
            if (std::fabs(x[k]) > 0.5) CHECK_FALSE(sol.valid[k]);
            // Second order: |error| <= C theta^2 with a modest C ...
            CHECK(std::fabs(du) <= 20 * th * th);
            CHECK(std::fabs(dphi) <= 20 * th * th);
            eu[j].push_back(du);
            ephi[j].push_back(dphi);
        }
    }
    // Halving theta divides the error by 4.
    for (std::size_t k = 0; k < x.size(); ++k) {
        CAPTURE(x[k], eu[0][k], eu[1][k], ephi[0][k], ephi[1][k]);
        if (std::fabs(eu[1][k]) > 1e-7) CHECK(eu[0][k] / eu[1][k] == Approx(4.0).epsilon(0.15));
        if (std::fabs(ephi[1][k]) > 1e-7) CHECK(ephi[0][k] / ephi[1][k] == Approx(4.0).epsilon(0.15));
    }
}

TEST_CASE("relabelling the species: (theta, Phi) and (-theta, 1 - Phi) are the same drum", "[solver]") {
    // Swapping alpha and beta maps the size scene theta -> -theta, Phi -> 1 - Phi,
    // u -> 1 - u, phi -> 1 - phi; index, asymmetry and the loading are unchanged.
    const std::vector<double> x = {-0.3, -0.1, 0.0, 0.2, 0.5, 0.9, 0.999};
    const double rtol = 1e-9;
    for (double th : {0.3, 0.6, 0.8})
        for (double Phi : {0.05, 0.5, 0.8})
            for (double f : {0.5, 0.35}) {
                const Solution a = solve(size_scene(th), Phi, f, nullptr, x, opts(rtol, Method::rk8pd));
                const Solution b = solve(size_scene(-th), 1 - Phi, f, nullptr, x, opts(rtol, Method::rk8pd));
                CAPTURE(th, Phi, f, a.status, b.status, a.metrics.loading_residual, b.metrics.loading_residual,
                        a.metrics.index, b.metrics.index);
                REQUIRE(status_success(a.status));
                REQUIRE(status_success(b.status));
                CHECK(b.metrics.u0 == Approx(1 - a.metrics.u0).margin(1e-8));
                CHECK(std::fabs(a.metrics.loading_residual) <= 10 * rtol);
                CHECK(std::fabs(b.metrics.loading_residual) <= 10 * rtol);
                CHECK(b.metrics.index == Approx(a.metrics.index).epsilon(1e-6));
                for (std::size_t k = 0; k < x.size(); ++k) {
                    CAPTURE(x[k], a.u_alpha[k], b.u_alpha[k]);
                    CHECK(std::isfinite(b.u_alpha[k]) == std::isfinite(a.u_alpha[k]));
                    if (std::isfinite(a.u_alpha[k]) && std::isfinite(b.u_alpha[k]))
                        CHECK(b.u_alpha[k] == Approx(1 - a.u_alpha[k]).margin(1e-7));
                }
            }
}

TEST_CASE("asymmetric scene: the asymmetry metric grows with theta, zero in symmetric scenes", "[solver]") {
    // Not O(theta) uniformly: on the erosion side K0 = (1-q)/(1+q) diverges at the band
    // edge q = -1, where the first-order solution breaks down; so only monotonicity.
    const double Phi = 0.5;
    const Solution a = solve(size_scene(0.2), Phi, 0.5, nullptr, {0.1}, opts(1e-10));
    const Solution b = solve(size_scene(0.05), Phi, 0.5, nullptr, {0.1}, opts(1e-10));
    const Solution c = solve(size_scene(0.01), Phi, 0.5, nullptr, {0.1}, opts(1e-10));
    REQUIRE(status_success(a.status));
    REQUIRE(status_success(b.status));
    REQUIRE(status_success(c.status));
    CAPTURE(a.metrics.asymmetry, b.metrics.asymmetry, c.metrics.asymmetry);
    CHECK(c.metrics.asymmetry > 0.0);
    CHECK(b.metrics.asymmetry > c.metrics.asymmetry);
    CHECK(a.metrics.asymmetry > b.metrics.asymmetry);
    CHECK(a.metrics.asymmetry <= 1.0);
    const Solution p = solve(percolation(3.0), Phi, 0.5, nullptr, {0.1}, opts(1e-9));
    CHECK(p.metrics.asymmetry == 0.0);
}

TEST_CASE("asymmetric scene: every point is either valid with 0 < F < 1 or flagged", "[solver]") {
    std::vector<double> x;
    for (int k = -99; k <= 99; k += 3) x.push_back(k / 100.0);
    const Solution sol = solve(size_scene(0.5), 0.4, 0.5, nullptr, x, opts(1e-9));
    CAPTURE(sol.status, sol.message);
    REQUIRE(status_success(sol.status));
    REQUIRE(sol.valid.size() == x.size());
    const double band = std::sqrt(2.0) - 1.0;
    int valid = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
        CAPTURE(x[k], sol.u_alpha[k], sol.phi_alpha[k], sol.F[k], int(sol.valid[k]));
        if (sol.valid[k]) {
            ++valid;
            CHECK(sol.F[k] > 0.0);
            CHECK(sol.F[k] < 1.0);
            CHECK(sol.phi_alpha[k] >= 0.0);
            CHECK(sol.phi_alpha[k] <= 1.0);
            CHECK(sol.u_alpha[k] >= 0.0);
            CHECK(sol.u_alpha[k] <= 1.0);
        } else {
            CHECK((std::isnan(sol.phi_alpha[k]) || !(sol.F[k] > 0.0 && sol.F[k] < 1.0)));
        }
        if (x[k] >= 0) CHECK(std::isfinite(sol.u_alpha[k]));  // deposition half runs to the wall
        if (std::fabs(x[k]) < 0.5 * band) CHECK(sol.valid[k]);
    }
    CHECK(valid > 0);
}

TEST_CASE("the caller's x order is kept: shuffled x gives the same values", "[solver]") {
    std::vector<double> x = {0.9, -0.2, 0.0, 0.5, -0.7, 0.1, 0.3};
    std::vector<double> xs = x;
    std::sort(xs.begin(), xs.end());
    for (const Mixture& m : {surface(3.0), size_scene(0.1)}) {
        const Solution a = solve(m, 0.4, 0.5, nullptr, x, opts(1e-10));
        const Solution b = solve(m, 0.4, 0.5, nullptr, xs, opts(1e-10));
        REQUIRE(status_success(a.status));
        for (std::size_t k = 0; k < x.size(); ++k) {
            const std::size_t j = std::find(xs.begin(), xs.end(), x[k]) - xs.begin();
            CAPTURE(x[k], a.u_alpha[k], b.u_alpha[j]);
            CHECK(a.x[k] == x[k]);
            CHECK(std::isnan(a.u_alpha[k]) == std::isnan(b.u_alpha[j]));  // NaN past an erosion break
            CHECK(std::isnan(a.phi_alpha[k]) == std::isnan(b.phi_alpha[j]));
            if (!std::isnan(a.u_alpha[k])) CHECK(a.u_alpha[k] == Approx(b.u_alpha[j]).epsilon(1e-9));
            if (!std::isnan(a.phi_alpha[k])) CHECK(a.phi_alpha[k] == Approx(b.phi_alpha[j]).epsilon(1e-9));
        }
    }
}

TEST_CASE("velocity: composition-independent flow is pred4, R = (1-x^2)/(2v)", "[solver]") {
    Flow flow;
    flow.lam = 0.8;
    const std::vector<double> x = {-0.9, -0.2, 0.0, 0.4, 0.95};
    const Solution sol = solve(surface(2.0), 0.4, 0.5, &flow, x, opts(1e-9));
    REQUIRE(sol.status == STATUS_OK);
    REQUIRE(sol.v.size() == x.size());
    const double C = flow.g * (std::sin(flow.theta_a) - flow.mu_a * std::cos(flow.theta_a));
    for (std::size_t k = 0; k < x.size(); ++k) {
        const double v = std::sqrt(C / flow.lam * -std::expm1(-2 * flow.lam * (1 + x[k])));
        CAPTURE(x[k], sol.v[k], v);
        CHECK(sol.v[k] == Approx(v).epsilon(1e-13));
        CHECK(sol.R[k] == Approx((1 - x[k] * x[k]) / (2 * v)).epsilon(1e-13));
    }
    const Solution none = solve(surface(2.0), 0.4, 0.5, nullptr, x, opts(1e-9));
    CHECK(none.v.empty());
    CHECK(none.R.empty());
}

TEST_CASE("velocity: composition-dependent repose angle along the pred8 profile", "[solver]") {
    Flow flow;
    flow.theta_a = 0.8;
    flow.theta_b = 0.55;
    flow.mu_a = 0.1;
    flow.mu_b = 0.35;
    const double s = 3.0, Phi = 0.4;
    auto C = [&](double u) {
        const double th = 0.8 * u + 0.55 * (1 - u), mu = 0.1 * u + 0.35 * (1 - u);
        return std::sin(th) - mu * std::cos(th);
    };
    const std::vector<double> x = {-0.9, -0.5, 0.0, 0.3, 0.8, 0.99};
    for (double lam : {0.0, 0.7}) {
        flow.lam = lam;
        const Solution sol = solve(surface(s), Phi, 0.5, &flow, x, opts(1e-10));
        REQUIRE(sol.status == STATUS_OK);
        for (std::size_t k = 0; k < x.size(); ++k) {
            // v^2(x) = int_{-1}^{x} 2 C(u(xi)) e^{-2 lam (x - xi)} dxi, u from pred8 (symmetric).
            const double xk = x[k];
            const double v2 = ref::integrate(
                [&](double xi) {
                    const double u = std::fabs(xi) < 1 ? ref::pred8_u(s, Phi, t_of(xi)) : 0.0;
                    return 2 * C(u) * std::exp(-2 * lam * (xk - xi));
                },
                -1.0, xk, 1e-14, 1e-11);
            CAPTURE(lam, xk, sol.v[k], std::sqrt(v2));
            CHECK(sol.v[k] == Approx(std::sqrt(v2)).epsilon(1e-6));
        }
    }
    // Identical species: u = Phi, so C(Phi) is constant and pred4 holds.
    flow.lam = 0.3;
    const Solution id = solve(Mixture{}, Phi, 0.5, &flow, x, opts(1e-10));
    REQUIRE(id.status == STATUS_OK);
    for (std::size_t k = 0; k < x.size(); ++k) {
        const double v = std::sqrt(C(Phi) / flow.lam * -std::expm1(-2 * flow.lam * (1 + x[k])));
        CHECK(id.v[k] == Approx(v).epsilon(1e-7));
    }
}

TEST_CASE("every ODE stepper solves benign surface scenes at ordinary tolerances", "[solver]") {
    // s in [0.3, 10] is not stiff; each stepper must return a success status and the
    // pred8 profile (independent bisection), at fills with and without a dead core.
    const std::vector<double> x = {0.0, 0.5, 0.9};
    for (Method m : {Method::rk8pd, Method::rkck, Method::rkf45, Method::rk4imp, Method::msbdf})
        for (double rtol : {1e-6, 1e-9})
            for (double s : {0.3, 3.0})
                for (double f : {0.3, 0.5, 0.7}) {
                    const double Phi = 0.4;
                    const Solution sol = solve(surface(s), Phi, f, nullptr, x, opts(rtol, m));
                    CAPTURE(method_name(m), rtol, s, f, sol.status, sol.message);
                    CHECK(sol.status == STATUS_OK);
                    if (sol.status != STATUS_OK) continue;
                    for (std::size_t k = 0; k < x.size(); ++k) {
                        const double u = ref::pred8_u(s, sol.metrics.u0, t_of(x[k]));
                        CAPTURE(x[k], sol.u_alpha[k], u);
                        CHECK(std::fabs(sol.u_alpha[k] - u) <= 1000 * rtol);
                    }
                    CHECK(std::fabs(sol.metrics.loading_residual) <= 1000 * rtol);
                }
}

TEST_CASE("solve rejects bad input with std::invalid_argument", "[solver]") {
    const std::vector<double> x = {0.0, 0.5};
    const Mixture m = surface(2.0);
    for (double Phi : {0.0, 1.0, -0.1, 1.5, double(NAN), double(HUGE_VAL)}) {
        CAPTURE(Phi);
        CHECK_THROWS_AS(solve(m, Phi, 0.5, nullptr, x, opts(1e-8)), std::invalid_argument);
    }
    for (double f : {0.0, 1.0, -0.5, double(NAN)}) {
        CAPTURE(f);
        CHECK_THROWS_AS(solve(m, 0.5, f, nullptr, x, opts(1e-8)), std::invalid_argument);
    }
    for (double bad : {1.0, -1.0, 1.5, -7.0, double(NAN), double(HUGE_VAL)}) {
        CAPTURE(bad);
        CHECK_THROWS_AS(solve(m, 0.5, 0.5, nullptr, {0.0, bad}, opts(1e-8)), std::invalid_argument);
    }
    for (double rtol : {0.0, -1e-8, 1.0, 2.0, double(NAN), double(HUGE_VAL)}) {
        CAPTURE(rtol);
        CHECK_THROWS_AS(solve(m, 0.5, 0.5, nullptr, x, opts(rtol)), std::invalid_argument);
    }
    // closed-form needs the surface scene.
    CHECK_THROWS_AS(solve(percolation(2.0), 0.5, 0.5, nullptr, x, opts(1e-8, Method::closed_form)),
                    std::invalid_argument);
    CHECK_THROWS_AS(solve(size_scene(0.1), 0.5, 0.5, nullptr, x, opts(1e-8, Method::closed_form)),
                    std::invalid_argument);
    CHECK_NOTHROW(solve(m, 0.5, 0.5, nullptr, x, opts(1e-8, Method::closed_form)));
    // Unknown method name.
    CHECK_THROWS_AS(method_from_name("bogus"), std::invalid_argument);
    // Bad mixture and flow.
    Mixture bad_m = m;
    bad_m.c_b = -1;
    CHECK_THROWS_AS(solve(bad_m, 0.5, 0.5, nullptr, x, opts(1e-8)), std::invalid_argument);
    Flow bad_f;
    bad_f.mu_a = bad_f.mu_b = 5.0;
    CHECK_THROWS_AS(solve(m, 0.5, 0.5, &bad_f, x, opts(1e-8)), std::invalid_argument);
    SolveOptions o = opts(1e-8);
    o.nmax = 0;
    CHECK_THROWS_AS(solve(m, 0.5, 0.5, nullptr, x, o), std::invalid_argument);
    o = opts(1e-8);
    o.hmin = -1;
    CHECK_THROWS_AS(solve(m, 0.5, 0.5, nullptr, x, o), std::invalid_argument);
}

TEST_CASE("GSL never aborts: an absurd nmax = 1 returns a failed status", "[solver]") {
    SolveOptions o = opts(1e-8, Method::rk8pd);
    o.nmax = 1;
    const std::vector<double> x = {0.0, 0.5, 0.9};
    for (double f : {0.5, 0.3}) {
        const Solution sol = solve(percolation(2.0), 0.4, f, nullptr, x, o);
        CAPTURE(f, sol.status, sol.message);
        CHECK_FALSE(status_success(sol.status));
        CHECK(sol.message == status_message(sol.status));
        CHECK(std::isnan(sol.metrics.index));
        CHECK(std::isnan(sol.metrics.loading_residual));
    }
    // The same through the stiff implicit stepper, and an asymmetric scene.
    o.method = Method::msbdf;
    const Solution a = solve(size_scene(0.3), 0.4, 0.5, nullptr, {-0.9, 0.0, 0.9}, o);
    CHECK_FALSE(status_success(a.status));
}
