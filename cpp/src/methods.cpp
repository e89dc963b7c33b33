#include "drumseg/methods.hpp"

#include <stdexcept>

namespace drumseg {

namespace {
struct Entry { const char* name; Method method; };
constexpr Entry METHODS[] = {
    {"auto", Method::automatic}, {"closed-form", Method::closed_form},
    {"rk8pd", Method::rk8pd},    {"rkck", Method::rkck},
    {"rkf45", Method::rkf45},    {"rk4imp", Method::rk4imp},
    {"msbdf", Method::msbdf},
};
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

}  // namespace drumseg
