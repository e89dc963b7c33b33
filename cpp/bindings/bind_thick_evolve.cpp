// The thick-layer transient (THICK_LAYER.md 3, 5; cpp/include/drumseg/thick_evolve.hpp).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "arrays.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "drumseg/status.hpp"
#include "drumseg/thick_evolve.hpp"

namespace py = pybind11;
using namespace drumseg;
using drumseg_bind::Column;
using drumseg_bind::to_array;

namespace {

py::array_t<double> matrix(const std::vector<double>& v, std::size_t rows, std::size_t cols) {
    py::array_t<double> a({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(cols)});
    std::copy(v.begin(), v.end(), a.mutable_data());
    return a;
}

py::dict to_dict(const ThickEvolveResult& r, std::size_t n_out) {
    py::dict d;
    d["status"] = r.status;
    d["success"] = status_success(r.status);
    d["message"] = r.message;
    d["revolution"] = to_array(r.revolution);
    d["index"] = to_array(r.index);
    d["index_drum"] = to_array(r.index_drum);
    d["x"] = to_array(r.x);
    d["phi_alpha"] = matrix(r.phi, n_out, r.x.size());
    d["r_inner"] = to_array(r.r_inner);
    d["phi_inner"] = matrix(r.phi_inner, n_out, r.r_inner.size());
    d["index_start"] = r.index_start;
    d["steady_status"] = r.steady_status;
    d["phi_steady"] = to_array(r.phi_steady);
    d["index_steady"] = r.index_steady;
    d["index_drum_steady"] = r.index_drum_steady;
    d["tube_x1"] = to_array(r.tube_x1);
    d["tube_area"] = to_array(r.tube_area);
    d["tube_flux"] = to_array(r.tube_flux);
    d["tube_tau"] = to_array(r.tube_tau);
    d["c"] = matrix(r.c, r.c.empty() ? 0 : r.nx, r.c.empty() ? 0 : r.neta);
    d["nx"] = r.nx;
    d["neta"] = r.neta;
    d["inventory_error"] = r.inventory_error;
    d["steps"] = r.steps;
    d["rejected"] = r.rejected;
    d["failed"] = r.failed;
    d["factorizations"] = r.factorizations;
    d["evaluations"] = r.evaluations;
    d["dt_min"] = r.dt_min;
    d["dt_max"] = r.dt_max;
    return d;
}

}  // namespace

void bind_thick_evolve(py::module_& m) {
    m.def(
        "thick_evolve",
        [](double eps, double Lambda, double Pe, double Phi, double fill, double revolutions, std::size_t n_out,
           double rtol, py::object phi0_arg, int nx, int neta, double dt_max, std::size_t max_steps) {
            std::vector<double> phi0;
            ThickEvolveOptions o;
            if (!phi0_arg.is_none()) {
                py::array probe = py::array::ensure(phi0_arg);
                if (!probe || !(probe.dtype().kind() == 'f' || probe.dtype().kind() == 'i'))
                    throw std::invalid_argument("phi0 must be a 1-D array of real numbers (one per bed tube)");
                Column a = py::cast<Column>(phi0_arg);
                if (a.ndim() != 1) throw std::invalid_argument("phi0 must be a 1-D array (one value per bed tube)");
                phi0.assign(a.data(), a.data() + a.size());
                o.phi0 = &phi0;
            }
            o.n_out = n_out;
            o.rtol = rtol;
            o.nx = nx;
            o.neta = neta;
            o.dt_max = dt_max;
            o.max_steps = max_steps;
            ThickEvolveResult r;
            {
                py::gil_scoped_release release;
                r = thick_evolve(eps, Lambda, Pe, Phi, fill, revolutions, o);
            }
            return to_dict(r, r.index.empty() ? 0 : n_out);
        },
        py::arg("eps"), py::arg("Lambda"), py::arg("Pe"), py::arg("Phi"), py::arg("fill"), py::arg("revolutions"),
        py::arg("n_out") = 101, py::arg("rtol") = 1e-3, py::arg("phi0") = py::none(), py::arg("nx") = 0,
        py::arg("neta") = 0, py::arg("dt_max") = 1.0, py::arg("max_steps") = 1000000,
        "The thick-layer transient (THICK_LAYER.md 3): from c = Phi in the layer and the bed tubes at Phi (or "
        "phi0, one value per tube, bed mean Phi), n_out outputs evenly spaced over `revolutions`: index (bed), "
        "index_drum (section), phi_alpha (n_out x labelled tubes: each tube's mean content), phi_inner (tubes "
        "without a label, fill > 1/2, by r_inner); the steady state of the same grid (phi_steady, index_steady); "
        "the tubes (tube_x1, tube_area, tube_flux, tube_tau); inventory_error (max over steps, relative to "
        "min(Phi, 1 - Phi) x grains); steps, rejected, factorizations, evaluations. rtol: local error per step "
        "(RMS over the layer's cells) of SDIRK2. status >= 0 success, < 0 failure with NaN outputs from then on.");
}
