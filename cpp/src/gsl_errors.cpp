#include "drumseg/gsl_errors.hpp"

#include <gsl/gsl_errno.h>

#include <mutex>

namespace drumseg {

void disable_gsl_abort() {
    static std::once_flag once;
    std::call_once(once, [] { gsl_set_error_handler_off(); });
}

}  // namespace drumseg
