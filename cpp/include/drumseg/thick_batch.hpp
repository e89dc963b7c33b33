// Many thick-layer steady states at once (maps): columns of (eps, Lambda, Pe, Phi, fill) in,
// columns of scalar outputs out, a pool of threads over points, each thread with its own
// ThickNewton workspace (the Jacobian's pattern and symbolic factorisation made once per thread).
// Every point is solved the same way whatever the thread count: the points fall into chains of
// THICK_CHAIN consecutive indices (0-127, 128-255, ...), a thread solves a whole chain in order, and
// within a chain a point that neighbours the previous one (same eps, Phi, fill; Lambda and Pe
// within a factor 2) starts Newton from that point's field. The root is the same as from c = Phi
// (to the tolerance; if the warm run fails the point is solved from c = Phi), at a fraction of the
// steps where a map is walked along neighbours (bench/README_thick.md). The first point of a chain
// starts cold.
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

constexpr std::size_t THICK_CHAIN = 128;  // a cold start (and its continuation) per 128 points; the last chain idles one thread for <~3 s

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
