// GSL's default error handler calls abort(): a Python process must never die
// from a bad parameter point. This turns it off once; every GSL call's return
// code is checked where it is made.
#pragma once

namespace drumseg {

// Idempotent and thread-safe; called by every entry point that uses GSL.
void disable_gsl_abort();

}  // namespace drumseg
