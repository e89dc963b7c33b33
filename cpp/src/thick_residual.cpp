#include "drumseg/thick_residual.hpp"

#include <algorithm>
#include <cmath>

namespace drumseg {

namespace {

// van Albada's limited slope from the one-sided differences a and b: ab (a + b) / (a^2 + b^2)
// where they agree in sign, 0 where they do not (no new extremum: monotone at fronts). Chosen
// over minmod, MC or superbee because it is smooth wherever a b > 0 (those have kinks at a = b,
// 2a = b, ...), so Newton sees one smooth residual except where a slope changes sign, and there
// the slope is continuous (-> 0 with a bounded derivative): Newton converges quadratically.
Lin van_albada(const Lin& a, const Lin& b) {
    const double av = a.v, bv = b.v, ab = av * bv;
    double s = 0.0, sa = 0.0, sb = 0.0;
    if (ab > 0.0) {
        const double q = av * av + bv * bv;
        s = ab * (av + bv) / q;
        sa = bv * bv * (bv * bv + 2.0 * ab - av * av) / (q * q);
        sb = av * av * (av * av + 2.0 * ab - bv * bv) / (q * q);
    }
    Lin r(s);  // both gradients kept, zero or not: the pattern must not depend on the values
    r.add_gradient(a, sa);
    r.add_gradient(b, sb);
    return r;
}

// (hi - lo) / h
Lin difference(const Lin& lo, const Lin& hi, double h) { return combine(1.0 / h, hi, -1.0 / h, lo); }

// The boundary value reached from a cell's value c over the distance dist (in eta) towards a face
// where J = 0 (the surface; the interface for x > 0): there dc/deta = (S delta / D) c (1 - c), the
// logistic equation, whose exact solution moves logit(c) by kb dist (down: +, up: -). Second order
// (J is O(h) within half a cell of the face), in (0, 1) for any kb (sharp fronts: no overshoot) and
// smooth in c; clamped to [0, 1] first, which only Newton's iterates outside it ever see.
Lin zero_flux_value(const Lin& c, double kb, double dist, bool down) {
    const double u = std::clamp(c.v, 0.0, 1.0), m = std::exp(-std::fmin(kb * dist, 700.0));
    const double inside = c.v >= 0.0 && c.v <= 1.0 ? 1.0 : 0.0;
    if (down) {
        const double q = u + (1.0 - u) * m;
        return apply(c, u / q, inside * m / (q * q));
    }
    const double q = u * m + 1.0 - u;
    return apply(c, u * m / q, inside * m / (q * q));
}

}  // namespace

ThickResidual::ThickResidual(const ThickGrid& grid, const ThickParams& params) : g_(grid), p_(params) {
    const double eps = g_.geometry.eps;
    const double S = params.Lambda * eps * eps, D = eps * eps * eps / params.Pe;
    seg_.resize(g_.nx);
    dif_.resize(g_.nx);
    kb_.resize(g_.nx);
    for (int i = 0; i < g_.nx; ++i) {
        const double dl = g_.delta_c[i], gamma = 2.0 * g_.Q_c[i] / (dl * dl);  // shear rate (THICK_LAYER.md 2)
        seg_[i] = S * gamma * g_.dx[i];
        dif_[i] = D * gamma * g_.dx[i] / dl;
        kb_[i] = S * dl / D;
    }
    cells_.resize(g_.cells());
    ge_.resize(g_.cells());
    gx_.resize(g_.cells());
    dep_.resize(g_.nh);
    in_.resize(g_.nh);
    make_scale();
}

void ThickResidual::slopes(const double* c) {
    const int n = g_.neta;
    for (std::size_t k = 0; k < g_.cells(); ++k) cells_[k] = Lin::unknown(static_cast<int>(k), c[k]);
    auto column = [&](int i, bool deposits) {
        const double top = g_.ec[0], bottom = 1.0 - g_.ec[n - 1];  // centre-to-boundary distances
        const Lin& last = cells_[g_.cell(i, n - 1)];
        // Below the bottom cell: for x > 0 the value where J = 0, which is also what is deposited;
        // for x < 0 the entering composition, what the mirrored column deposited.
        if (deposits) dep_[i - g_.nh] = zero_flux_value(last, kb_[i], bottom, true);
        const Lin& below_last = deposits ? dep_[i - g_.nh] : in_[g_.mirror(i) - g_.nh];
        for (int j = 0; j < n; ++j) {
            const Lin& cj = cells_[g_.cell(i, j)];
            const Lin a = j == 0 ? difference(zero_flux_value(cj, kb_[i], top, false), cj, top)
                                 : difference(cells_[g_.cell(i, j - 1)], cj, g_.ec[j] - g_.ec[j - 1]);
            const Lin b = j < n - 1 ? difference(cj, cells_[g_.cell(i, j + 1)], g_.ec[j + 1] - g_.ec[j])
                                    : difference(cj, below_last, bottom);
            ge_[g_.cell(i, j)] = p_.limited ? van_albada(a, b) : van_albada(a, b) * 0.0;
        }
    };
    for (int i = g_.nh; i < g_.nx; ++i) column(i, true);  // first: the deposits feed the columns x < 0
    for (int k = 0; k < g_.nh; ++k) {
        if (!p_.transient()) {
            in_[k] = dep_[k];  // steady: the bed circle returns what it received
        } else {
            in_[k] = dep_[k] * p_.inflow_b[k];  // every index kept (also for b = 0): a fixed pattern
            in_[k].v += p_.inflow_a[k];
        }
    }
    for (int i = 0; i < g_.nh; ++i) column(i, false);
    for (int i = 0; i < g_.nx; ++i)
        for (int j = 0; j < n; ++j) {
            if (i == 0 || i == g_.nx - 1) {  // end columns: first order (Q -> 0 there)
                gx_[g_.cell(i, j)] = Lin(0.0);
                continue;
            }
            const Lin a = difference(cells_[g_.cell(i - 1, j)], cells_[g_.cell(i, j)], g_.xc[i] - g_.xc[i - 1]);
            const Lin b = difference(cells_[g_.cell(i, j)], cells_[g_.cell(i + 1, j)], g_.xc[i + 1] - g_.xc[i]);
            gx_[g_.cell(i, j)] = p_.limited ? van_albada(a, b) : van_albada(a, b) * 0.0;
        }
}

void ThickResidual::add(int row, double coef, const Lin& value, double* R, std::vector<Triplet>* J) const {
    if (row == 0 && !p_.transient()) return;  // replaced by the inventory (steady state)
    R[row] += coef * value.v;
    if (J)
        for (int e = 0; e < value.n; ++e) J->push_back({row, value.idx[e], coef * value.d[e]});
}

void ThickResidual::x_faces(double* R, std::vector<Triplet>* J) const {
    for (int i = 1; i < g_.nx; ++i)  // the faces x = -1, 1 carry nothing (Q = 0)
        for (int j = 0; j < g_.neta; ++j) {
            const std::size_t up = g_.cell(i - 1, j);  // u > 0: upwind is the left cell
            const Lin value = combine(1.0, cells_[up], g_.xf[i] - g_.xc[i - 1], gx_[up]);
            const double F = g_.fx(i, j);
            add(static_cast<int>(up), -F, value, R, J);
            add(static_cast<int>(g_.cell(i, j)), F, value, R, J);
        }
}

void ThickResidual::eta_faces(double* R, std::vector<Triplet>* J) const {
    for (int i = 0; i < g_.nx; ++i) {
        const bool down = i >= g_.nh;  // the flow crosses eta faces downward for x > 0
        for (int j = 1; j < g_.neta; ++j) {
            const std::size_t above = g_.cell(i, j - 1), below = g_.cell(i, j);
            const Lin cm = combine(1.0, cells_[above], g_.ef[j] - g_.ec[j - 1], ge_[above]);
            const Lin cp = combine(1.0, cells_[below], g_.ef[j] - g_.ec[j], ge_[below]);
            // downward: F c_upwind + S gamma dx c^- (1 - c^+) - (D gamma dx / delta) dc/deta
            Lin room = apply(cp, 1.0 - cp.v, -1.0);  // 1 - c^+
            Lin G = combine(g_.fe(i, j), down ? cm : cp, seg_[i], product(cm, room));
            G = combine(1.0, G, -dif_[i], difference(cells_[above], cells_[below], g_.ec[j] - g_.ec[j - 1]));
            add(static_cast<int>(above), -1.0, G, R, J);
            add(static_cast<int>(below), 1.0, G, R, J);
        }
    }
}

void ThickResidual::interface_faces(double* R, std::vector<Triplet>* J) const {
    const int n = g_.neta;
    for (int i = 0; i < g_.nx; ++i) {
        // x > 0: out with what the bottom cell deposits; x < 0: in (F < 0) with what the mirrored
        // column deposited, carried along its bed circle (THICK_LAYER.md 3; in the transient what the
        // tube releases).
        const Lin& value = i >= g_.nh ? dep_[i - g_.nh] : in_[g_.mirror(i) - g_.nh];
        add(static_cast<int>(g_.cell(i, n - 1)), -g_.fe(i, n), value, R, J);
    }
}

void ThickResidual::inventory_row(double* R, std::vector<Triplet>* J, double* rest) const {
    const ThickGeometry& geo = g_.geometry;
    double sum = p_.Phi * geo.area_core() - p_.Phi * geo.fill * M_PI * geo.R * geo.R;
    if (rest) std::fill(rest, rest + g_.cells(), 0.0);
    for (std::size_t k = 0; k < g_.cells(); ++k) {
        sum += g_.area[k] * cells_[k].v;
        const int column = static_cast<int>(k) / g_.neta;
        if (column == g_.nh - 1 || column == g_.nh) {  // the sparse part: the two middle columns
            if (J) J->push_back({0, static_cast<int>(k), g_.area[k]});
        } else if (rest) {
            rest[k] += g_.area[k];
        }
    }
    for (int k = 0; k < g_.nh; ++k) {
        sum += g_.bed_area[k] * dep_[k].v;
        if (rest)
            for (int e = 0; e < dep_[k].n; ++e) rest[dep_[k].idx[e]] += g_.bed_area[k] * dep_[k].d[e];
    }
    R[0] = sum;
}

void ThickResidual::evaluate(const double* c, double* R, double* c_dep, std::vector<Triplet>* J, double* rest) {
    if (J) J->clear();
    for (std::size_t k = 0; k < g_.cells(); ++k) R[k] = 0.0;
    slopes(c);
    x_faces(R, J);
    eta_faces(R, J);
    interface_faces(R, J);
    if (!p_.transient()) inventory_row(R, J, rest);
    else if (rest) std::fill(rest, rest + g_.cells(), 0.0);
    if (c_dep)
        for (int k = 0; k < g_.nh; ++k) c_dep[k] = dep_[k].v;
}

double ThickResidual::inventory(const double* c, const double* c_dep) const {
    const ThickGeometry& geo = g_.geometry;
    double sum = p_.Phi * geo.area_core();
    for (std::size_t k = 0; k < g_.cells(); ++k) sum += g_.area[k] * c[k];
    for (int k = 0; k < g_.nh; ++k) sum += g_.bed_area[k] * c_dep[k];
    return sum;
}

void ThickResidual::make_scale() {
    scale_.assign(g_.cells(), 0.0);
    for (int i = 1; i < g_.nx; ++i)
        for (int j = 0; j < g_.neta; ++j) {
            scale_[g_.cell(i - 1, j)] += g_.fx(i, j);
            scale_[g_.cell(i, j)] += g_.fx(i, j);
        }
    for (int i = 0; i < g_.nx; ++i) {
        for (int j = 1; j < g_.neta; ++j) {
            const double t = std::fabs(g_.fe(i, j)) + seg_[i] + dif_[i] / (g_.ec[j] - g_.ec[j - 1]);
            scale_[g_.cell(i, j - 1)] += t;
            scale_[g_.cell(i, j)] += t;
        }
        scale_[g_.cell(i, g_.neta - 1)] += std::fabs(g_.fe(i, g_.neta));
    }
    const ThickGeometry& geo = g_.geometry;
    if (!p_.transient()) scale_[0] = p_.Phi * geo.fill * M_PI * geo.R * geo.R;  // the inventory row
}

}  // namespace drumseg
