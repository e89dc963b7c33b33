// The variance table (variance_table.hpp) for the surface scene (p = 0) in a map: served points
// within rtol of pred8 (the closed-form path at rtol 1e-12: Newton on pred8 and a quadrature,
// no ODE), s from 0.05 to 300 on both sides of 1, Phi from 1e-6 to 1 - 1e-6; phi_core, phi_wall
// and u0 bitwise those of the closed-form path; independent of the thread count.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <vector>

#include "drumseg/batch.hpp"
#include "drumseg/status.hpp"

using namespace drumseg;

namespace {

struct Map {
    std::vector<double> g, c_a, c_b, p, a, Phi, fill;
    std::vector<std::vector<double>> out;
    std::vector<int> status;
};

const std::vector<Output> OUTS = {Output::index, Output::phi_core, Output::phi_wall, Output::u0, Output::nfev};

void run(Map& m, double rtol, bool tables, int workers) {
    const std::size_t n = m.Phi.size();
    BatchParams P{m.g.data(), m.g.data(), m.g.data(), m.g.data(), m.c_a.data(), m.c_b.data(), m.p.data(),
                  m.a.data(), m.Phi.data(), m.fill.data(), n};
    m.out.assign(OUTS.size(), std::vector<double>(n));
    std::vector<double*> ptrs;
    for (auto& o : m.out) ptrs.push_back(o.data());
    m.status.assign(n, 0);
    SolveOptions opt;
    opt.rtol = rtol;
    solve_batch(P, opt, OUTS, ptrs.data(), m.status.data(), workers, tables);
}

bool same_bits(double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; }

}  // namespace

TEST_CASE("surface map through the variance table: within rtol of pred8", "[variance_table][surface]") {
    for (double rtol : {1e-6, 1e-9}) {
        Map m;
        for (double s : {0.05, 0.4, 0.97, 1.03, 3.0, 30.0, 300.0})
            for (int k = 0; k < 24; ++k) {  // a map's run: one mixture, Phi ascending
                const double Phi = k < 12 ? 1e-6 * std::pow(0.5e6, k / 11.0) : 1.0 - 1e-6 * std::pow(0.5e6, (23 - k) / 11.0);
                m.g.push_back(1.0), m.c_a.push_back(s), m.c_b.push_back(1.0), m.p.push_back(0.0);
                m.a.push_back(1.0), m.Phi.push_back(Phi), m.fill.push_back(0.5);
            }
        Map ref = m;
        run(m, rtol, true, 2);
        run(ref, 1e-12, false, 2);  // closed form (method auto: pred8)
        Map plain = m;
        run(plain, rtol, false, 1);
        int served = 0, interpolated = 0;
        for (std::size_t i = 0; i < m.Phi.size(); ++i) {
            INFO("rtol " << rtol << " s " << m.c_a[i] << " Phi " << m.Phi[i] << " index " << m.out[0][i] << " pred8 "
                         << ref.out[0][i] << " nfev " << m.out[4][i]);
            REQUIRE(m.status[i] == STATUS_OK);
            CHECK(std::fabs(m.out[0][i] - ref.out[0][i]) <= rtol * ref.out[0][i]);
            for (std::size_t j : {1u, 2u, 3u}) CHECK(same_bits(m.out[j][i], plain.out[j][i]));
            served += m.out[4][i] < plain.out[4][i];
            interpolated += m.out[4][i] == 0;  // by an interval's Hermite interpolant (no ODE step)
        }
        INFO("served " << served << " of " << m.Phi.size() << ", " << interpolated << " by interpolation");
        CHECK(served >= static_cast<int>(m.Phi.size()) / 3);  // the rest: next to the unstable end, or s near 1
        CHECK(interpolated >= served / 2);  // so that the checks above hold the interpolants to pred8
        Map one = m;
        run(one, rtol, true, 1);
        for (std::size_t i = 0; i < m.Phi.size(); ++i)
            for (std::size_t j = 0; j < OUTS.size(); ++j) CHECK(same_bits(one.out[j][i], m.out[j][i]));
    }
}
