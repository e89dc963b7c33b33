// shooting.hpp and the loading's sensitivity to u0 carried by species.hpp: the sensitivity
// against pred8's closed-form du/du0 under a quadrature, Newton's root against an independent
// quadrature of the loading, and its work against the bracketed Brent solve on the same point.
#include <catch2/catch.hpp>

#include <cmath>

#include "scenes.hpp"
#include "drumseg/closure.hpp"
#include "drumseg/fill.hpp"
#include "drumseg/numerics.hpp"
#include "drumseg/paths.hpp"
#include "drumseg/shooting.hpp"
#include "drumseg/species.hpp"
#include "drumseg/status.hpp"
#include "reference.hpp"

using namespace drumseg;
using namespace drumseg::test_scenes;

namespace {

OdeOptions options(Method m, double rtol) {
    OdeOptions o;
    o.stepper = m;
    o.rtol = rtol;
    o.atol = rtol * 0.3;
    return o;
}

// Shell weight W(x) e^{-t}/2 of the loading integral (fill.hpp), from the fill's geometry.
double weight(const Fill& fill, double t) {
    return std::atan2(double(ref::x_of_t(t)), fill.cot_beta) * 0.5 * std::exp(-t);
}

// d M1 / d u0 on the surface scene from pred8 itself: ln u - s ln(1-u) = ln u0 - s ln(1-u0) - (s-1) t
// gives du/du0 = (1/u0 + s/(1-u0)) / (1/u + s/(1-u)), and phi = s u / (1 + (s-1) u) its slope.
double dM1_du0_pred8(double s, double u0, const Fill& fill) {
    return ref::integrate_t(
        [&](double t) {
            const double u = ref::pred8_u(s, u0, t);
            const double du_du0 = (1 / u0 + s / (1 - u0)) / (1 / u + s / (1 - u));
            const double den = 1 + (s - 1) * u;
            return s / (den * den) * du_du0 * weight(fill, t);
        },
        45.0, 1e-15, 1e-12);
}

// Relative excess of the minority in the circulating bed at u0 (pred8 and a quadrature).
double loading_excess_pred8(double s, double u0, double Phi, const Fill& fill) {
    const double M1 =
        ref::integrate_t([&](double t) { return ref::pred8_phi(s, ref::pred8_u(s, u0, t)) * weight(fill, t); }, 45.0,
                         1e-15, 1e-12);
    const double half = fill.area_circ / 2;
    return Phi <= 0.5 ? (M1 - Phi * half) / (Phi * half) : ((half - M1) - (1 - Phi) * half) / -((1 - Phi) * half);
}

}  // namespace

TEST_CASE("the loading's sensitivity d M1/d u0 equals pred8's closed-form du/du0 under a quadrature",
          "[shooting]") {
    const double s = 3.0;
    const Closure cl(surface(s));
    for (Method m : {Method::rk8pd, Method::rkck, Method::rkf45}) {
        auto path = make_path(m, options(m, 1e-10));
        for (double f : {0.2, 0.7}) {
            const Fill fill = make_fill(f);
            for (double Phi : {0.3, 0.8}) {  // alpha, then beta the minority (the ODE carries beta's integral)
                for (double u0 : {0.25, 0.6}) {
                    const HalfResult r = path->half(cl, u0, +1, nullptr, nullptr, 0, fill, Phi, LOADING_M1);
                    const double ref_slope = dM1_du0_pred8(s, u0, fill);
                    CAPTURE(method_name(m), f, Phi, u0, r.dM1_du0, ref_slope);
                    REQUIRE(r.status == STATUS_OK);
                    CHECK(r.dM1_du0 == Approx(ref_slope).epsilon(1e-6));
                    CHECK(r.dM1c_du0 == -r.dM1_du0);
                }
            }
        }
    }
}

TEST_CASE("the sensitivity is NaN where it is not carried: implicit steppers, half fill", "[shooting]") {
    const Closure cl(surface(3.0));
    for (Method m : {Method::msbdf, Method::rk4imp}) {
        auto path = make_path(m, options(m, 1e-8));
        const HalfResult r = path->half(cl, 0.4, +1, nullptr, nullptr, 0, make_fill(0.3), 0.4, LOADING_M1);
        REQUIRE(r.status == STATUS_OK);
        CHECK(std::isnan(r.dM1_du0));
    }
    auto path = make_path(Method::rk8pd, options(Method::rk8pd, 1e-8));
    const HalfResult r = path->half(cl, 0.4, +1, nullptr, nullptr, 0, make_fill(0.5), 0.4, LOADING_M1);
    REQUIRE(r.status == STATUS_OK);
    CHECK(std::isnan(r.dM1_du0));
}

TEST_CASE("Newton shooting meets the loading (independent quadrature) in fewer halves than Brent", "[shooting]") {
    const double s = 3.0, rtol = 1e-9;
    const Closure cl(surface(s));
    for (double f : {0.15, 0.3, 0.8}) {
        const Fill fill = make_fill(f);
        for (double Phi : {0.05, 0.4, 0.9}) {
            auto path = make_path(Method::rk8pd, options(Method::rk8pd, rtol));
            Shooting newton{path.get(), &cl, &fill, Phi};
            double u0 = NAN;
            REQUIRE(shoot_u0(newton, rtol, &u0) == STATUS_OK);
            Shooting brent{path.get(), &cl, &fill, Phi};
            double u0_brent = NAN;
            REQUIRE(shoot_brent(brent, rtol, &u0_brent) == STATUS_OK);
            const double m = std::fmin(Phi, 1 - Phi);
            CAPTURE(f, Phi, u0, u0_brent, newton.evaluations, brent.evaluations);
            // The root is the latest half: the solver reuses it as the deposition half.
            CHECK(sigmoid(newton.y_last[0]) == u0);
            CHECK(std::fabs(loading_excess_pred8(s, u0, Phi, fill)) <= 10 * rtol);
            CHECK(std::fabs(u0 - u0_brent) <= 10 * rtol * m);
            CHECK(newton.evaluations < brent.evaluations);
            // The sensitivity at the root against the closed form: |d f / d(u0/m)|.
            const double half = fill.area_circ / 2;
            const double sigma_ref = dM1_du0_pred8(s, u0, fill) / (Phi <= 0.5 ? Phi : 1 - Phi) / half * m;
            CHECK(loading_sensitivity(newton, Phi) == Approx(std::fabs(sigma_ref)).epsilon(1e-5));
        }
    }
}

TEST_CASE("Newton shooting on percolation and size scenes agrees with Brent on the same path", "[shooting]") {
    const double rtol = 1e-9;
    for (const Mixture& mx : {percolation(2.0), percolation(20.0), percolation(-5.0), size_scene(0.2)}) {
        const Closure cl(mx);
        for (double f : {0.15, 0.7}) {
            const Fill fill = make_fill(f);
            for (double Phi : {0.1, 0.6}) {
                auto path = make_path(Method::rkck, options(Method::rkck, rtol));
                Shooting newton{path.get(), &cl, &fill, Phi}, brent{path.get(), &cl, &fill, Phi};
                double u0 = NAN, u0_brent = NAN;
                const int sn = shoot_u0(newton, rtol, &u0), sb = shoot_brent(brent, rtol, &u0_brent);
                CAPTURE(mx.p, mx.g_ab, f, Phi, sn, sb, u0, u0_brent, newton.evaluations, brent.evaluations);
                REQUIRE(sb == STATUS_OK);
                REQUIRE(sn == STATUS_OK);
                CHECK(std::fabs(u0 - u0_brent) <= 10 * rtol * std::fmin(Phi, 1 - Phi));
                CHECK(newton.evaluations <= brent.evaluations);
            }
        }
    }
}
