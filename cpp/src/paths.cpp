#include "drumseg/paths.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

#include <cmath>
#include <stdexcept>

#include "drumseg/gsl_errors.hpp"
#include "drumseg/numerics.hpp"
#include "drumseg/status.hpp"
#include "drumseg/surface.hpp"
#include "drumseg/surface_integrals.hpp"

namespace drumseg {

HalfResult SpeciesPath::half_at(const Closure& closure, double u0, int side, const std::vector<double>& t,
                                std::vector<double>& u, const Fill& fill, double Phi, unsigned integrals,
                                bool to_wall) {
    const auto idx = argsort(t);
    std::vector<double> ts(t.size()), us(t.size());
    for (std::size_t k = 0; k < t.size(); ++k) ts[k] = t[idx[k]];
    const HalfResult r = half(closure, u0, side, ts.data(), us.data(), ts.size(), fill, Phi, integrals, to_wall);
    u.assign(t.size(), 0.0);
    for (std::size_t k = 0; k < t.size(); ++k) u[idx[k]] = us[k];
    return r;
}

double SpeciesPath::slope(const Closure& closure, double t, double u, int side) const {
    const double q = closure.equal_amplification() ? 0.0 : q_of_t(t, side);
    const ClosurePoint c = closure.at(u, q);
    return c.exists ? u - c.phi : NAN;
}

namespace {

class OdePath final : public SpeciesPath {
public:
    explicit OdePath(const OdeOptions& o) : integrator_(o) {}
    HalfResult half(const Closure& closure, double u0, int side, const double* t_sorted, double* u_out,
                    std::size_t n, const Fill& fill, double Phi, unsigned integrals, bool to_wall) override {
        return integrator_.integrate(closure, u0, side, t_sorted, u_out, n, integrals ? &fill : nullptr, Phi,
                                     to_wall);
    }
    void set_tolerances(double rtol, double atol) override { integrator_.set_tolerances(rtol, atol); }

private:
    SpeciesIntegrator integrator_;
};

// pred8 evaluated pointwise; the bed integrals by adaptive Gauss-Kronrod in t.
class ClosedFormPath final : public SpeciesPath {
public:
    explicit ClosedFormPath(const OdeOptions& o) : opts_(o) {
        disable_gsl_abort();
        ws_ = gsl_integration_workspace_alloc(LIMIT);
        if (!ws_) throw std::runtime_error("GSL could not allocate the quadrature workspace");
    }
    ~ClosedFormPath() override { gsl_integration_workspace_free(ws_); }

    HalfResult half(const Closure& closure, double u0, int, const double* t_sorted, double* u_out,
                    std::size_t n, const Fill& fill, double Phi, unsigned integrals, bool) override {
        HalfResult res;
        s_ = closure.surface_ratio();
        y0_ = logit(u0);
        u0_ = u0;
        iterations_ = 0;
        for (std::size_t k = 0; k < n; ++k) u_out[k] = u_at(t_sorted[k]);
        res.u_end = u_at(T_WALL);
        res.t_stop = T_WALL;
        if (integrals) {
            const SurfaceIntegrals I = surface_integrals(s_, y0_, fill, Phi, integrals & LOADING_M1,
                                                         integrals & INDEX_M2, opts_.rtol, ws_, LIMIT, u0);
            res.M1 = I.M1;
            res.M1c = I.M1c;
            res.M2 = I.M2;
            res.status = I.status;
            iterations_ += static_cast<int>(I.nfev);
        }
        res.nfev = iterations_;
        return res;
    }

    void set_tolerances(double rtol, double atol) override {
        opts_.rtol = rtol;
        opts_.atol = atol;
    }

private:
    static constexpr std::size_t LIMIT = 1000;

    double u_at(double t) {
        if (s_ == 1.0) return u0_;  // identical species: u = Phi exactly (pred10)
        if (u0_is_bound()) return std::fmin(1.0, std::fmax(0.0, sigmoid(y0_)));
        return sigmoid(surface_logit(s_, y0_, t, &iterations_));
    }
    bool u0_is_bound() const { return std::isinf(y0_); }

    OdeOptions opts_;
    gsl_integration_workspace* ws_ = nullptr;
    double s_ = 1.0, y0_ = 0.0, u0_ = 0.5;
    int iterations_ = 0;
};

}  // namespace

std::unique_ptr<SpeciesPath> make_path(Method method, const OdeOptions& options) {
    if (method == Method::closed_form) return std::make_unique<ClosedFormPath>(options);
    OdeOptions o = options;
    o.stepper = method;
    return std::make_unique<OdePath>(o);
}

}  // namespace drumseg
