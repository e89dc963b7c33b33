// The closure of the species balance: given the active-layer fraction u = u_alpha
// and q = 2x/(1-x^2) = x/(vR) (pred2), find phi = phi_alpha and the slope
// function F = f^a(psi) from final3 (total exchange) and final4 (species alpha).
// One closure for every scene, specialised by data (MODEL.md section 2).
#pragma once

#include <cmath>

namespace drumseg {

// Coefficients of e16 with the percolation screening m_alpha = exp(p u) and the
// slope amplitude a = A L / d_p (the paper sets a = 1).
struct Mixture {
    double g_aa = 1.0, g_ab = 1.0, g_ba = 1.0, g_bb = 1.0;  // amplification gamma^a_ij
    double c_a = 1.0, c_b = 1.0;                            // capture gamma^c_i
    double p = 0.0;                                         // percolation
    double a = 1.0;                                         // slope amplitude
};

// The same mixture, coefficient by coefficient (exact comparison: a map's points share a
// mixture only when its columns hold the same doubles).
inline bool operator==(const Mixture& x, const Mixture& y) {
    return x.g_aa == y.g_aa && x.g_ab == y.g_ab && x.g_ba == y.g_ba && x.g_bb == y.g_bb && x.c_a == y.c_a &&
           x.c_b == y.c_b && x.p == y.p && x.a == y.a;
}

// Throws std::invalid_argument naming the coefficient when one is not a finite
// positive number (p may be any finite number).
void validate(const Mixture& m);

struct ClosurePoint {
    double phi = 0.0;      // phi_alpha at the interface
    double dphi_du = 0.0;  // d phi / d u at fixed x (Jacobian of the species ODE)
    double F = 0.0;        // slope function f^a, physical only in (0, 1)
    double psi = NAN;      // slope psi = ln(F/(1-F)) = ln(a P - q) - ln(a Q + q); NaN outside the band
    bool valid = false;    // 0 < F < 1, decided from the signs of a P - q and a Q + q (F rounds to 1
                           // long before a Q + q reaches 0 when P >> Q, e.g. large p)
    bool exists = false;   // false where the closure has no root in [0, 1]
};

class Closure {
public:
    explicit Closure(const Mixture& m);

    const Mixture& mixture() const { return m_; }
    // S_alpha == S_beta for every u: (A) no longer involves F, phi is explicit in u,
    // the closure does not depend on x and the profile is symmetric.
    bool equal_amplification() const { return equal_amplification_; }
    // Equal amplification and no percolation: pred8 holds with s = c_a / c_b.
    bool surface_closed_form() const { return equal_amplification_ && m_.p == 0.0; }
    // Indistinguishable species (pred10): phi = u exactly, u = Phi everywhere.
    bool identical() const { return surface_closed_form() && m_.c_a == m_.c_b; }
    double surface_ratio() const { return m_.c_a / m_.c_b; }

    // phi, dphi/du and F at (u, q). q = +-infinity gives the limit x -> +-1.
    // With slope = false only phi, dphi/du and exists are set (F, psi, valid are left at
    // their defaults): what the species ODE's right-hand side needs, without the logs of psi.
    // With derivative = false dphi/du is left out too (NaN): phi is the same to the bit.
    ClosurePoint at(double u, double q, bool slope = true, bool derivative = true) const;

    // The limit of u(t) as t -> infinity (x -> 1) from u_start on the deposition
    // half: the next fixed point of du/dt = u - phi(u, q = inf) in the direction
    // of motion (fixed points: 0, 1 and the roots of c_b - D(u) - c_a e^{pu}).
    double wall_limit(double u_start) const;

private:
    Mixture m_;
    bool equal_amplification_;
};

}  // namespace drumseg
