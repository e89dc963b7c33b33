#include "drumseg/shooting.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include "drumseg/numerics.hpp"

namespace drumseg {

namespace {

// Relative excess of the minority species in the circulating bed: its own integral when
// alpha is the majority (1 - Phi carries the digits there), so increasing in u0 either way.
double loading_excess_of(const HalfResult& r, double Phi, const Fill& fill) {
    const double half_area = fill.area_circ / 2;
    if (Phi <= 0.5) return (r.M1 - Phi * half_area) / (Phi * half_area);
    const double Phi_c = 1.0 - Phi;
    return -(r.M1c - Phi_c * half_area) / (Phi_c * half_area);
}

// d f / d y0 of loading_excess_of at y0 = logit(u0), from the half's sensitivity (NaN without it).
double loading_excess_slope(const HalfResult& r, double Phi, const Fill& fill, double u0) {
    const double half_area = fill.area_circ / 2;
    const double df_du0 = Phi <= 0.5 ? r.dM1_du0 / (Phi * half_area) : -r.dM1c_du0 / ((1.0 - Phi) * half_area);
    return df_du0 * u0 * (1.0 - u0);
}

double loading_excess(double y0, void* params) {
    auto& s = *static_cast<Shooting*>(params);
    for (int k = 0; k < 2; ++k)
        if (s.y_last[k] == y0) return s.f_last[k];
    const double u0 = sigmoid(y0);
    const HalfResult r = s.path->half(*s.closure, u0, +1, nullptr, nullptr, 0, *s.fill, s.Phi, LOADING_M1);
    s.nfev += r.nfev;
    ++s.evaluations;
    // An unphysical deposition half has no loading: the root solve cannot succeed.
    if (r.status != STATUS_OK) s.status = combine_status(s.status, r.status);
    const double f = loading_excess_of(r, s.Phi, *s.fill);
    s.slope_last = loading_excess_slope(r, s.Phi, *s.fill, u0);
    s.r_last = r;
    s.y_last[1] = s.y_last[0];
    s.f_last[1] = s.f_last[0];
    s.y_last[0] = y0;
    s.f_last[0] = f;
    return f;
}

bool usable_slope(double g) { return std::isfinite(g) && g > 0; }  // f increases with u0

int failed_status(const Shooting& sh) { return sh.status > 0 ? STATUS_BED_UNDEFINED : STATUS_SHOOTING_FAILED; }

// Newton on u0 (iterates kept as y0 = logit(u0)) with the slope from the sensitivity (f increases
// with y0), safeguarded:
// a step leaving the bracket known so far is a bisection, a step towards an unknown side at most
// `reach` (doubled each time it is hit). The stop rule is Brent's (shoot_brent): the loading holds at
// the latest evaluation to 1e-3 rtol of the minority's inventory, or the bracket is 1e-2 rtol wide
// (the slope steers the steps only, so an inaccurate one costs evaluations, never accuracy). The root
// is the latest evaluation (y_last[0], slope_last there): the half at it is the root's. Returns GSL_CONTINUE when the slope is unusable (the caller then uses Brent).
int shoot_newton(Shooting& sh, double rtol, double y, double f) {
    double lo = -HUGE_VAL, hi = HUGE_VAL;  // f(lo) < 0 < f(hi)
    double reach = 1.0;
    for (int it = 0; it < 100; ++it) {
        if (sh.status != STATUS_OK) return failed_status(sh);
        const double g = sh.slope_last;
        if (!usable_slope(g) || !std::isfinite(f)) return GSL_CONTINUE;
        if (f == 0.0 || std::fabs(f) <= 1e-3 * rtol) return STATUS_OK;
        (f < 0 ? lo : hi) = y;
        if (hi - lo <= 1e-2 * rtol) return STATUS_OK;
        // The step is Newton's in u0 = sigmoid(y) where it stays in (0, 1): the loading is nearly
        // linear in u0 (M1 = (pi/4) u0 exactly at half fill), while the sigmoid bends it in y
        // (percolation p = 2, fill 0.15: |f| after the first step 8e-5 against 1.8e-3 in y).
        const double u = sigmoid(y), du = u * (1.0 - u);
        const double u_next = u - f * du / g;
        double y_next = (u_next > 0.0 && u_next < 1.0) ? logit(u_next) : y - f / g;
        if (std::isfinite(lo) && std::isfinite(hi)) {
            if (!(y_next > lo && y_next < hi)) y_next = 0.5 * (lo + hi);
        } else if (std::fabs(y_next - y) > reach) {
            y_next = y + (y_next > y ? reach : -reach);
            reach *= 2;
        }
        if (y_next == y || y_next == sh.y_last[1]) return GSL_CONTINUE;  // (not a fresh evaluation)
        f = loading_excess(y_next, &sh);
        y = y_next;
    }
    return STATUS_SHOOTING_FAILED;
}

}  // namespace

int shoot_u0(Shooting& sh, double rtol, double* u0) {
    const double y_Phi = logit(sh.Phi);
    const double f_Phi = loading_excess(y_Phi, &sh);
    if (usable_slope(sh.slope_last)) {
        const int s = shoot_newton(sh, rtol, y_Phi, f_Phi);
        if (s != GSL_CONTINUE) {
            *u0 = sigmoid(sh.y_last[0]);
            sh.bracket_slope = sh.slope_last;  // exact at the root: no noise of a difference quotient
            return s;
        }
    }
    return shoot_brent(sh, rtol, u0);
}

int shoot_brent(Shooting& sh, double rtol, double* u0) {
    gsl_function F{loading_excess, &sh};
    // The bracket's first end is logit(Phi) (already evaluated when shoot_u0 comes here: the
    // path had no sensitivity), the other 0.5 away on the side of the root (f increases with y0).
    const double y_Phi = logit(sh.Phi);
    const double f_Phi = loading_excess(y_Phi, &sh);
    const bool root_below = f_Phi > 0;
    double lo = root_below ? y_Phi - 0.5 : y_Phi, hi = root_below ? y_Phi : y_Phi + 0.5;
    double flo = root_below ? loading_excess(lo, &sh) : f_Phi, fhi = root_below ? f_Phi : loading_excess(hi, &sh);
    for (int k = 0; k < 60 && flo * fhi > 0; ++k) {
        const double w = hi - lo;
        if (flo > 0) { hi = lo; fhi = flo; lo -= 2 * w; flo = loading_excess(lo, &sh); }
        else { lo = hi; flo = fhi; hi += 2 * w; fhi = loading_excess(hi, &sh); }
    }
    if (sh.status != STATUS_OK) return failed_status(sh);
    if (!(flo * fhi <= 0)) return STATUS_SHOOTING_FAILED;
    sh.bracket_slope = (fhi - flo) / (hi - lo);
    if (flo == 0) { *u0 = sigmoid(lo); return STATUS_OK; }
    if (fhi == 0) { *u0 = sigmoid(hi); return STATUS_OK; }
    gsl_root_fsolver* solver = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!solver) return STATUS_SHOOTING_FAILED;
    gsl_root_fsolver_set(solver, &F, lo, hi);
    int status = GSL_CONTINUE;
    double y_root = NAN;
    for (int it = 0; it < 200 && status == GSL_CONTINUE; ++it) {
        if (gsl_root_fsolver_iterate(solver) != GSL_SUCCESS) break;
        y_root = gsl_root_fsolver_root(solver);
        // Done when the bracket is 1e-2 rtol wide in logit(u0), or when the loading holds at
        // the latest iterate to 1e-3 rtol of the minority's inventory (Brent converges on the
        // root from one side, so the bracket can stay wide for a few more evaluations).
        status = gsl_root_test_interval(gsl_root_fsolver_x_lower(solver), gsl_root_fsolver_x_upper(solver),
                                        1e-2 * rtol, 0.0);
        if (status == GSL_CONTINUE && sh.y_last[0] == y_root && std::fabs(sh.f_last[0]) <= 1e-3 * rtol)
            status = GSL_SUCCESS;
    }
    *u0 = sigmoid(y_root);
    gsl_root_fsolver_free(solver);
    if (sh.status != STATUS_OK) return failed_status(sh);
    if (status != GSL_SUCCESS) return STATUS_SHOOTING_FAILED;
    return STATUS_OK;
}

double loading_sensitivity(const Shooting& sh, double Phi) {
    if (!std::isfinite(sh.bracket_slope)) return 1.0;  // no estimate: trust rtol
    const double u0 = sigmoid(sh.y_last[0]);
    return std::fabs(sh.bracket_slope) * std::fmin(Phi, 1.0 - Phi) / (u0 * (1.0 - u0));
}

}  // namespace drumseg
