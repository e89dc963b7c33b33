#include "drumseg/label_exchange.hpp"

#include <cfloat>
#include <cmath>
#include <cstddef>

#include "drumseg/numerics.hpp"
#include "drumseg/solver.hpp"

namespace drumseg {

Mixture labels_exchanged(const Mixture& m) {
    const double c_ratio = m.p == 0.0 ? m.c_b : std::exp(std::log(m.c_b) - std::log(m.c_a) - m.p);
    return Mixture{m.g_bb, m.g_ba, m.g_ab, m.g_aa, c_ratio, m.p == 0.0 ? m.c_a : 1.0, m.p, m.a};
}

Flow labels_exchanged(const Flow& f) { return Flow{f.g, f.theta_b, f.theta_a, f.mu_b, f.mu_a, f.lam}; }

bool exchanges_labels(const Mixture& m, const Closure& closure, double Phi, bool method_is_closed_form) {
    if (!(Phi > 0.5) || method_is_closed_form) return false;
    if (m.p == 0.0) return true;
    if (!(closure.equal_amplification() && m.p > 0.0 && m.p < 700.0)) return false;
    const double c = labels_exchanged(m).c_a;
    return c >= DBL_MIN && c <= DBL_MAX;
}

void map_back_exchanged(Solution& s, const Mixture& m) {
    for (double& u : s.u_alpha) u = 1.0 - u;
    for (double& phi : s.phi_alpha) phi = 1.0 - phi;
    Metrics& mt = s.metrics;
    mt.u0 = 1.0 - mt.u0;
    mt.phi_core = 1.0 - mt.phi_core;
    mt.phi_wall = 1.0 - mt.phi_wall;
    mt.loading_residual = -mt.loading_residual;
    if (m.p == 0.0) return;
    const Closure original(m);
    for (std::size_t k = 0; k < s.x.size(); ++k) {
        if (!std::isfinite(s.u_alpha[k])) continue;
        const ClosurePoint c = original.at(s.u_alpha[k], q_of_x(s.x[k]));
        s.F[k] = c.F;
        s.psi[k] = c.psi;
        s.valid[k] = c.valid;
    }
}

}  // namespace drumseg
