// fill_interpolant.hpp: points of a drum not half full served from one interpolant in logit(u0)
// per mixture and fill (solve_batch(fill_tables = true)), no shooting. Checked against the
// surface scene's pred8 shot independently (reference.hpp: long-double pred8, GSL quadrature in
// sqrt(t), bisection on the loading condition, the fill geometry by bisection), with the labels
// exchanged (Phi > 1/2) and a dead core (fill > 1/2); the Chebyshev helpers against closed forms;
// refusals; results independent of the thread count and of how a map is cut into batches.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "drumseg/batch.hpp"
#include "drumseg/chebyshev.hpp"
#include "drumseg/fill_interpolant.hpp"
#include "drumseg/status.hpp"
#include "reference.hpp"

using namespace drumseg;

namespace {

// The surface scene (pred8, s = c_a / c_b) at fill f: u0 from the loading condition, the index.
struct SurfaceReference {
    double u0, index;
};

SurfaceReference surface_reference(double s, double Phi, double f) {
    const double beta = ref::beta_of_fill(f);
    const double cot = std::cos(beta) / std::sin(beta), sn = std::sin(beta);
    const double area_bed = (beta - sn * std::cos(beta)) / (sn * sn);
    const double area_circ = area_bed - (f > 0.5 ? M_PI * cot * cot : 0.0);
    auto weight = [cot](double t) { return std::atan2(double(ref::x_of_t(t)), cot) * std::exp(-t) / 2; };
    auto phi_at = [s](double u0, double t) { return ref::pred8_phi(s, ref::pred8_u(s, u0, t)); };
    auto excess = [&](double y0) {
        const double u0 = double(ref::logistic(y0));
        return ref::integrate_t([&](double t) { return phi_at(u0, t) * weight(t); }) / (area_circ / 2) - Phi;
    };
    double lo = std::log(Phi / (1 - Phi)) - 4, hi = lo + 8;
    REQUIRE(excess(lo) < 0);
    REQUIRE(excess(hi) > 0);
    for (int it = 0; it < 60 && hi - lo > 1e-13; ++it) {
        const double mid = 0.5 * (lo + hi);
        (excess(mid) < 0 ? lo : hi) = mid;
    }
    const double u0 = double(ref::logistic(0.5 * (lo + hi)));
    const double M2 = ref::integrate_t([&](double t) {
        const double d = phi_at(u0, t) - Phi;
        return d * d * weight(t);
    });
    return {u0, std::sqrt(2 * M2 / area_bed / (Phi * (1 - Phi)))};
}

struct Columns {
    std::vector<double> g_aa, g_ab, g_ba, g_bb, c_a, c_b, p, a, Phi, fill;
    void add(const Mixture& m, double phi, double f) {
        g_aa.push_back(m.g_aa), g_ab.push_back(m.g_ab), g_ba.push_back(m.g_ba), g_bb.push_back(m.g_bb);
        c_a.push_back(m.c_a), c_b.push_back(m.c_b), p.push_back(m.p), a.push_back(m.a);
        Phi.push_back(phi), fill.push_back(f);
    }
    BatchParams params(std::size_t from, std::size_t to) const {
        return {g_aa.data() + from, g_ab.data() + from, g_ba.data() + from, g_bb.data() + from,
                c_a.data() + from,  c_b.data() + from,  p.data() + from,    a.data() + from,
                Phi.data() + from,  fill.data() + from, to - from};
    }
};

const std::vector<Output> OUTS = {Output::index, Output::lacey, Output::phi_core, Output::phi_wall, Output::u0,
                                  Output::nfev};

struct Result {
    std::vector<std::vector<double>> out;
    std::vector<int> status;
};

Result run(const Columns& c, bool fill_tables, int workers, std::size_t from, std::size_t to) {
    const BatchParams P = c.params(from, to);
    Result r;
    r.out.assign(OUTS.size(), std::vector<double>(P.n));
    std::vector<double*> ptrs;
    for (auto& o : r.out) ptrs.push_back(o.data());
    r.status.assign(P.n, 0);
    SolveOptions opt;
    opt.rtol = 1e-8;
    solve_batch(P, opt, OUTS, ptrs.data(), r.status.data(), workers, false, BatchControl{}, false, fill_tables);
    return r;
}

}  // namespace

TEST_CASE("chebyshev helpers: coefficients, Clenshaw, derivative and tail of a known series", "[fill_interpolant]") {
    // f(s) = exp(s): c_k = 2 I_k(1) (c_0 = I_0(1)); f' = f.
    const int n = 32;
    std::vector<double> f(n + 1);
    for (int j = 0; j <= n; ++j) f[j] = std::exp(std::cos(M_PI * j / n));
    const std::vector<double> c = lobatto_coefficients(f);
    CHECK(c[0] == Approx(std::cyl_bessel_i(0.0, 1.0)).epsilon(1e-14));
    CHECK(c[3] == Approx(2 * std::cyl_bessel_i(3.0, 1.0)).epsilon(1e-13));
    const std::vector<double> d = chebyshev_derivative(c);
    for (double s : {-1.0, -0.3, 0.0, 0.55, 1.0}) {
        CHECK(clenshaw(c, s) == Approx(std::exp(s)).epsilon(4e-15));
        CHECK(clenshaw(d, s) == Approx(std::exp(s)).epsilon(1e-12));
    }
    CHECK(chebyshev_tail(c, 1e-14).accepted);
    // |s| is not smooth: its coefficients fall like k^-2 and the tail refuses.
    for (int j = 0; j <= n; ++j) f[j] = std::fabs(std::cos(M_PI * j / n));
    CHECK_FALSE(chebyshev_tail(lobatto_coefficients(f), 1e-6).accepted);
}

TEST_CASE("fill interpolant: the surface scene against pred8 shot independently", "[fill_interpolant]") {
    const double rtol = 1e-8;
    FillInterpolants cache;
    SolveOptions opt;
    opt.rtol = rtol;
    struct Case {
        double s, f, Phi;
    };
    // both traces (the labels exchanged for Phi > 1/2), a dead core (f > 1/2), s above and below 1
    for (const Case& k : {Case{3.0, 0.15, 0.003}, Case{3.0, 0.8, 0.997}, Case{0.25, 0.8, 0.3}, Case{0.25, 0.15, 0.7}}) {
        const Mixture m{1, 1, 1, 1, k.s, 1, 0.0, 1};
        const SurfaceReference r = surface_reference(k.s, k.Phi, k.f);
        Metrics mt;
        REQUIRE(cache.metrics(m, k.Phi, k.f, opt, &mt));
        const double scale = std::fmin(k.Phi, 1 - k.Phi);
        CAPTURE(k.s, k.f, k.Phi, mt.u0, r.u0, mt.index, r.index);
        CHECK(std::fabs(mt.index - r.index) <= rtol);
        CHECK(std::fabs(mt.u0 - r.u0) <= 2 * rtol * scale);
        CHECK(std::fabs(mt.phi_core - ref::pred8_phi(k.s, r.u0)) <= 10 * rtol * scale);
        CHECK(mt.phi_wall == (k.s > 1 ? 0.0 : 1.0));
        CHECK(mt.lacey == 1 - mt.index * mt.index);
    }
}

TEST_CASE("fill interpolant: refuses what it cannot promise", "[fill_interpolant]") {
    const Mixture perc{1, 1, 1, 1, 1, 1, 10.0, 1};
    Metrics mt;
    FillInterpolants cache;
    SolveOptions opt;
    opt.rtol = 1e-12;  // below RTOL_MIN
    CHECK_FALSE(cache.metrics(perc, 0.3, 0.15, opt, &mt));
    opt.rtol = 1e-8;
    opt.method = Method::rk8pd;  // not auto
    CHECK_FALSE(cache.metrics(perc, 0.3, 0.15, opt, &mt));
    opt.method = Method::automatic;
    CHECK_FALSE(cache.metrics(perc, 0.3, 0.5, opt, &mt));  // half fill: u0 = Phi, no shooting to save
    CHECK(cache.metrics(perc, 0.3, 0.15, opt, &mt));
    CHECK_THROWS_AS(cache.metrics(perc, 0.3, 1.0, opt, &mt), std::invalid_argument);
    // identical species: no segregation to interpolate (M2 = 0)
    CHECK_FALSE(FillInterpolant(Mixture{}, 0.15, 1e-8, true, 200000).usable());
    // a span too far out: logit Phi beyond the nodes
    const FillInterpolant lower(perc, 0.15, 1e-8, true, 200000);
    REQUIRE(lower.usable());
    CHECK_FALSE(lower.metrics(1e-6, &mt));
    CHECK_FALSE(lower.metrics(0.7, &mt));  // the other side
}

TEST_CASE("fill interpolant: results do not depend on threads or on how a map is cut", "[fill_interpolant]") {
    Columns c;
    for (double p : {0.5, 10.0})
        for (double f : {0.15, 0.9})
            for (int k = 0; k < 240; ++k) c.add(Mixture{1, 1, 1, 1, 1, 1, p, 1}, 0.01 + 0.98 * k / 239.0, f);
    for (int k = 0; k < 240; ++k) c.add(Mixture{1, 1.3, 0.7, 1, 1, 1, 0.0, 1}, 0.01 + 0.98 * k / 239.0, 0.3);
    const std::size_t n = c.Phi.size();
    const Result one = run(c, true, 1, 0, n);
    const Result two = run(c, true, 2, 0, n);
    std::size_t served = 0;
    for (std::size_t i = 0; i < n; ++i) served += one.status[i] == STATUS_OK && one.out[5][i] == 0.0;
    CHECK(served >= n * 9 / 10);
    for (std::size_t cut : {std::size_t(1), std::size_t(117), std::size_t(600)}) {
        const Result a = run(c, true, 2, 0, cut), b = run(c, true, 1, cut, n);
        for (std::size_t j = 0; j < OUTS.size(); ++j)
            for (std::size_t i = 0; i < n; ++i) {
                const double v = i < cut ? a.out[j][i] : b.out[j][i - cut];
                CHECK((v == one.out[j][i] || (std::isnan(v) && std::isnan(one.out[j][i]))));
                CHECK((two.out[j][i] == one.out[j][i] || (std::isnan(two.out[j][i]) && std::isnan(one.out[j][i]))));
            }
    }
}
