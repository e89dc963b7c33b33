// numerics.hpp: t(x), |x|(t), q(t), softplus, sigmoid, logit against long-double
// references written from their definitions.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "drumseg/numerics.hpp"
#include "reference.hpp"

using namespace drumseg;
using ld = long double;

namespace {
const double EPS = std::numeric_limits<double>::epsilon();
bool close_rel(double got, ld want, double rtol) {
    return std::fabs(ld(got) - want) <= rtol * std::fabs(want);
}
}  // namespace

TEST_CASE("t_of_x equals -ln(1 - x^2) on both halves", "[numerics]") {
    CHECK(t_of_x(0.0) == 0.0);
    for (double x : {1e-150, 1e-8, 1e-3, 0.1, 0.3, 0.4999999, 0.5, 0.5000001, 0.7, 0.9, 0.999, 0.999999}) {
        const ld want = -std::log1p(-ld(x) * ld(x));
        CAPTURE(x, t_of_x(x), double(want));
        CHECK(close_rel(t_of_x(x), want, 4 * EPS));
        CHECK(t_of_x(-x) == t_of_x(x));
    }
}

TEST_CASE("t_of_x keeps its digits for x within 1e-15 of 1", "[numerics]") {
    // x = 1 - d with d = k 2^-53 is a double, and 1 - x^2 = d (2 - d) exactly.
    for (int k = 1; k <= 20; ++k) {
        const double d = k * std::ldexp(1.0, -53);
        const double x = 1.0 - d;
        REQUIRE(1.0 - x == d);
        const ld want = -std::log(ld(d)) - std::log(2.0L - ld(d));
        CAPTURE(k, x, t_of_x(x), double(want));
        CHECK(close_rel(t_of_x(x), want, 4 * EPS));
        CHECK(t_of_x(-x) == t_of_x(x));
    }
    // 1 - 1e-15 as the nearest double: t = -ln(1 - x^2) ~ 33.8.
    const double x = 1.0 - 1e-15;
    const ld d = 1.0L - ld(x);
    CHECK(close_rel(t_of_x(x), -std::log(d * (2 - d)), 4 * EPS));
}

TEST_CASE("abs_x_of_t inverts t_of_x", "[numerics]") {
    for (double x : {1e-6, 0.01, 0.2, 0.5, 0.75, 0.9, 0.99, 0.999999, 1.0 - 1e-12, 1.0 - 1e-15}) {
        const double back = abs_x_of_t(t_of_x(x));
        CAPTURE(x, back);
        CHECK(std::fabs(back - x) <= 2 * EPS * x);
        CHECK(abs_x_of_t(t_of_x(-x)) == back);
    }
    // The other way round, t -> x -> t: the error is the rounding of x times dt/dx = q.
    for (double t : {1e-12, 1e-6, 0.01, 0.5, 1.0, 3.0, 10.0, 20.0, 30.0}) {
        const double x = abs_x_of_t(t);
        const ld want_x = ref::x_of_t(t);
        CAPTURE(t, x);
        CHECK(close_rel(x, want_x, 2 * EPS));
        const double q = 2.0 * x / (1.0 - double(want_x * want_x));
        CHECK(std::fabs(t_of_x(x) - t) <= 2 * q * EPS + 8 * EPS * t);
    }
    CHECK(abs_x_of_t(0.0) == 0.0);
    CHECK(abs_x_of_t(800.0) == 1.0);
}

TEST_CASE("q_of_t equals 2x/(1-x^2), odd in the side, infinite past t = 700", "[numerics]") {
    for (double t : {1e-10, 1e-3, 0.2, 1.0, 5.0, 20.0, 40.0, 300.0, 699.0}) {
        const ld x = ref::x_of_t(t);
        const ld want = 2 * x * std::exp(ld(t));  // 1 - x^2 = e^{-t}
        CAPTURE(t, q_of_t(t, 1), double(want));
        CHECK(close_rel(q_of_t(t, +1), want, 1e-14));
        CHECK(q_of_t(t, -1) == -q_of_t(t, +1));
    }
    CHECK(q_of_t(0.0, 1) == 0.0);
    CHECK(q_of_t(701.0, +1) == HUGE_VAL);
    CHECK(q_of_t(701.0, -1) == -HUGE_VAL);
    // x just below 1: q = 2x/(1-x^2) from x with d = 1-x exact.
    const double d = 3 * std::ldexp(1.0, -50), x = 1.0 - d;
    const double t = t_of_x(x);
    CHECK(close_rel(q_of_t(t, 1), 2 * ld(x) / (ld(d) * (2 - ld(d))), 1e-13));
}

TEST_CASE("softplus = ln(1 + e^y) without overflow or underflow", "[numerics]") {
    for (double y : {-700.0, -300.0, -40.0, -1.0, -1e-8, 0.0, 1e-12, 0.5, 1.0, 36.0, 40.0, 700.0, 710.0, 800.0,
                     1e5, 1e300}) {
        const ld want = y > 30 ? ld(y) + std::log1p(std::exp(-ld(y))) : std::log1p(std::exp(ld(y)));
        CAPTURE(y, softplus(y), double(want));
        CHECK(std::isfinite(softplus(y)));
        CHECK(close_rel(softplus(y), want, 2 * EPS));
    }
    CHECK(softplus(0.0) == Approx(std::log(2.0)).epsilon(1e-15));
    CHECK(softplus(-1e300) == 0.0);
    // softplus(y) - softplus(-y) = y
    for (double y : {1e-3, 0.7, 5.0, 30.0}) CHECK(softplus(y) - softplus(-y) == Approx(y).epsilon(1e-14));
}

TEST_CASE("sigmoid = 1/(1+e^-y) at the extremes", "[numerics]") {
    for (double y : {-708.0, -700.0, -100.0, -20.0, -1.0, 0.0, 1e-9, 1.0, 20.0, 37.0}) {
        const ld want = 1 / (1 + std::exp(-ld(y)));
        CAPTURE(y, sigmoid(y), double(want));
        CHECK(close_rel(sigmoid(y), want, 2 * EPS));
    }
    CHECK(sigmoid(0.0) == 0.5);
    CHECK(sigmoid(750.0) == 1.0);
    CHECK(sigmoid(-800.0) == 0.0);
    CHECK(sigmoid(HUGE_VAL) == 1.0);
    CHECK(sigmoid(-HUGE_VAL) == 0.0);
    for (double y : {0.1, 2.0, 10.0}) CHECK(sigmoid(y) + sigmoid(-y) == Approx(1.0).epsilon(2 * EPS));
}

TEST_CASE("logit inverts sigmoid, and is exact where u is a double", "[numerics]") {
    // Round trip: the error is u's rounding amplified by 1/(1-u) ~ e^y on the right.
    for (double y : {-700.0, -300.0, -50.0, -5.0, -1.0, -1e-6, 0.0, 1e-6, 0.5, 1.0, 2.0}) {
        const double back = logit(sigmoid(y));
        CAPTURE(y, back);
        CHECK(std::fabs(back - y) <= 4 * EPS * (std::fabs(y) + std::exp(std::fmax(y, 0.0))));
    }
    CHECK(logit(0.5) == 0.0);
    CHECK(logit(0.0) == -HUGE_VAL);
    CHECK(logit(1.0) == HUGE_VAL);
    const double u = 1.0 - std::ldexp(1.0, -53);  // 1 - u exact
    CHECK(close_rel(logit(u), std::log(ld(u)) - std::log(std::ldexp(1.0L, -53)), 2 * EPS));
    CHECK(close_rel(logit(1e-300), std::log(1e-300L), 2 * EPS));
    CHECK(logit(0.25) == Approx(-std::log(3.0)).epsilon(1e-15));
}
