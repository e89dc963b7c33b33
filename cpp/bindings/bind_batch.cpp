// The batch entry for parameter maps: one Python call per chunk, never per point.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "drumseg/format.hpp"
#include "drumseg/batch.hpp"
#include "drumseg/fill_interpolant.hpp"
#include "drumseg/phi_interpolant.hpp"
#include "drumseg/variance_table.hpp"
#include "drumseg/status.hpp"

namespace py = pybind11;
using namespace drumseg;

namespace {
using Column = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A flag another Python thread sets to stop a running solve_batch (e.g. a sweep driver
// whose main thread got KeyboardInterrupt); the workers read it between points.
struct CancelToken {
    std::atomic<bool> flag{false};
};

// Called by solve_batch's waiting thread every 50 ms: Ctrl-C (a pending KeyboardInterrupt
// or any exception from a Python signal handler) stops the batch. Leaves the Python error set.
bool python_signal_pending() {
    py::gil_scoped_acquire gil;
    return PyErr_CheckSignals() != 0;
}
}  // namespace

void bind_batch(py::module_& m) {
    py::register_exception<Cancelled>(m, "Cancelled", PyExc_RuntimeError);
    py::class_<CancelToken>(m, "CancelToken",
                            "Stops a running solve_batch from another thread: pass it as cancel=, then call "
                            "cancel(); the batch raises Cancelled after its threads stopped.")
        .def(py::init<>())
        .def("cancel", [](CancelToken& t) { t.flag.store(true); }, "Ask every solve_batch using this token to stop")
        .def_property_readonly("cancelled", [](const CancelToken& t) { return t.flag.load(); });
    m.def("output_names", &output_names, "Scalar outputs of solve_batch (one value per point)");
    m.def("profile_output_names", &profile_output_names,
          "Profile outputs of solve_batch (len(x) values per point; need x=)");
    m.def(
        "solve_batch",
        [](py::dict columns, const std::vector<std::string>& outputs, double rtol, const std::string& method,
           int workers, std::size_t nmax, double hmin, bool variance_tables, CancelToken* cancel, py::object x_arg, bool phi_tables,
           bool fill_tables) {
            static const char* names[] = {"g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "p", "a", "Phi", "fill"};
            std::vector<Column> cols;
            py::ssize_t n = -1;
            for (const char* name : names) {
                if (!columns.contains(name)) throw std::invalid_argument(std::string("missing column '") + name + "'");
                py::object obj = columns[name];
                py::array probe = py::array::ensure(obj);
                if (!probe || !(probe.dtype().kind() == 'f' || probe.dtype().kind() == 'i' ||
                                probe.dtype().kind() == 'u' || probe.dtype().kind() == 'b'))
                    throw std::invalid_argument(std::string(name) + " must be a 1-D array of real numbers");
                Column c = py::cast<Column>(obj);
                if (c.ndim() != 1) throw std::invalid_argument(std::string(name) + " must be a 1-D array");
                if (n < 0) n = c.size();
                if (c.size() != n)
                    throw std::invalid_argument(std::string("all columns must have the same length: ") + name +
                                                " has " + std::to_string(c.size()) + ", expected " +
                                                std::to_string(n));
                cols.push_back(c);
            }
            std::vector<Output> outs;
            for (const auto& o : outputs) outs.push_back(output_from_name(o));
            const bool profiles = std::any_of(outs.begin(), outs.end(), is_profile);
            Column x;
            if (!x_arg.is_none()) {
                x = py::cast<Column>(x_arg);
                if (x.ndim() != 1) throw std::invalid_argument("x must be a 1-D array");
                for (py::ssize_t k = 0; k < x.size(); ++k) {
                    const double xk = x.data()[k];
                    if (!(std::isfinite(xk) && xk > -1.0 && xk < 1.0))
                        throw std::invalid_argument("x must lie in (-1, 1) (position along the free surface), got " +
                                                    format_number(xk));
                }
            }
            if (profiles && x_arg.is_none())
                throw std::invalid_argument("outputs 'u_alpha' and 'phi_alpha' need x (positions in (-1, 1))");
            SolveOptions opt;
            opt.rtol = rtol;
            opt.method = method_from_name(method);
            opt.nmax = nmax;
            opt.hmin = hmin;
            BatchParams P{cols[0].data(), cols[1].data(), cols[2].data(), cols[3].data(), cols[4].data(),
                          cols[5].data(), cols[6].data(), cols[7].data(), cols[8].data(), cols[9].data(),
                          static_cast<std::size_t>(n)};
            if (profiles) {
                P.x = x.data();
                P.nx = static_cast<std::size_t>(x.size());
            }
            std::vector<py::array_t<double>> result;
            std::vector<double*> ptrs;
            for (std::size_t j = 0; j < outs.size(); ++j) {
                if (is_profile(outs[j]))
                    result.emplace_back(std::vector<py::ssize_t>{n, static_cast<py::ssize_t>(P.nx)});
                else
                    result.emplace_back(n);
                ptrs.push_back(result.back().mutable_data());
            }
            py::array_t<int> status(n);
            int* sp = status.mutable_data();
            BatchControl control;
            std::atomic<bool> interrupt_flag{false};
            control.cancel = cancel ? &cancel->flag : &interrupt_flag;
            bool interrupted = false;
            control.poll = [&interrupted] { return interrupted = python_signal_pending(); };
            {
                py::gil_scoped_release release;
                solve_batch(P, opt, outs, ptrs.data(), sp, workers, variance_tables, control, phi_tables, fill_tables);
            }
            if (interrupted) throw py::error_already_set();  // the KeyboardInterrupt, after the join
            py::dict d;
            for (std::size_t j = 0; j < outs.size(); ++j) d[py::str(outputs[j])] = result[j];
            d["status"] = status;
            return d;
        },
        py::arg("columns"), py::arg("outputs"), py::arg("rtol") = 1e-8, py::arg("method") = "auto",
        py::arg("workers") = 0, py::arg("nmax") = 200000, py::arg("hmin") = 1e-14, py::arg("variance_tables") = false,
        py::arg("cancel") = py::none(), py::arg("x") = py::none(), py::arg("phi_tables") = false,
        py::arg("fill_tables") = false,
        "Solve many points: columns g_aa, g_ab, g_ba, g_bb, c_a, c_b, p, a, Phi, fill (1-D float64, equal length); "
        "returns a dict output name -> array and 'status' (int32, >= 0 success). variance_tables: serve "
        "percolation-like points of a half-filled drum from one ODE per mixture (for maps whose consecutive "
        "points share a mixture and differ in Phi; see docs/methods.md). x: positions in (-1, 1) for the profile "
        "outputs 'u_alpha' and 'phi_alpha', returned as (n, len(x)) arrays equal to solve() at the same point and x "
        "(NaN where the point failed). phi_tables: likewise size/general "
        "points (p = 0) from one interpolant in Phi per mixture (worth it from ~200 Phi values per mixture). fill_tables: points of a drum not half full from one "
        "interpolant in u0 per mixture and fill, without shooting (likewise from ~200 Phi values). cancel: a CancelToken; once cancelled, "
        "the batch stops between points and raises Cancelled. Ctrl-C stops it within about 0.1 s plus one point "
        "and raises KeyboardInterrupt. An error of the run itself (MemoryError, RuntimeError) is raised after "
        "the threads stopped; no partial result is returned.");
    m.def(
        "_inject_batch_fault", &testing::inject_batch_fault, py::arg("index"), py::arg("kind"),
        "Test hook: the batch point with this index throws (kind 1: bad_alloc -> MemoryError, 2: runtime_error); "
        "index -1 disables it. Process-wide: tests only.");
    m.def("phi_interpolant_evaluations", &phi_interpolant_evaluations,
          "Right-hand sides spent so far in this process on the nodes of Phi interpolants (benchmark work count)");
    m.def("fill_interpolant_evaluations", &fill_interpolant_evaluations,
          "Right-hand sides spent so far in this process on the nodes of fill interpolants (benchmark work count)");
    m.def(
        "_fill_interpolant",
        [](const Mixture& mixture, double fill, double rtol, bool lower, std::size_t nmax) {
            validate(mixture);
            make_fill(fill);
            validate_rtol(rtol);
            std::unique_ptr<FillInterpolant> made;
            {
                py::gil_scoped_release release;
                made = std::make_unique<FillInterpolant>(mixture, fill, rtol, lower, nmax);
            }
            const FillInterpolant& f = *made;
            py::dict d;
            d["usable"] = f.usable();
            d["degree"] = f.degree();
            d["tail_g"] = f.tail_g();
            d["tail_r"] = f.tail_r();
            d["y_low"] = f.y_low();
            d["y_high"] = f.y_high();
            d["nfev"] = f.nfev();
            return d;
        },
        py::arg("mixture"), py::arg("fill"), py::arg("rtol") = 1e-8, py::arg("lower") = true, py::arg("nmax") = 200000,
        "Diagnostics of one fill interpolant (docs/methods.md): usable, degree, the tails of g and r, the nodes' "
        "range of logit(u0), the right-hand sides spent. For tests and benchmarks.");
    m.def("variance_table_evaluations", &variance_table_evaluations,
          "Right-hand sides spent so far in this process on the nodes and checks of variance tables (benchmark "
          "work count)");
    m.def("status_message", &status_message, py::arg("status"), "Message of a status code");
}
