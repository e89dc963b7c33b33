// Numbers in messages: the shortest form that reads back as the same double (1e-100, not
// std::to_string's "0.000000"), so that an error shows the value that was rejected.
#pragma once

#include <string>

namespace drumseg {

std::string format_number(double value);

}  // namespace drumseg
