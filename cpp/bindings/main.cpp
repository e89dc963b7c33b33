// The module holds only bind_* calls, one binding file per area (iminuit habit).
#include <pybind11/pybind11.h>

namespace py = pybind11;

void bind_model(py::module_& m);
void bind_solve(py::module_& m);
void bind_batch(py::module_& m);
void bind_thick(py::module_& m);
void bind_evolve(py::module_& m);
void bind_thick_evolve(py::module_& m);

PYBIND11_MODULE(_core, m) {
    m.doc() = "drumseg C++ core: closure, species ODE, loading shooting, velocity, metrics, thick layer";
    m.attr("__version__") = DRUMSEG_VERSION;
    bind_model(m);
    bind_solve(m);
    bind_batch(m);
    bind_thick(m);
    bind_evolve(m);
    bind_thick_evolve(m);
}
