// Geometry of a drum filled to the fraction f of its cross-section (MODEL.md
// section 4, erratum 2). The free surface is a chord of half-length L = 1 with
// half-angle beta: f = (beta - sin(beta) cos(beta)) / pi. A passive streamline
// of radius rho = sqrt(x^2 + cot^2 beta) leaves the surface at +x and spends the
// angle 2 W(x) inside the bed, W(x) = arccos(cot(beta) / rho) = atan2(x, cot beta);
// the area element is dA = 2 W(x) x dx = W e^{-t} dt.
#pragma once

#include <cmath>

namespace drumseg {

struct Fill {
    double f = 0.5;          // filled fraction of the cross-section
    double beta = M_PI / 2;  // chord half-angle
    double cot_beta = 0.0;   // chord distance below the axis, in units of L
    double area_bed = M_PI / 2;   // whole bed (segment), units of L^2
    double area_dead = 0.0;       // dead core radius |cot beta| for f > 1/2
    double area_circ = M_PI / 2;  // circulating part = area_bed - area_dead

    // Angle W(x) of a streamline that leaves the surface at x in [0, 1]. At half fill it
    // is pi/2 for every x, x = 0 included (atan2(0, 0) would give 0 there: a jump).
    double weight(double x) const { return f == 0.5 ? M_PI / 2 : std::atan2(x, cot_beta); }
    bool half() const { return f == 0.5; }
};

// Throws std::invalid_argument unless 0 < f < 1.
Fill make_fill(double f);

}  // namespace drumseg
