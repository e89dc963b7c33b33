// The batch entry for parameter maps: one Python call per chunk, never per point.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "interrupts.hpp"

#include <atomic>
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "drumseg/format.hpp"
#include "drumseg/batch.hpp"
#include "drumseg/fill_interpolant.hpp"
#include "drumseg/phi_interpolant.hpp"
#include "drumseg/variance_table.hpp"
#include "drumseg/status.hpp"

namespace py = pybind11;
using namespace drumseg;
using drumseg_bind::CancelToken;
using drumseg_bind::Column;
using drumseg_bind::python_signal_pending;

namespace {



// The ten parameter columns, each a 1-D array of real numbers of one common length.
std::vector<Column> read_columns(const py::dict& columns, py::ssize_t* n) {
    static const char* names[] = {"g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "p", "a", "Phi", "fill"};
    std::vector<Column> cols;
    *n = -1;
    for (const char* name : names) {
        if (!columns.contains(name)) throw std::invalid_argument(std::string("missing column '") + name + "'");
        py::object obj = columns[name];
        py::array probe = py::array::ensure(obj);
        if (!probe || !(probe.dtype().kind() == 'f' || probe.dtype().kind() == 'i' ||
                        probe.dtype().kind() == 'u' || probe.dtype().kind() == 'b'))
            throw std::invalid_argument(std::string(name) + " must be a 1-D array of real numbers");
        Column c = py::cast<Column>(obj);
        if (c.ndim() != 1) throw std::invalid_argument(std::string(name) + " must be a 1-D array");
        if (*n < 0) *n = c.size();
        if (c.size() != *n)
            throw std::invalid_argument(std::string("all columns must have the same length: ") + name + " has " +
                                        std::to_string(c.size()) + ", expected " + std::to_string(*n));
        cols.push_back(c);
    }
    return cols;
}

// The positions of the profile outputs: a 1-D array in (-1, 1), required exactly when a
// profile output is asked for (empty Column when not given).
Column read_x(const py::object& x_arg, bool profiles) {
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
    return x;
}

// The solver options as given (checked after the columns and x, in that order) and which shared
// computations a batch may use (solve_batch's flags).
struct BatchArgs {
    double rtol;
    std::string method;
    int workers;
    std::size_t nmax;
    double hmin;
    bool variance_tables, phi_tables, fill_tables;
};

SolveOptions solve_options(const BatchArgs& a) {
    SolveOptions opt;
    opt.rtol = a.rtol;
    opt.method = method_from_name(a.method);
    opt.nmax = a.nmax;
    opt.hmin = a.hmin;
    return opt;
}

// The axis form (batch.hpp): the columns hold one value per row of the map, Phi comes from the
// axis, and the batch is `size` points from point `first` of row 0. Returns the point count.
std::size_t set_axis_form(BatchParams* P, const Column& phi_axis, std::size_t first, const py::object& size,
                          py::ssize_t rows) {
    if (phi_axis.ndim() != 1 || phi_axis.size() < 1) throw std::invalid_argument("phi_axis must be a non-empty 1-D array");
    if (size.is_none()) throw std::invalid_argument("phi_axis needs size (the number of points of the batch)");
    const auto n_phi = static_cast<std::size_t>(phi_axis.size());
    const auto n = py::cast<std::size_t>(size);
    if (first >= n_phi)
        throw std::invalid_argument("first must lie in [0, len(phi_axis)) = [0, " + std::to_string(n_phi) + "), got " +
                                    std::to_string(first));
    if (n > 0 && (first + n - 1) / n_phi >= static_cast<std::size_t>(rows))
        throw std::invalid_argument("the columns must hold one value per row of the batch: " + std::to_string(n) +
                                    " points from point " + std::to_string(first) + " of rows of " +
                                    std::to_string(n_phi) + " need " + std::to_string((first + n - 1) / n_phi + 1) +
                                    " rows, got " + std::to_string(rows));
    P->phi_axis = phi_axis.data();
    P->n_phi = n_phi;
    P->first = first;
    P->n = n;
    return n;
}

// Where the outputs go: fresh arrays, or the caller's (out: output name -> writable C-contiguous
// float64 array of the batch's shape, and 'status' -> int32 of n), written in place.
struct OutputArrays {
    std::vector<py::array> arrays;  // per output, then status
    std::vector<double*> ptrs;
    int* status = nullptr;
};

template <class T>
py::array given_output(const py::dict& out, const std::string& name, const std::vector<py::ssize_t>& shape) {
    if (!out.contains(name)) throw std::invalid_argument("out has no array '" + name + "'");
    py::object obj = out[py::str(name)];
    // The caller's own memory or nothing: no converted copy, which would be written in vain.
    const bool ok = py::isinstance<py::array>(obj) && [&] {
        py::array a = obj.cast<py::array>();
        return a.dtype().is(py::dtype::of<T>()) && a.writeable() && (a.flags() & py::array::c_style) &&
               std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()) == shape;
    }();
    if (!ok)
        throw std::invalid_argument("out['" + name + "'] must be a writable C-contiguous " +
                                    std::string(std::is_same<T, int>::value ? "int32" : "float64") +
                                    " array of the batch's shape");
    return obj.cast<py::array>();
}

OutputArrays output_arrays(const std::vector<Output>& outs, const std::vector<std::string>& names, py::ssize_t n,
                           std::size_t nx, const py::object& out_arg) {
    OutputArrays r;
    for (std::size_t j = 0; j < outs.size(); ++j) {
        const std::vector<py::ssize_t> shape = is_profile(outs[j]) ? std::vector<py::ssize_t>{n, static_cast<py::ssize_t>(nx)}
                                                                   : std::vector<py::ssize_t>{n};
        r.arrays.push_back(out_arg.is_none() ? py::array_t<double>(shape)
                                             : given_output<double>(out_arg.cast<py::dict>(), names[j], shape));
        r.ptrs.push_back(static_cast<double*>(r.arrays.back().mutable_data()));
    }
    r.arrays.push_back(out_arg.is_none() ? py::array_t<int>(n) : given_output<int>(out_arg.cast<py::dict>(), "status", {n}));
    r.status = static_cast<int*>(r.arrays.back().mutable_data());
    return r;
}

// The optional forms of a batch: the axis form and the caller's output arrays.
struct BatchForm {
    py::object phi_axis, size, out;
    std::size_t first;
};

// solve_batch on the columns with the GIL released; Ctrl-C (polled) or the token stop it.
py::dict solve_batch_py(const py::dict& columns, const std::vector<std::string>& outputs, const BatchArgs& args,
                        CancelToken* cancel, const py::object& x_arg, const BatchForm& form) {
    py::ssize_t n = -1;
    const std::vector<Column> cols = read_columns(columns, &n);
    std::vector<Output> outs;
    for (const auto& o : outputs) outs.push_back(output_from_name(o));
    const Column x = read_x(x_arg, std::any_of(outs.begin(), outs.end(), is_profile));
    const SolveOptions opt = solve_options(args);
    BatchParams P{cols[0].data(), cols[1].data(), cols[2].data(), cols[3].data(), cols[4].data(),
                  cols[5].data(), cols[6].data(), cols[7].data(), cols[8].data(), cols[9].data(),
                  static_cast<std::size_t>(n)};
    const Column phi_axis = form.phi_axis.is_none() ? Column() : py::cast<Column>(form.phi_axis);
    if (!form.phi_axis.is_none()) n = static_cast<py::ssize_t>(set_axis_form(&P, phi_axis, form.first, form.size, n));
    if (std::any_of(outs.begin(), outs.end(), is_profile)) {
        P.x = x.data();
        P.nx = static_cast<std::size_t>(x.size());
    }
    OutputArrays result = output_arrays(outs, outputs, n, P.nx, form.out);
    BatchControl control;
    std::atomic<bool> interrupt_flag{false};
    control.cancel = cancel ? &cancel->flag : &interrupt_flag;
    bool interrupted = false;
    control.poll = [&interrupted] { return interrupted = python_signal_pending(); };
    {
        py::gil_scoped_release release;
        solve_batch(P, opt, outs, result.ptrs.data(), result.status, args.workers, args.variance_tables, control,
                    args.phi_tables, args.fill_tables);
    }
    if (interrupted) throw py::error_already_set();  // the KeyboardInterrupt, after the join
    py::dict d;
    for (std::size_t j = 0; j < outs.size(); ++j) d[py::str(outputs[j])] = result.arrays[j];
    d["status"] = result.arrays.back();
    return d;
}

const char* SOLVE_BATCH_DOC =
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
    "the threads stopped; no partial result is returned. phi_axis, first, size: the axis form of a map whose last "
    "axis is Phi (the columns other than Phi hold one value per row of the map, Phi is not read; the batch is the "
    "size points from point first of row 0, Phi taken from phi_axis), the same results as the per-point columns. "
    "out: a dict of the caller's arrays (each output, float64 of the batch's shape, and 'status', int32), "
    "written in place and returned.";

// Diagnostics of one fill interpolant (for tests and benchmarks).
py::dict fill_interpolant_info(const Mixture& mixture, double fill, double rtol, bool lower, std::size_t nmax) {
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
}

// The work counters and diagnostics of the shared paths, and the test hook.
void bind_batch_diagnostics(py::module_& m) {
    m.def(
        "_inject_batch_fault", &testing::inject_batch_fault, py::arg("index"), py::arg("kind"),
        "Test hook: the batch point with this index throws (kind 1: bad_alloc -> MemoryError, 2: runtime_error); "
        "index -1 disables it. Process-wide: tests only.");
    m.def("phi_interpolant_evaluations", &phi_interpolant_evaluations,
          "Right-hand sides spent so far in this process on the nodes of Phi interpolants (benchmark work count)");
    m.def("fill_interpolant_evaluations", &fill_interpolant_evaluations,
          "Right-hand sides spent so far in this process on the nodes of fill interpolants (benchmark work count)");
    m.def("_fill_interpolant", &fill_interpolant_info, py::arg("mixture"), py::arg("fill"), py::arg("rtol") = 1e-8,
          py::arg("lower") = true, py::arg("nmax") = 200000,
          "Diagnostics of one fill interpolant (docs/methods.md): usable, degree, the tails of g and r, the nodes' "
          "range of logit(u0), the right-hand sides spent. For tests and benchmarks.");
    m.def("variance_table_evaluations", &variance_table_evaluations,
          "Right-hand sides spent so far in this process on the nodes and checks of variance tables (benchmark "
          "work count)");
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
           int workers, std::size_t nmax, double hmin, bool variance_tables, CancelToken* cancel, py::object x_arg,
           bool phi_tables, bool fill_tables, py::object phi_axis, std::size_t first, py::object size, py::object out) {
            const BatchArgs args{rtol, method, workers, nmax, hmin, variance_tables, phi_tables, fill_tables};
            return solve_batch_py(columns, outputs, args, cancel, x_arg, BatchForm{phi_axis, size, out, first});
        },
        py::arg("columns"), py::arg("outputs"), py::arg("rtol") = 1e-8, py::arg("method") = "auto",
        py::arg("workers") = 0, py::arg("nmax") = 200000, py::arg("hmin") = 1e-14, py::arg("variance_tables") = false,
        py::arg("cancel") = py::none(), py::arg("x") = py::none(), py::arg("phi_tables") = false,
        py::arg("fill_tables") = false, py::arg("phi_axis") = py::none(), py::arg("first") = 0,
        py::arg("size") = py::none(), py::arg("out") = py::none(), SOLVE_BATCH_DOC);
    bind_batch_diagnostics(m);
    m.def("status_message", &status_message, py::arg("status"), "Message of a status code");
}
