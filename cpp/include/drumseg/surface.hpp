// Closed form of the surface scene (pred8): with s = c_a / c_b and equal
// amplification, u / (1-u)^s = C1 (1-x^2)^{s-1} = C1 e^{-(s-1) t}.
#pragma once

namespace drumseg {

// logit(u(t)) for the trajectory with u(0) = u0 given as y0 = logit(u0).
// Solved by Newton in y = logit(u), where y + (s-1) softplus(y) is convex and
// increasing for s >= 1 (s < 1 is mapped to species beta with 1/s). Accurate for
// u and 1-u alike down to the smallest doubles; *iterations counts Newton steps.
double surface_logit(double s, double y0, double t, int* iterations = nullptr);

}  // namespace drumseg
