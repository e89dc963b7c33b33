#include "drumseg/metrics.hpp"

#include <cmath>

#include "drumseg/status.hpp"

namespace drumseg {

namespace {
bool in_unit_interval(double v) { return v >= 0.0 && v <= 1.0; }  // false for NaN
}  // namespace

double bed_variance(double M2, const Fill& fill) { return 2.0 * M2 / fill.area_bed; }

double index_of_variance(double variance, double Phi) {
    const double index2 = variance / (Phi * (1.0 - Phi));
    return std::sqrt(index2 < 0.0 ? 0.0 : index2);  // (fmax would turn NaN into a mixed bed)
}

double loading_residual(double M1, double M1c, double Phi, const Fill& fill) {
    const double half_circ = fill.area_circ / 2;
    return Phi <= 0.5 ? M1 / half_circ - Phi : (1.0 - Phi) - M1c / half_circ;
}

int check_loading(double residual, double Phi, double rtol) {
    const bool holds = std::fabs(residual) <= 1e3 * rtol * std::fmin(Phi, 1.0 - Phi) + 1e-13;  // false for NaN
    return holds ? STATUS_OK : STATUS_CONSERVATION;
}

int check_metrics(Metrics& m, double rtol) {
    if (m.index > 1.0 && m.index <= 1.0 + 1e3 * rtol) m.index = 1.0;
    m.lacey = 1.0 - m.index * m.index;
    const bool ok = in_unit_interval(m.u0) && in_unit_interval(m.phi_core) && in_unit_interval(m.phi_wall) &&
                    in_unit_interval(m.index) && in_unit_interval(m.lacey) && std::isfinite(m.asymmetry);
    return ok ? STATUS_OK : STATUS_NOT_FINITE;
}

}  // namespace drumseg
