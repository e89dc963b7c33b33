// Many thick-layer steady states at once (maps): columns of (eps, Lambda, Pe, Phi, fill) in,
// columns of scalar outputs out, a pool of threads over points, each thread with its own
// ThickNewton workspace (the Jacobian's pattern and symbolic factorisation made once per thread).
// Every point is solved the same way whatever the thread count.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "drumseg/batch.hpp"
#include "drumseg/thick_solve.hpp"

namespace drumseg {

enum class ThickOutput { index, lacey, phi_core, phi_wall, index_drum, x_min, r_core, inventory_error,
                         newton_iterations, residual, factorizations };

// "index", ...; throws std::invalid_argument listing the valid names.
ThickOutput thick_output_from_name(const std::string& name);
const std::vector<std::string>& thick_output_names();

struct ThickColumns {
    const double *eps, *Lambda, *Pe, *Phi, *fill;
    std::size_t n;
};

// out[j][i]: output j at point i; status[i] its code (STATUS_INVALID_INPUT for a point the model
// refuses: NaN, like every failure). options are checked first (std::invalid_argument). Anything
// else a point throws stops the others and is rethrown after the join; a set control.cancel
// throws Cancelled after the join unless control.poll asked for the stop (as solve_batch).
void thick_batch(const ThickColumns& columns, const ThickOptions& options, const std::vector<ThickOutput>& outputs,
                 double* const* out, int* status, int workers, const BatchControl& control = BatchControl{});

}  // namespace drumseg
