#include "drumseg/hermite.hpp"

#include <algorithm>
#include <utility>

namespace drumseg {

Hermite::Hermite(std::vector<double> t, std::vector<double> y, std::vector<double> dy)
    : t_(std::move(t)), y_(std::move(y)), dy_(std::move(dy)) {}

double Hermite::operator()(double t) const {
    if (t <= t_.front()) return y_.front();
    if (t >= t_.back()) return y_.back();
    const std::size_t k = std::upper_bound(t_.begin(), t_.end(), t) - t_.begin() - 1;
    const double h = t_[k + 1] - t_[k], s = (t - t_[k]) / h;
    const double s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * y_[k] + (s3 - 2 * s2 + s) * h * dy_[k] +
           (-2 * s3 + 3 * s2) * y_[k + 1] + (s3 - s2) * h * dy_[k + 1];
}

}  // namespace drumseg
