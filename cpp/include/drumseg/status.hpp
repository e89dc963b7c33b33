// Outcome codes and their messages (one table, like scipy's OdeResult messages).
#pragma once

namespace drumseg {

enum Status : int {
    STATUS_OK = 0,
    STATUS_CLOSURE_BREAKS = 1,   // model limit: closure has no root in [0,1] on part of a half
    STATUS_VELOCITY_UNDEFINED = 2,  // ... and so a composition-dependent v(x) is undefined
    STATUS_PROFILE_LEAVES = 3,   // model limit: u would leave [0, 1] (outside the validity band)
    STATUS_NMAX = -1,            // ODE step limit reached
    STATUS_HMIN = -2,            // ODE step below hmin
    STATUS_ODE_FAILED = -3,      // other GSL odeiv2 failure
    STATUS_SHOOTING_FAILED = -4, // loading-condition root solve did not converge
    STATUS_QUADRATURE_FAILED = -5,
    STATUS_VELOCITY_FAILED = -6,
    STATUS_INVALID_INPUT = -7,   // a map point outside the model's parameter ranges
    STATUS_CONSERVATION = -8,    // the loading identity is violated: the integration is not to be trusted
};

const char* status_message(int status);
inline bool status_success(int status) { return status >= 0; }
// The outcome of two parts: a failure wins, else the more severe model limit.
inline int combine_status(int a, int b) {
    if (a < 0) return a;
    if (b < 0) return b;
    return a > b ? a : b;
}

}  // namespace drumseg
