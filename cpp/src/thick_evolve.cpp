#include "drumseg/thick_evolve.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "drumseg/format.hpp"
#include "drumseg/status.hpp"
#include "drumseg/thick_evolve_tube.hpp"
#include "drumseg/thick_grid.hpp"
#include "drumseg/thick_jacobian.hpp"
#include "drumseg/thick_outputs.hpp"
#include "drumseg/thick_residual.hpp"
#include "drumseg/thick_solve.hpp"

namespace drumseg {

namespace {

// SDIRK2 (Alexander 1977): stages at t + GAMMA dt and t + dt, weights b = (1 - GAMMA, GAMMA), the
// second stage's value the step's result (stiffly accurate).
constexpr double GAMMA = 1.0 - M_SQRT1_2;

void check(bool ok, const std::string& what, double value) {
    if (!ok) throw std::invalid_argument(what + ", got " + format_number(value));
}

// The layer's implicit stages: area (c - c_n) / h = R(c; inflow) + extra, h = GAMMA dt, by a chord
// Newton on ThickJacobian (J - area / h), the factorisation kept while it converges.
class Stages {
public:
    Stages(const ThickGrid& g, const ThickParams& p, double ntol)
        : g_(g), a_(g.nh, 0.0), b_(g.nh, 0.0), p_(with_inflow(p)), res_(g_, p_), ntol_(ntol),
          G_(g.cells()), Rt_(g.cells()), dept_(g.nh), diag_(g.cells()) {}

    double* a() { return a_.data(); }
    double* b() { return b_.data(); }
    // The deposits (grid.nh) of the field c: they depend on c alone, not on the inflow.
    void deposits(const std::vector<double>& c, std::vector<double>& dep) {
        res_.evaluate(c.data(), Rt_.data(), dep.data(), nullptr);
        ++evaluations;
    }
    // Solves the stage from the predictor in c by chord steps d = -(J - area / h)^-1 G, at least one
    // (so that a predictor's error in the stiff cells is removed by the implicit matrix, never
    // accepted because its residual looks small), until the last step is <= ntol in every cell. On
    // success c, R, dep and G are the evaluation at the returned c.
    bool solve(const std::vector<double>& cn, const std::vector<double>* extra, double h, std::vector<double>& c,
               std::vector<double>& R, std::vector<double>& dep) {
        const int n = static_cast<int>(g_.cells());
        int refactors = 0;
        if (!(fact_h_ > 0.0) || std::fabs(h / fact_h_ - 1.0) > 0.25) {
            if (!refactor(c, h)) return false;
            ++refactors;
        }
        double prev = std::numeric_limits<double>::infinity();
        Eigen::VectorXd rhs(n), d(n);
        for (int it = 0; it < 40; ++it) {
            res_.evaluate(c.data(), R.data(), dep.data(), nullptr);
            ++evaluations;
            for (int k = 0; k < n; ++k) {
                G_[k] = R[k] - g_.area[k] * (c[k] - cn[k]) / h + (extra ? (*extra)[k] : 0.0);
                rhs[k] = -G_[k];
            }
            if (it > 0 && prev <= ntol_) return in_bounds(c);
            d = jac_.solve(rhs);
            double step = d.lpNorm<Eigen::Infinity>();
            if (!std::isfinite(step)) return false;
            if (it > 0 && step > 0.5 * prev) {  // slow: a fresh Jacobian at this iterate
                if (refactors >= 2 || !refactor(c, h)) return false;
                ++refactors;
                d = jac_.solve(rhs);
                step = d.lpNorm<Eigen::Infinity>();
                if (!std::isfinite(step)) return false;
            }
            prev = step;
            for (int k = 0; k < n; ++k) c[k] += d[k];
        }
        return false;
    }
    // After the last stage: the layer's change must be exactly the step's quadrature of the fluxes
    // (which the tubes' bookkeeping matches) for the inventory to hold to rounding; the Newton
    // residual G leaves it short by h sum(G), an amount of alpha (|.| <= ntol times the layer's area).
    // It is put back uniformly, c += h sum(G) / sum(area), a shift <= ntol. (Not cell by cell,
    // c += h G / area: that is an explicit step, which multiplies the iterate's error in the stiff
    // cells by h J / area, thousands at the thin ends.)
    void conserve(std::vector<double>& c, double h) const {
        double defect = 0.0, area = 0.0;
        for (std::size_t k = 0; k < g_.cells(); ++k) {
            defect += h * G_[k];
            area += g_.area[k];
        }
        for (double& v : c) v += defect / area;
    }
    // The stiff filter of an error estimate e (Hairer & Wanner II, IV.8; Shampine): e <- (area - h J)^-1 area e
    // with the current factorisation of J - area / h. The raw estimate GAMMA dt (f2 - f1) is dominated by
    // the layer's stiff modes (which the L-stable stages damp, not resolve) and would force tiny steps
    // wherever they are excited (the start: c = Phi is not a slow state); filtered, it measures the
    // error of the slow modes that carry the transient.
    void filter(std::vector<double>& e) const {
        const int n = static_cast<int>(g_.cells());
        Eigen::VectorXd rhs(n);
        for (int k = 0; k < n; ++k) rhs[k] = -g_.area[k] * e[k] / fact_h_;
        const Eigen::VectorXd y = jac_.solve(rhs);
        for (int k = 0; k < n; ++k) e[k] = y[k];
    }
    std::size_t evaluations = 0, factorizations = 0;

private:
    const ThickGrid& g_;
    std::vector<double> a_, b_;  // the inflow: a + b * deposit (ThickParams' transient mode)
    ThickParams p_;
    ThickResidual res_;
    ThickJacobian jac_;
    double ntol_, fact_h_ = 0.0;
    std::vector<double> G_, Rt_, dept_, diag_;
    std::vector<Triplet> trip_;

    ThickParams with_inflow(ThickParams p) const {
        p.inflow_a = a_.data();
        p.inflow_b = b_.data();
        return p;
    }
    bool refactor(const std::vector<double>& c, double h) {
        res_.evaluate(c.data(), Rt_.data(), dept_.data(), &trip_);
        ++evaluations;
        for (std::size_t k = 0; k < g_.cells(); ++k) diag_[k] = -g_.area[k] / h;
        jac_.load(trip_, g_, diag_.data());
        ++factorizations;
        fact_h_ = jac_.factorize() ? h : 0.0;
        return fact_h_ > 0.0;
    }
    static bool in_bounds(const std::vector<double>& c) {
        for (double v : c)
            if (!(v >= -1e-9 && v <= 1.0 + 1e-9)) return false;
        return true;
    }
};

// One run: the layer, the tubes, the step control and the outputs.
class Run {
public:
    Run(const ThickGrid& g, const ThickParams& p, const ThickEvolveOptions& o, ThickEvolveResult& r)
        : g_(g), p_(p), o_(o), r_(r), st_(g, p, 0.2 * o.rtol) {
        const int n = static_cast<int>(g.cells());
        c_.assign(n, p.Phi);
        for (int k = 0; k < g.nh; ++k)
            tubes_.emplace_back(g.bed_area[k] / g.bed_flux[k], o.phi0 ? (*o.phi0)[k] : p.Phi);
        dep_.resize(g.nh);
        st_.deposits(c_, dep_);
        for (auto* v : {&c1_, &c2_, &R1_, &R2_, &extra_, &e_}) v->assign(n, 0.0);
        for (auto* v : {&dep1_, &dep2_, &in1_, &over_, &known_}) v->assign(g.nh, 0.0);
        const ThickGeometry& geo = g.geometry;
        grains_ = geo.fill * M_PI * geo.R * geo.R;
        inventory0_ = inventory();
    }

    void run(double revolutions) {
        const std::size_t n_out = o_.n_out;
        const double T = 2.0 * M_PI * revolutions;
        r_.revolution.resize(n_out);
        for (std::size_t j = 0; j < n_out; ++j) r_.revolution[j] = revolutions * j / (n_out - 1);
        record(0);
        if (r_.status < 0) return fail_from(1);
        r_.index_start = r_.index[0];
        double t = 0.0, dt = std::min(1e-2, o_.dt_max);
        std::size_t j = 1, attempts = 0;
        while (j < n_out) {
            const double t_out = T * j / (n_out - 1);
            // Equal steps of at most dt up to the next output time: no sliver before it, and one
            // matrix for all of them.
            const double left = t_out - t, parts = std::max(1.0, std::ceil(left / dt - 1e-9));
            const bool landing = parts == 1.0;
            const double step = left / parts;
            if (++attempts > o_.max_steps) {
                r_.status = STATUS_THICK_NEWTON;
                r_.message = "thick transient: more than max_steps = " + std::to_string(o_.max_steps) +
                             " steps before revolution " + format_number(t / (2.0 * M_PI));
                return fail_from(j);
            }
            double err = 0.0;
            if (!attempt(step, err)) {  // a stage did not converge, or left [0, 1]: a shorter step
                ++r_.rejected;
                ++r_.failed;
                dt = 0.25 * step;
                if (dt < 1e-10) {
                    r_.status = STATUS_THICK_NEWTON;
                    r_.message = "thick transient: Newton failed at revolution " + format_number(t / (2.0 * M_PI)) +
                                 " even with a step of " + format_number(step) + " / omega";
                    return fail_from(j);
                }
                continue;
            }
            const double factor = std::clamp(0.9 / std::sqrt(std::max(err, 1e-12)), 0.2, 2.0);
            if (err > 1.0) {
                ++r_.rejected;
                dt = step * factor;
                continue;
            }
            accept(step);
            t = landing ? t_out : t + step;
            double next = step * factor;
            if (factor >= 1.0) next = std::max(next, dt);  // a step shortened to land says little
            if (next >= dt && next <= 1.5 * dt) next = dt;  // keep the factorisation
            dt = std::min(next, o_.dt_max);
            if (landing) {
                record(j);
                if (r_.status < 0) return fail_from(j + 1);
                ++j;
            }
        }
        r_.c = c_;
        counters();
    }

private:
    const ThickGrid& g_;
    ThickParams p_;
    const ThickEvolveOptions& o_;
    ThickEvolveResult& r_;
    Stages st_;
    std::vector<BedTube> tubes_;
    std::vector<double> c_, dep_;  // the layer now and its deposits
    std::vector<double> c1_, c2_, R1_, R2_, extra_, e_, dep1_, dep2_, in1_, over_, known_;
    double grains_ = 0.0, inventory0_ = 0.0;

    double inventory() const {
        double s = p_.Phi * g_.geometry.area_core();
        for (std::size_t k = 0; k < g_.cells(); ++k) s += g_.area[k] * c_[k];
        for (int k = 0; k < g_.nh; ++k) s += g_.bed_flux[k] * tubes_[k].content();
        return s;
    }

    // What each tube releases over the step [t, t + step] is its oldest `step` of content (for
    // tau < step, all of it and the first step - tau of this step's own parcel), of mean m; the layer
    // gets it as the stage values in1 (at t + GAMMA step) and in2 (at t + step) with
    // (1 - GAMMA) in1 + GAMMA in2 = m, so it receives exactly what the tube gives up. in1 = in2 = m:
    // the release's exact integral over the step, its distribution inside the step left out (second
    // order where the layer's response is slow; point values from the parcels with in2 =
    // (m - (1 - GAMMA) in1) / GAMMA were tried and are unstable at steps of ~1/omega: the 1/GAMMA
    // multiplies any mismatch between the parcels' point values and their means, round the loop
    // layer -> tube -> layer, until Lambda = 0 left c = Phi by 1e-5 after 5 revolutions).
    // A tube shorter than the step releases part of this step's own deposit, unknown before the
    // stages: stage 1 takes it at the deposit now (dep_n), and stage 2's in2 closes the balance with
    // the step's own quadrature mean of the deposit, linear in stage 2's deposit (implicit).
    void stage1_inflow(double step) {
        for (int k = 0; k < g_.nh; ++k) {
            const BedTube& tube = tubes_[k];
            over_[k] = std::max(0.0, step - tube.tau());
            known_[k] = tube.integral(std::min(step, tube.tau()));
            st_.a()[k] = (known_[k] + over_[k] * dep_[k]) / step;
            st_.b()[k] = 0.0;
        }
    }

    void stage2_inflow(double step) {
        for (int k = 0; k < g_.nh; ++k) {
            in1_[k] = st_.a()[k] + st_.b()[k] * dep1_[k];
            const double over = over_[k] / step;
            // (1 - GAMMA) in1 + GAMMA in2 = (known + over_k ((1 - GAMMA) dep1 + GAMMA dep2)) / step
            st_.a()[k] = (known_[k] / step + over * (1.0 - GAMMA) * dep1_[k] - (1.0 - GAMMA) * in1_[k]) / GAMMA;
            st_.b()[k] = over;
        }
    }

    bool attempt(double step, double& err) {
        const int n = static_cast<int>(g_.cells());
        const double h = GAMMA * step;
        stage1_inflow(step);
        // Predictors from this step's own states only (c_n, then stage 1's slope): a predictor from the
        // last step's rate carries that step's Newton error (<= ntol) into this one, a noise that then
        // never dies out (Lambda = 0 left c = Phi by ~1e-6).
        c1_ = c_;
        if (!st_.solve(c_, nullptr, h, c1_, R1_, dep1_)) return false;
        stage2_inflow(step);
        for (int k = 0; k < n; ++k) {
            extra_[k] = (1.0 - GAMMA) / GAMMA * R1_[k];
            c2_[k] = c_[k] + (c1_[k] - c_[k]) / GAMMA;
        }
        if (!st_.solve(c_, &extra_, h, c2_, R2_, dep2_)) return false;
        for (int k = 0; k < g_.nh; ++k) {
            const double in2 = st_.a()[k] + st_.b()[k] * dep2_[k];
            if (!(in2 >= -1e-9 && in2 <= 1.0 + 1e-9)) return false;
        }
        st_.conserve(c2_, h);
        // The embedded first-order estimate: c_n + step f1 against the step's c, = GAMMA step (f2 - f1).
        for (int k = 0; k < n; ++k) e_[k] = GAMMA * step * (R2_[k] - R1_[k]) / g_.area[k];
        st_.filter(e_);
        double sum = 0.0;
        for (int k = 0; k < n; ++k) sum += e_[k] * e_[k];
        err = std::sqrt(sum / n) / o_.rtol;
        return std::isfinite(err);
    }

    void accept(double step) {
        for (int k = 0; k < g_.nh; ++k) tubes_[k].advance(step, (1.0 - GAMMA) * dep1_[k] + GAMMA * dep2_[k]);
        c_.swap(c2_);
        st_.deposits(c_, dep_);
        ++r_.steps;
        r_.dt_min = r_.steps == 1 ? step : std::min(r_.dt_min, step);
        r_.dt_max = r_.steps == 1 ? step : std::max(r_.dt_max, step);
        const double e = std::fabs(inventory() - inventory0_) / (std::min(p_.Phi, 1.0 - p_.Phi) * grains_);
        r_.inventory_error = std::max(r_.inventory_error, e);
    }

    // The outputs at output time j from the layer and the tubes' means (thick_outputs, as for a
    // steady field: a tube's mean is its circle's arc mean, THICK_LAYER.md 5).
    void record(std::size_t j) {
        ThickField f;
        f.c = c_;
        f.c_dep.resize(g_.nh);
        for (int k = 0; k < g_.nh; ++k) f.c_dep[k] = tubes_[k].mean();
        ThickSolution s;
        const int status = thick_outputs(g_, p_, f, nullptr, 1e-10, s);
        if (j == 0) {
            r_.x = s.x;
            r_.r_inner = s.r_inner;
            r_.index.assign(o_.n_out, NAN);
            r_.index_drum.assign(o_.n_out, NAN);
            r_.phi.assign(o_.n_out * s.x.size(), NAN);
            r_.phi_inner.assign(o_.n_out * s.r_inner.size(), NAN);
        }
        if (!status_success(status)) {
            r_.status = status;
            r_.message = "thick transient: an output failed its check (inventory, a metric outside [0, 1]) at "
                         "revolution " + format_number(r_.revolution[j]);
            return;
        }
        r_.index[j] = s.index;
        r_.index_drum[j] = s.index_drum;
        std::copy(s.phi_alpha.begin(), s.phi_alpha.end(), r_.phi.begin() + j * s.x.size());
        std::copy(s.phi_inner.begin(), s.phi_inner.end(), r_.phi_inner.begin() + j * s.r_inner.size());
    }

    void counters() {
        r_.evaluations = st_.evaluations;
        r_.factorizations = st_.factorizations;
    }

    void fail_from(std::size_t j) {
        counters();
        for (std::size_t q = j; q < o_.n_out; ++q) {
            r_.index[q] = r_.index_drum[q] = NAN;
            std::fill(r_.phi.begin() + q * r_.x.size(), r_.phi.begin() + (q + 1) * r_.x.size(), NAN);
            std::fill(r_.phi_inner.begin() + q * r_.r_inner.size(), r_.phi_inner.begin() + (q + 1) * r_.r_inner.size(),
                      NAN);
        }
        r_.c.assign(g_.cells(), NAN);
    }
};

void validate(double eps, double Lambda, double Pe, double Phi, double fill, double revolutions,
              const ThickEvolveOptions& o) {
    ThickOptions so;
    so.nx = o.nx;
    so.neta = o.neta;
    validate_thick(eps, Lambda, Pe, Phi, fill, so);
    check(std::isfinite(revolutions) && revolutions > 0.0 && revolutions <= 1e5,
          "revolutions must be in (0, 1e5] (length of the run in turns of the drum)", revolutions);
    check(o.n_out >= 2 && o.n_out <= 1000000, "n_out must be in [2, 1e6] (output times)", static_cast<double>(o.n_out));
    check(std::isfinite(o.rtol) && o.rtol >= 1e-10 && o.rtol <= 0.1,
          "rtol must be in [1e-10, 0.1] (local error per step of the compositions)", o.rtol);
    check(std::isfinite(o.dt_max) && o.dt_max > 0.0 && o.dt_max <= 10.0, "dt_max must be in (0, 10] (1/omega)",
          o.dt_max);
    check(o.max_steps >= 1, "max_steps must be >= 1", static_cast<double>(o.max_steps));
}

// phi0: one composition per bed tube, in [0, 1], whose bed mean (dead core at Phi) is Phi, since the
// transient conserves the inventory and the layer starts at Phi.
void validate_phi0(const std::vector<double>& phi0, const ThickGrid& g, double Phi) {
    if (phi0.size() != static_cast<std::size_t>(g.nh))
        throw std::invalid_argument("phi0 must hold one value per bed tube (" + std::to_string(g.nh) +
                                    " at this grid: nx / 2), got " + std::to_string(phi0.size()));
    double alpha = 0.0, area = 0.0;
    for (int k = 0; k < g.nh; ++k) {
        check(phi0[k] >= 0.0 && phi0[k] <= 1.0, "phi0 must hold compositions in [0, 1]", phi0[k]);
        alpha += g.bed_area[k] * phi0[k];
        area += g.bed_area[k];
    }
    check(std::fabs(alpha / area - Phi) <= 1e-9,
          "phi0's bed mean (area-weighted over the tubes) must equal Phi = " + format_number(Phi) +
              " (the layer starts at Phi and the inventory is conserved)",
          alpha / area);
}

}  // namespace

ThickEvolveResult thick_evolve(double eps, double Lambda, double Pe, double Phi, double fill, double revolutions,
                               const ThickEvolveOptions& o) {
    validate(eps, Lambda, Pe, Phi, fill, revolutions, o);
    ThickEvolveResult r;
    r.nx = o.nx ? o.nx : THICK_DEFAULT_NX;
    r.neta = o.neta ? o.neta : THICK_DEFAULT_NETA;
    ThickGrid grid;
    try {
        grid = make_thick_grid(make_thick_geometry(eps, fill), r.nx, r.neta);
    } catch (const std::runtime_error&) {
        r.status = STATUS_THICK_GEOMETRY;
        r.message = status_message(r.status);
        return r;
    }
    if (o.phi0) validate_phi0(*o.phi0, grid, Phi);
    r.tube_x1.assign(grid.xc.begin() + grid.nh, grid.xc.end());
    r.tube_area = grid.bed_area;
    r.tube_flux = grid.bed_flux;
    for (int k = 0; k < grid.nh; ++k) r.tube_tau.push_back(grid.bed_area[k] / grid.bed_flux[k]);
    // The steady state of the same grid and inventory: the fixed point the transient settles on.
    ThickOptions so;
    so.nx = r.nx;
    so.neta = r.neta;
    const ThickSolution steady = thick_solve(eps, Lambda, Pe, Phi, fill, nullptr, so);
    r.steady_status = steady.status;
    r.phi_steady = steady.phi_alpha;
    r.index_steady = steady.index;
    r.index_drum_steady = steady.index_drum;
    r.status = STATUS_OK;
    r.message = status_message(STATUS_OK);
    Run run(grid, ThickParams{Lambda, Pe, Phi}, o, r);
    run.run(revolutions);
    return r;
}

}  // namespace drumseg
