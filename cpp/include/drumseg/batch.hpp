// Many independent parameter points at once: the path of parameter maps.
// Columns of parameters in, columns of the requested metrics out; a pool of
// threads over points, each with its own PointSolver (its own GSL workspaces).
// Every point is solved the same way whatever the thread count, so results do
// not depend on it.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "drumseg/solver.hpp"

namespace drumseg {

enum class Output { u0, index, lacey, phi_core, phi_wall, asymmetry, loading_residual, nfev };

// "index", "phi_core", ...; throws std::invalid_argument listing the valid names.
Output output_from_name(const std::string& name);
const std::vector<std::string>& output_names();

// The parameter columns of one batch, each n values (already broadcast).
struct BatchParams {
    const double *g_aa, *g_ab, *g_ba, *g_bb, *c_a, *c_b, *p, *a, *Phi, *fill;
    std::size_t n;
};

// Solves every point; out[j][i] is output j at point i, status[i] the point's code
// (status.hpp; STATUS_INVALID_INPUT for a point the model rejects). A failing point
// gets NaN and its status and never stops the batch. workers <= 0: all cores.
// variance_tables: serve percolation-like points of a half-filled drum from one ODE per
// mixture (variance_table.hpp); worth it when consecutive points share a mixture and
// differ in Phi (a map with Phi as its last axis). Either way results do not depend on
// the other points of the batch, only on this flag.
void solve_batch(const BatchParams& params, const SolveOptions& options, const std::vector<Output>& outputs,
                 double* const* out, int* status, int workers, bool variance_tables = false);

}  // namespace drumseg
