// fill.hpp: chord half-angle, areas and the streamline weight of a drum filled to f
// (MODEL.md section 4), against the defining equation, an independent bisection
// and a quadrature of the area element 2 W(x) x dx.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

#include "drumseg/fill.hpp"
#include "reference.hpp"

using namespace drumseg;

namespace {
const double FILLS[] = {1e-4, 0.01, 0.1, 0.2, 0.3, 0.4, 0.45, 0.4999999, 0.5000001, 0.55, 0.6, 0.7, 0.8, 0.9, 0.99,
                        0.9999};
}

TEST_CASE("make_fill solves f = (beta - sin beta cos beta)/pi", "[fill]") {
    for (double f : FILLS) {
        const Fill g = make_fill(f);
        const long double b = g.beta;
        const double back = double((b - std::sin(b) * std::cos(b)) / 3.14159265358979323846264338327950288L);
        CAPTURE(f, g.beta, back);
        CHECK(g.f == f);
        CHECK(std::fabs(back - f) <= 1e-14);
        CHECK(g.beta == Approx(ref::beta_of_fill(f)).epsilon(1e-13));
        CHECK(g.beta > 0.0);
        CHECK(g.beta < M_PI);
        CHECK(g.cot_beta == Approx(1.0 / std::tan(g.beta)).epsilon(1e-12).margin(1e-15));
        CHECK((g.cot_beta > 0) == (f < 0.5));  // chord below the axis for f < 1/2
    }
}

TEST_CASE("make_fill at one half: beta = pi/2, W = pi/2, no dead core", "[fill]") {
    const Fill g = make_fill(0.5);
    CHECK(g.half());
    CHECK(g.beta == Approx(M_PI / 2).epsilon(1e-16));
    CHECK(std::fabs(g.cot_beta) < 1e-16);
    CHECK(g.area_bed == Approx(M_PI / 2).epsilon(1e-15));
    CHECK(g.area_circ == Approx(M_PI / 2).epsilon(1e-15));
    CHECK(g.area_dead == 0.0);
    for (double x : {1e-9, 0.3, 0.7, 1.0}) CHECK(g.weight(x) == Approx(M_PI / 2).epsilon(1e-15));
    CHECK_FALSE(make_fill(0.4999999).half());
}

TEST_CASE("bed areas: segment area, dead core, and the circulating part as a quadrature", "[fill]") {
    for (double f : FILLS) {
        const Fill g = make_fill(f);
        const double R = 1.0 / std::sin(g.beta);  // drum radius in units of L
        const double c = g.cot_beta;
        // Whole bed = f * pi R^2 (the fill fraction of the cross-section).
        CAPTURE(f, g.area_bed, g.area_dead, g.area_circ);
        CHECK(g.area_bed == Approx(f * M_PI * R * R).epsilon(1e-12));
        // Dead core: a disc of radius |cot beta| for f > 1/2, none below.
        CHECK(g.area_dead == Approx(f > 0.5 ? M_PI * c * c : 0.0).epsilon(1e-12).margin(1e-300));
        // Circulating part: integral of dA = 2 W(x) x dx over the deposition half.
        const double quad = ref::integrate([c](double x) { return 2 * x * std::atan2(x, c); }, 0.0, 1.0);
        CHECK(g.area_circ == Approx(quad).epsilon(1e-12));
        CHECK(g.area_circ == Approx(g.area_bed - g.area_dead).epsilon(1e-14));
        // Closed form of that integral for f < 1/2: (1 + c^2) atan(1/c) - c.
        if (f < 0.5) CHECK(g.area_circ == Approx((1 + c * c) * std::atan(1 / c) - c).epsilon(1e-12));
    }
}

TEST_CASE("streamline weight W(x) = arccos(cot beta / sqrt(x^2 + cot^2 beta))", "[fill]") {
    for (double f : {0.2, 0.5, 0.8}) {
        const Fill g = make_fill(f);
        const double c = g.cot_beta;
        for (double x : {1e-6, 0.1, 0.5, 0.9, 1.0}) {
            // arccos(c/rho) = asin(x/rho) for c >= 0, pi - asin(x/rho) for c < 0 (x >= 0);
            // the asin form keeps its digits at small x, where arccos is near 1.
            const long double rho = std::sqrt((long double)x * x + (long double)c * c);
            const long double want = c >= 0 ? std::asin(x / rho) : 3.14159265358979323846264338327950288L - std::asin(x / rho);
            CAPTURE(f, x);
            CHECK(g.weight(x) == Approx(double(want)).epsilon(1e-13));
            if (x >= 0.1) CHECK(g.weight(x) == Approx(std::acos(c / std::sqrt(x * x + c * c))).epsilon(1e-12));
        }
        // At the surface end x = 1 the streamline is the drum wall: W = beta.
        CHECK(g.weight(1.0) == Approx(g.beta).epsilon(1e-13));
    }
}

TEST_CASE("make_fill rejects f outside (0, 1)", "[fill]") {
    for (double f : {0.0, 1.0, -0.1, 1.5, double(NAN), HUGE_VAL, -HUGE_VAL}) {
        CAPTURE(f);
        CHECK_THROWS_AS(make_fill(f), std::invalid_argument);
    }
    CHECK_NOTHROW(make_fill(1e-12));
    CHECK_NOTHROW(make_fill(1 - 1e-12));
}
