#include "drumseg/paths.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

#include <cmath>
#include <stdexcept>

#include "drumseg/gsl_errors.hpp"
#include "drumseg/numerics.hpp"
#include "drumseg/status.hpp"
#include "drumseg/surface.hpp"

namespace drumseg {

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
                    std::size_t n, const Fill* fill, double Phi) override {
        return integrator_.integrate(closure, u0, side, t_sorted, u_out, n, fill, Phi);
    }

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
                    std::size_t n, const Fill* fill, double Phi) override {
        HalfResult res;
        s_ = closure.surface_ratio();
        y0_ = logit(u0);
        closure_ = &closure;
        iterations_ = 0;
        for (std::size_t k = 0; k < n; ++k) u_out[k] = u_at(t_sorted[k]);
        res.u_end = u_at(T_WALL);
        res.t_stop = T_WALL;
        if (fill) {
            fill_ = fill;
            Phi_ = Phi;
            const int s1 = integrate(&ClosedFormPath::m1_integrand, &res.M1);
            const int s2 = integrate(&ClosedFormPath::m2_integrand, &res.M2);
            if (s1 != GSL_SUCCESS || s2 != GSL_SUCCESS) res.status = STATUS_QUADRATURE_FAILED;
        }
        res.nfev = iterations_;
        return res;
    }

private:
    static constexpr std::size_t LIMIT = 1000;

    double u_at(double t) {
        if (u0_is_bound()) return std::fmin(1.0, std::fmax(0.0, sigmoid(y0_)));
        return sigmoid(surface_logit(s_, y0_, t, &iterations_));
    }
    bool u0_is_bound() const { return std::isinf(y0_); }

    double phi_at(double t) { return closure_->at(u_at(t), 0.0).phi; }
    double weight(double t) const { return fill_->weight(abs_x_of_t(t)) * 0.5 * std::exp(-t); }

    static double m1_integrand(double t, void* p) {
        auto& self = *static_cast<ClosedFormPath*>(p);
        return self.phi_at(t) * self.weight(t);
    }
    static double m2_integrand(double t, void* p) {
        auto& self = *static_cast<ClosedFormPath*>(p);
        const double d = self.phi_at(t) - self.Phi_;
        return d * d * self.weight(t);
    }
    int integrate(double (*f)(double, void*), double* result) {
        gsl_function F{f, this};
        double err = 0.0;
        // The integrand decays as e^{-t}; past T_WALL it adds below 1e-17.
        const int s = gsl_integration_qag(&F, 0.0, T_WALL, 1e-3 * opts_.atol, 1e-2 * opts_.rtol, LIMIT,
                                          GSL_INTEG_GAUSS21, ws_, result, &err);
        // A round-off verdict with a tiny estimated error still meets the tolerance.
        if (s == GSL_EROUND && err <= std::fmax(opts_.atol, opts_.rtol * std::fabs(*result))) return GSL_SUCCESS;
        return s;
    }

    OdeOptions opts_;
    gsl_integration_workspace* ws_ = nullptr;
    const Closure* closure_ = nullptr;
    const Fill* fill_ = nullptr;
    double s_ = 1.0, y0_ = 0.0, Phi_ = 0.5;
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
