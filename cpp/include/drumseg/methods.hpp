// Solution methods chosen by name (scipy's METHODS table habit): an unknown name
// is rejected with the list of valid ones.
#pragma once

#include <gsl/gsl_odeiv2.h>

#include <string>

namespace drumseg {

enum class Method {
    automatic,    // "auto": see choose_method()
    closed_form,  // pred8, surface scene only (equal amplification, p = 0)
    rk8pd,        // explicit Runge-Kutta Prince-Dormand 8(9): default non-stiff stepper
    rkck,         // explicit Runge-Kutta Cash-Karp 4(5)
    rkf45,        // explicit Runge-Kutta-Fehlberg 4(5)
    rk4imp,       // implicit Gauss 4th order, analytic Jacobian 1 - dphi/du
    msbdf,        // variable-order BDF, analytic Jacobian: stiff cases (s >> 1, large p)
};
// Size of arrays indexed by Method (one slot per enumerator).
constexpr int METHOD_COUNT = static_cast<int>(Method::msbdf) + 1;

// Accepts "auto", "closed-form", and each stepper by its GSL name with or without
// the "ode-" prefix. Throws std::invalid_argument listing the valid names.
Method method_from_name(const std::string& name);
// The name reported in results: "closed-form", "ode-rk8pd", ...
std::string method_name(Method m);
bool is_implicit(Method m);
// The GSL odeiv2 step type of an ODE stepper; throws std::invalid_argument for auto and closed-form.
const gsl_odeiv2_step_type* gsl_step_type(Method m);

}  // namespace drumseg
