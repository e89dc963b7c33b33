#include "drumseg/variance_table.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <array>
#include <cmath>
#include <stdexcept>

#include "drumseg/gsl_errors.hpp"
#include "drumseg/metrics.hpp"

namespace drumseg {

namespace {

constexpr double W_FIRST = 1e-9;    // first try for the start, |u0 - u_f| = w_s
constexpr double W_START_MAX = 1e-2;
constexpr double R_START = 1000.0;  // stiffness w/|g| accepted at the start
constexpr double R_POINT = 200.0;   // ... and at a point: beyond, a point costs more here than alone
constexpr double DZ = 0.125;        // node spacing in z = ln w
constexpr std::size_t NMAX = 4000;  // steps per node interval or per point

struct Rhs {
    const Closure* closure;
    double u_f;
    int side;
    std::size_t nfev = 0;
};

// g = phi(u) - u at u = u_f + side w.
double g_at(const Closure& c, double u_f, int side, double w) {
    const double u = u_f + side * w;
    const ClosurePoint p = c.at(u, 0.0, false);
    return p.exists ? p.phi - u : NAN;
}

// y = {B, 1 + D}: dB/dz = side w (g - B/g), dD/dz = w/|g| (the damping of the start's error).
int table_rhs(double z, const double y[], double dydt[], void* params) {
    Rhs& r = *static_cast<Rhs*>(params);
    ++r.nfev;
    const double w = std::exp(z);
    const double g = g_at(*r.closure, r.u_f, r.side, w);
    // On the way to u_f, g has the sign of `side` (du/dt = -g points to u_f) and is not 0.
    if (!(std::isfinite(g) && g * r.side > 0)) return GSL_EBADFUNC;
    dydt[0] = r.side * w * (g - y[0] / g);
    dydt[1] = w / std::fabs(g);
    return GSL_SUCCESS;
}

}  // namespace

struct VarianceTable::Impl {
    Closure closure;
    double u_f, rtol;
    int side;
    Rhs rhs;
    gsl_odeiv2_system sys{table_rhs, nullptr, 2, &rhs};
    gsl_odeiv2_driver* driver = nullptr;
    double z_s = 0.0, B_s = 0.0;
    bool usable = false;
    std::vector<std::array<double, 2>> nodes;  // {B, 1 + D} at z_s + j DZ
    bool nodes_end = false;                    // no further node can be reached

    Impl(const Closure& c, double uf, int sd, double rt) : closure(c), u_f(uf), rtol(rt), side(sd), rhs{&closure, uf, sd} {}
    ~Impl() {
        if (driver) gsl_odeiv2_driver_free(driver);
    }

    double stiffness(double w) const {
        const double g = g_at(closure, u_f, side, w);
        return std::isfinite(g) && g * side > 0 ? w / std::fabs(g) : HUGE_VAL;
    }

    // One deterministic integration from z0 to z1 (fresh driver state).
    bool advance(double z0, double z1, double y[2]) {
        gsl_odeiv2_driver_reset(driver);
        gsl_odeiv2_driver_reset_hstart(driver, std::fmin(DZ, z1 - z0));
        double z = z0;
        return z1 <= z0 || gsl_odeiv2_driver_apply(driver, &z, z1, y) == GSL_SUCCESS;
    }

    // Nodes up to index j; false if they cannot be reached.
    bool extend_to(std::size_t j) {
        while (nodes.size() <= j) {
            if (nodes_end) return false;
            const std::size_t k = nodes.size() - 1;
            std::array<double, 2> y = nodes[k];
            const double z0 = z_s + k * DZ;
            if (!advance(z0, z0 + DZ, y.data()) || !(y[0] >= 0.0)) {
                nodes_end = true;
                return false;
            }
            nodes.push_back(y);
        }
        return true;
    }
};

VarianceTable::VarianceTable(const Closure& closure, double u_f, int side, double rtol)
    : impl_(new Impl(closure, u_f, side, rtol)) {
    disable_gsl_abort();
    if (!closure.equal_amplification()) throw std::invalid_argument("VarianceTable needs equal amplification");
    Impl& im = *impl_;
    // Relative control on B (it spans many decades near u_f); rtol/4 leaves room for the
    // start and the short step to the point.
    im.driver = gsl_odeiv2_driver_alloc_y_new(&im.sys, gsl_odeiv2_step_rk8pd, DZ, 0.0, rtol / 4);
    if (!im.driver) throw std::runtime_error("GSL could not allocate the ODE driver");
    gsl_odeiv2_driver_set_nmax(im.driver, NMAX);
    // Start as close to u_f as the stiffness allows, from the local solution: with
    // g ~ k w, B ~ k^2 w^2 / (2k + 1) = g^2 / (1 + 2|g|/w); the same formula gives the
    // leading term p^2 w^4 where g ~ p w^2 (percolation at u_f = 0).
    double w = W_FIRST;
    while (im.stiffness(w) > R_START && w < W_START_MAX) w *= 2;
    const double g = g_at(closure, u_f, side, w);
    if (!(std::isfinite(g) && g * side > 0)) return;
    im.z_s = std::log(w);
    im.B_s = g * g / (1.0 + 2.0 * std::fabs(g) / w);
    im.nodes.push_back({im.B_s, 1.0});
    im.usable = true;
}

VarianceTable::~VarianceTable() = default;

bool VarianceTable::matches(const Mixture& m, double u_f, int side, double rtol) const {
    return impl_->closure.mixture() == m && impl_->u_f == u_f && impl_->side == side && impl_->rtol == rtol;
}

bool VarianceTable::variance(double u0, double* B, std::size_t* nfev) {
    Impl& im = *impl_;
    *nfev = 0;
    if (!im.usable) return false;
    const double w = im.side * (u0 - im.u_f);
    if (!(w > 0.0) || im.stiffness(w) > R_POINT) return false;
    const double z = std::log(w);
    if (z < im.z_s) return false;
    const std::size_t j = static_cast<std::size_t>(std::floor((z - im.z_s) / DZ));
    if (!im.extend_to(j)) return false;
    std::array<double, 2> y = im.nodes[j];
    im.rhs.nfev = 0;
    const bool ok = im.advance(im.z_s + j * DZ, z, y.data());
    *nfev = im.rhs.nfev;
    if (!ok || !(y[0] >= 0.0)) return false;
    // The start value's error (at most B_s) has decayed by e^{-D} since: below rtol/100?
    if (im.B_s * std::exp(-(y[1] - 1.0)) > 1e-2 * im.rtol * y[0]) return false;
    *B = y[0];
    return true;
}

bool VarianceTables::metrics(const Mixture& m, double Phi, double rtol, Metrics* out, std::size_t* nfev) {
    // p >= 0 only: for p < 0 the closure's layer near u = 1 is below double resolution
    // (docs/limits.md), where the ODE path's conservation check is needed. p = 0 is the surface
    // scene (pred8's closed form per point, ~120 quadrature nodes; the table: one short step).
    if (!(m.p >= 0.0 && m.p <= 700.0) || !(Phi > 0.0 && Phi < 1.0)) return false;
    const Closure closure(m);  // validates
    if (!closure.equal_amplification()) return false;
    const double u_f = closure.wall_limit(Phi);
    if (!std::isfinite(u_f) || u_f == Phi) return false;
    const int side = Phi > u_f ? +1 : -1;
    VarianceTable* table = nullptr;
    for (auto& t : tables_)
        if (t->matches(m, u_f, side, rtol)) table = t.get();
    if (!table) {
        auto fresh = std::make_unique<VarianceTable>(closure, u_f, side, rtol);
        table = fresh.get();
        if (tables_.size() < CAPACITY) tables_.push_back(std::move(fresh));
        else tables_[next_++ % CAPACITY] = std::move(fresh);
    }
    double B = 0.0;
    if (!table->variance(Phi, &B, nfev)) return false;
    out->u0 = Phi;  // exact at half fill (MODEL.md section 4)
    out->index = index_of_variance(B, Phi);  // B: the bed variance at half fill (no dead core)
    out->lacey = 1.0 - out->index * out->index;
    out->phi_core = closure.at(Phi, 0.0, false).phi;
    out->phi_wall = closure.at(u_f, HUGE_VAL, false).phi;
    out->asymmetry = 0.0;
    out->loading_residual = NAN;  // not computed here
    return true;
}

}  // namespace drumseg
