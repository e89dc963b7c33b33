// hermite.hpp: cubic Hermite interpolation reproduces cubics exactly on any nodes,
// interpolates the nodes, and clamps outside the node range.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "drumseg/hermite.hpp"

using namespace drumseg;

namespace {
double cubic(double t) { return 1.5 - 2.0 * t + 0.75 * t * t - 0.125 * t * t * t; }
double dcubic(double t) { return -2.0 + 1.5 * t - 0.375 * t * t; }
}  // namespace

TEST_CASE("Hermite is exact for cubics on non-uniform nodes", "[hermite]") {
    const std::vector<double> t = {-1.0, -0.3, 0.0, 0.05, 0.9, 2.0, 4.5, 7.0};
    std::vector<double> y, dy;
    for (double v : t) {
        y.push_back(cubic(v));
        dy.push_back(dcubic(v));
    }
    const Hermite h(t, y, dy);
    for (int k = 0; k <= 800; ++k) {
        const double s = -1.0 + 8.0 * k / 800.0;
        CAPTURE(s, h(s), cubic(s));
        CHECK(h(s) == Approx(cubic(s)).epsilon(1e-13).margin(1e-13));
    }
    for (std::size_t k = 0; k < t.size(); ++k) CHECK(h(t[k]) == Approx(y[k]).epsilon(1e-15).margin(1e-15));
}

TEST_CASE("Hermite clamps outside the nodes and is C1 at the nodes", "[hermite]") {
    const std::vector<double> t = {0.0, 1.0, 3.0};
    const std::vector<double> y = {2.0, -1.0, 0.5}, dy = {0.3, 4.0, -2.0};
    const Hermite h(t, y, dy);
    CHECK(h(-5.0) == 2.0);
    CHECK(h(0.0) == 2.0);
    CHECK(h(3.0) == 0.5);
    CHECK(h(1e9) == 0.5);
    // One-sided slopes at the interior node equal the given dy there.
    const double e = 1e-6;
    CHECK((h(1.0 + e) - h(1.0)) / e == Approx(4.0).epsilon(1e-4));
    CHECK((h(1.0) - h(1.0 - e)) / e == Approx(4.0).epsilon(1e-4));
    CHECK(h(1.0) == Approx(-1.0).epsilon(1e-15));
    // A non-cubic (sin) is interpolated to O(h^4).
    std::vector<double> tn, yn, dn;
    for (int k = 0; k <= 40; ++k) {
        tn.push_back(0.1 * k);
        yn.push_back(std::sin(0.1 * k));
        dn.push_back(std::cos(0.1 * k));
    }
    const Hermite hs(tn, yn, dn);
    for (double s = 0.0; s <= 4.0; s += 0.013) CHECK(std::fabs(hs(s) - std::sin(s)) <= 1e-6);
}
