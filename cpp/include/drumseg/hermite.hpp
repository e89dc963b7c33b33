// Cubic Hermite interpolation of a sampled trajectory with exact derivatives:
// the species solution u(t) on one half, where du/dt = u - phi is known at every
// node. Used only where another equation needs u between the solver's points
// (the velocity with a composition-dependent repose angle).
#pragma once

#include <cstddef>
#include <vector>

namespace drumseg {

class Hermite {
public:
    // Nodes t ascending (uniform spacing not required), values y and slopes dy.
    Hermite(std::vector<double> t, std::vector<double> y, std::vector<double> dy);
    double operator()(double t) const;  // clamps outside [t.front(), t.back()]

private:
    std::vector<double> t_, y_, dy_;
};

}  // namespace drumseg
