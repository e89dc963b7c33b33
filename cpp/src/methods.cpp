#include "drumseg/methods.hpp"

#include <stdexcept>

namespace drumseg {

namespace {
// The one table of methods: name, enumerator, GSL step type (none for auto and closed-form),
// in the order of enum Method.
struct Entry {
    const char* name;
    Method method;
    const gsl_odeiv2_step_type* const* step;  // (GSL's step types are pointers to globals)
};
const Entry METHODS[] = {
    {"auto", Method::automatic, nullptr},          {"closed-form", Method::closed_form, nullptr},
    {"rk8pd", Method::rk8pd, &gsl_odeiv2_step_rk8pd}, {"rkck", Method::rkck, &gsl_odeiv2_step_rkck},
    {"rkf45", Method::rkf45, &gsl_odeiv2_step_rkf45}, {"rk4imp", Method::rk4imp, &gsl_odeiv2_step_rk4imp},
    {"msbdf", Method::msbdf, &gsl_odeiv2_step_msbdf},
};
static_assert(sizeof(METHODS) / sizeof(METHODS[0]) == METHOD_COUNT, "one entry per Method");
}  // namespace

Method method_from_name(const std::string& name) {
    const bool prefixed = name.rfind("ode-", 0) == 0;
    const std::string key = prefixed ? name.substr(4) : name;
    for (const Entry& e : METHODS)
        if (key == e.name && !(prefixed && (e.method == Method::automatic || e.method == Method::closed_form)))
            return e.method;
    std::string valid;
    for (const Entry& e : METHODS) valid += std::string(valid.empty() ? "" : ", ") + "'" + e.name + "'";
    throw std::invalid_argument("method must be one of " + valid + " (steppers also as 'ode-NAME'), got '" +
                                name + "'");
}

std::string method_name(Method m) {
    switch (m) {
        case Method::automatic: return "auto";
        case Method::closed_form: return "closed-form";
        default: break;
    }
    for (const Entry& e : METHODS)
        if (e.method == m) return std::string("ode-") + e.name;
    return "unknown";
}

bool is_implicit(Method m) { return m == Method::rk4imp || m == Method::msbdf; }

const gsl_odeiv2_step_type* gsl_step_type(Method m) {
    const Entry& e = METHODS[static_cast<int>(m)];
    if (!e.step) throw std::invalid_argument("method must name an ODE stepper for the species ODE");
    return *e.step;
}

}  // namespace drumseg
