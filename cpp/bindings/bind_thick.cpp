// The thick-layer model (THICK_LAYER.md): one steady solve, and the threaded batch for maps.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "interrupts.hpp"

#include <atomic>
#include <cmath>
#include <string>
#include <vector>

#include "drumseg/format.hpp"
#include "drumseg/status.hpp"
#include "drumseg/thick_batch.hpp"
#include "drumseg/thick_residual.hpp"
#include "drumseg/thick_solve.hpp"

namespace py = pybind11;
using namespace drumseg;
using drumseg_bind::CancelToken;
using drumseg_bind::Column;
using drumseg_bind::python_signal_pending;
using drumseg_bind::to_array;

namespace {



py::dict to_dict(const ThickSolution& s) {
    py::dict d;
    d["status"] = s.status;
    d["success"] = status_success(s.status);
    d["message"] = s.message;
    d["x"] = to_array(s.x);
    d["phi_alpha"] = to_array(s.phi_alpha);
    d["x_min"] = s.x_min;
    d["r_inner"] = to_array(s.r_inner);
    d["phi_inner"] = to_array(s.phi_inner);
    d["r_core"] = s.r_core;
    d["index"] = s.index;
    d["lacey"] = s.lacey;
    d["phi_core"] = s.phi_core;
    d["phi_wall"] = s.phi_wall;
    d["index_drum"] = s.index_drum;
    d["x_layer"] = to_array(s.x_layer);
    d["eta"] = to_array(s.eta);
    py::array_t<double> c({static_cast<py::ssize_t>(s.nx), static_cast<py::ssize_t>(s.neta)});
    std::copy(s.c.begin(), s.c.end(), c.mutable_data());
    d["c"] = c;
    d["x_dep"] = to_array(s.x_dep);
    d["c_dep"] = to_array(s.c_dep);
    py::dict areas;
    areas["layer"] = s.area_layer;
    areas["bed"] = s.area_bed;
    areas["core"] = s.area_core;
    areas["total"] = s.area_total;
    d["areas"] = areas;
    d["inventory_error"] = s.inventory_error;
    d["newton_iterations"] = s.newton_iterations;
    d["factorizations"] = s.factorizations;
    d["residual"] = s.residual;
    d["nx"] = s.nx;
    d["neta"] = s.neta;
    return d;
}

std::vector<double> labels_from(py::object x) {
    py::array probe = py::array::ensure(x);
    if (!probe || !(probe.dtype().kind() == 'f' || probe.dtype().kind() == 'i' || probe.dtype().kind() == 'u'))
        throw std::invalid_argument("x must be a 1-D array of real numbers (bed labels)");
    Column a = py::cast<Column>(x);
    if (a.ndim() != 1) throw std::invalid_argument("x must be a 1-D array (bed labels)");
    return std::vector<double>(a.data(), a.data() + a.size());
}

Column column(py::object obj, const char* name, py::ssize_t& n) {
    py::array probe = py::array::ensure(obj);
    if (!probe || !(probe.dtype().kind() == 'f' || probe.dtype().kind() == 'i' || probe.dtype().kind() == 'u'))
        throw std::invalid_argument(std::string(name) + " must be a 1-D array of real numbers");
    Column c = py::cast<Column>(obj);
    if (c.ndim() != 1) throw std::invalid_argument(std::string(name) + " must be a 1-D array");
    if (n < 0) n = c.size();
    if (c.size() != n)
        throw std::invalid_argument(std::string("eps, Lambda, Pe, Phi, fill must have the same length: ") + name +
                                    " has " + std::to_string(c.size()) + ", expected " + std::to_string(n));
    return c;
}


}  // namespace

void bind_thick(py::module_& m) {
    m.def(
        "thick_solve",
        [](double eps, double Lambda, double Pe, double Phi, double fill, py::object x, int nx, int neta, double tol) {
            std::vector<double> labels;
            const bool given = !x.is_none();
            if (given) labels = labels_from(x);
            ThickOptions o;
            o.nx = nx;
            o.neta = neta;
            o.tol = tol;
            ThickSolution s;
            {
                py::gil_scoped_release release;
                s = thick_solve(eps, Lambda, Pe, Phi, fill, given ? &labels : nullptr, o);
            }
            return to_dict(s);
        },
        py::arg("eps"), py::arg("Lambda"), py::arg("Pe"), py::arg("Phi"), py::arg("fill"), py::arg("x") = py::none(),
        py::arg("nx") = 0, py::arg("neta") = 0, py::arg("tol") = 1e-10,
        "Steady state of the thick-layer model (THICK_LAYER.md): eps = delta0/L, Lambda = S L/delta0^2, "
        "Pe = delta0^3/(D L), Phi, fill. x: bed labels in [x_min, 1] (default: the grid's bed circles). nx, neta: "
        "grid cells along x (even) and across the layer (0: the default grid). tol: Newton's tolerance on the "
        "scaled residual. Returns a dict (see /work/notes/thick_interface.md; status >= 0 success, < 0 failure "
        "with NaN outputs).");
    m.def("thick_output_names", &thick_output_names, "Scalar outputs of thick_batch");
    m.def("thick_default_grid", [] { return py::make_tuple(THICK_DEFAULT_NX, THICK_DEFAULT_NETA); },
          "The default grid (nx, neta) of thick_solve");
    m.def(
        "thick_batch",
        [](py::object eps, py::object Lambda, py::object Pe, py::object Phi, py::object fill,
           const std::vector<std::string>& outputs, int nx, int neta, double tol, int threads, CancelToken* cancel) {
            py::ssize_t n = -1;
            const Column ce = column(eps, "eps", n), cl = column(Lambda, "Lambda", n), cp = column(Pe, "Pe", n),
                         cf = column(Phi, "Phi", n), cg = column(fill, "fill", n);
            std::vector<ThickOutput> outs;
            for (const auto& o : outputs) outs.push_back(thick_output_from_name(o));
            ThickOptions o;
            o.nx = nx;
            o.neta = neta;
            o.tol = tol;
            validate_thick(0.1, 0.0, 1.0, 0.5, 0.5, o);
            std::vector<py::array_t<double>> result;
            std::vector<double*> ptrs;
            for (std::size_t j = 0; j < outs.size(); ++j) {
                result.emplace_back(n);
                ptrs.push_back(result.back().mutable_data());
            }
            py::array_t<int> status(n);
            const ThickColumns P{ce.data(), cl.data(), cp.data(), cf.data(), cg.data(), static_cast<std::size_t>(n)};
            BatchControl control;
            std::atomic<bool> interrupt_flag{false};
            control.cancel = cancel ? &cancel->flag : &interrupt_flag;
            bool interrupted = false;
            control.poll = [&interrupted] { return interrupted = python_signal_pending(); };
            {
                py::gil_scoped_release release;
                thick_batch(P, o, outs, ptrs.data(), status.mutable_data(), threads, control);
            }
            if (interrupted) throw py::error_already_set();  // the KeyboardInterrupt, after the join
            py::dict d;
            for (std::size_t j = 0; j < outs.size(); ++j) d[py::str(outputs[j])] = result[j];
            d["status"] = status;
            return d;
        },
        py::arg("eps"), py::arg("Lambda"), py::arg("Pe"), py::arg("Phi"), py::arg("fill"),
        py::arg("outputs") = std::vector<std::string>{"index"}, py::arg("nx") = 0, py::arg("neta") = 0,
        py::arg("tol") = 1e-10, py::arg("threads") = 0, py::arg("cancel") = py::none(),
        "Many thick-layer steady states: eps, Lambda, Pe, Phi, fill as equal-length 1-D float64 columns; returns "
        "a dict output name -> array (see thick_output_names()) and 'status' (int32, >= 0 success, NaN outputs "
        "where < 0; a point the model refuses gets status -7). Threaded (threads <= 0: all cores), GIL released; "
        "Ctrl-C stops it within about 0.1 s plus one point each thread and raises KeyboardInterrupt; cancel: a "
        "CancelToken, once cancelled the batch stops between points and raises Cancelled. Within each run of "
        "THICK_CHAIN consecutive points (fixed by the index, not by the threads) a point whose eps, Phi, fill "
        "equal the previous point's and whose Lambda, Pe are within a factor 2 of its starts Newton from that "
        "point's field (a map walked along neighbours); the same root to the tolerance, and the same numbers "
        "whatever the thread count.");
    m.def(
        "_thick_residual",
        [](double eps, double Lambda, double Pe, double Phi, double fill, Column c, int nx, int neta) {
            validate_thick(eps, Lambda, Pe, Phi, fill, ThickOptions{nx, neta});
            const ThickGrid g = make_thick_grid(make_thick_geometry(eps, fill), nx, neta);
            if (c.ndim() != 1 || static_cast<std::size_t>(c.size()) != g.cells())
                throw std::invalid_argument("c must be a 1-D array of nx * neta values");
            ThickResidual r(g, ThickParams{Lambda, Pe, Phi});
            std::vector<double> R(g.cells()), dep(g.nh), rest(g.cells());
            std::vector<Triplet> t;
            r.evaluate(c.data(), R.data(), dep.data(), &t, rest.data());
            py::array_t<int> rows(t.size()), cols(t.size());
            std::vector<double> vals(t.size());
            for (std::size_t k = 0; k < t.size(); ++k) {
                rows.mutable_data()[k] = t[k].row;
                cols.mutable_data()[k] = t[k].col;
                vals[k] = t[k].value;
            }
            py::dict d;
            d["R"] = to_array(R);
            d["c_dep"] = to_array(dep);
            d["rows"] = rows;
            d["cols"] = cols;
            d["values"] = to_array(vals);
            d["rest"] = to_array(rest);
            d["scale"] = to_array(r.scale());
            d["area"] = to_array(g.area);
            d["bed_area"] = to_array(g.bed_area);
            d["xf"] = to_array(g.xf);
            return d;
        },
        py::arg("eps"), py::arg("Lambda"), py::arg("Pe"), py::arg("Phi"), py::arg("fill"), py::arg("c"), py::arg("nx"),
        py::arg("neta"),
        "Test hook: the steady residual R at c (nx * neta cells, i * neta + j), its Jacobian as triplets (rows, "
        "cols, values; duplicates add up) without the inventory row's dense rest (rest: J = sparse + e_0 rest^T), "
        "the deposits c_dep, the residual's scale, the cell and bed-tube areas and the x faces.");
}
