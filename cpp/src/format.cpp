#include "drumseg/format.hpp"

#include <cstdio>
#include <cstdlib>

namespace drumseg {

std::string format_number(double value) {
    char buf[32];
    for (int digits = 6; digits <= 17; ++digits) {
        std::snprintf(buf, sizeof buf, "%.*g", digits, value);
        if (std::strtod(buf, nullptr) == value) break;  // (NaN never compares equal: 17 digits, "nan")
    }
    return buf;
}

}  // namespace drumseg
