// Model pieces: mixture coefficients, the closure, fill geometry, velocity.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "drumseg/closure.hpp"
#include "drumseg/fill.hpp"
#include "drumseg/gsl_errors.hpp"
#include "drumseg/methods.hpp"
#include "drumseg/surface.hpp"
#include "drumseg/velocity.hpp"

namespace py = pybind11;
using namespace drumseg;

void bind_model(py::module_& m) {
    disable_gsl_abort();

    py::class_<Mixture>(m, "Mixture", "Coefficients of e16: amplification g_ij, capture c_i, percolation p, slope amplitude a")
        .def(py::init([](double g_aa, double g_ab, double g_ba, double g_bb, double c_a, double c_b, double p,
                         double a) {
                 Mixture x{g_aa, g_ab, g_ba, g_bb, c_a, c_b, p, a};
                 validate(x);
                 return x;
             }),
             py::arg("g_aa"), py::arg("g_ab"), py::arg("g_ba"), py::arg("g_bb"), py::arg("c_a"), py::arg("c_b"),
             py::arg("p") = 0.0, py::arg("a") = 1.0)
        .def_readonly("g_aa", &Mixture::g_aa)
        .def_readonly("g_ab", &Mixture::g_ab)
        .def_readonly("g_ba", &Mixture::g_ba)
        .def_readonly("g_bb", &Mixture::g_bb)
        .def_readonly("c_a", &Mixture::c_a)
        .def_readonly("c_b", &Mixture::c_b)
        .def_readonly("p", &Mixture::p)
        .def_readonly("a", &Mixture::a);

    py::class_<Flow>(m, "Flow", "Momentum-balance parameters (final5); angle and friction per species")
        .def(py::init([](double g, double theta_a, double theta_b, double mu_a, double mu_b, double lam) {
                 Flow f{g, theta_a, theta_b, mu_a, mu_b, lam};
                 validate(f);
                 return f;
             }),
             py::arg("g"), py::arg("theta_a"), py::arg("theta_b"), py::arg("mu_a"), py::arg("mu_b"), py::arg("lam"))
        .def("C", &Flow::C, py::arg("u"), "C = g (sin theta_r - mu cos theta_r) at composition u_alpha")
        .def_readonly("g", &Flow::g)
        .def_readonly("lam", &Flow::lam)
        .def_property_readonly("composition_dependent", &Flow::composition_dependent);

    m.def(
        "closure_at",
        [](const Mixture& mix, double u, double q) {
            const Closure c(mix);
            const ClosurePoint p = c.at(u, q);
            return py::dict(py::arg("phi") = p.phi, py::arg("dphi_du") = p.dphi_du, py::arg("F") = p.F,
                            py::arg("exists") = p.exists);
        },
        py::arg("mixture"), py::arg("u"), py::arg("q"),
        "phi_alpha, dphi/du and F at active-layer fraction u and q = 2x/(1-x^2)");
    m.def(
        "wall_limit", [](const Mixture& mix, double u) { return Closure(mix).wall_limit(u); }, py::arg("mixture"),
        py::arg("u_start"), "Limit of u(t) as t -> infinity from u_start on the deposition half");
    m.def(
        "surface_u",
        [](double s, double u0, py::array_t<double, py::array::c_style | py::array::forcecast> t) {
            auto out = py::array_t<double>(t.request().shape);
            const double* tp = t.data();
            double* op = out.mutable_data();
            const double y0 = std::log(u0) - std::log1p(-u0);
            for (py::ssize_t k = 0; k < t.size(); ++k) {
                const double y = surface_logit(s, y0, tp[k]);
                op[k] = y >= 0 ? 1.0 / (1.0 + std::exp(-y)) : std::exp(y) / (1.0 + std::exp(y));
            }
            return out;
        },
        py::arg("s"), py::arg("u0"), py::arg("t"), "pred8: u(t) of the surface scene from u(0) = u0");
    m.def(
        "fill_geometry",
        [](double f) {
            const Fill g = make_fill(f);
            return py::dict(py::arg("f") = g.f, py::arg("beta") = g.beta, py::arg("cot_beta") = g.cot_beta,
                            py::arg("area_bed") = g.area_bed, py::arg("area_dead") = g.area_dead,
                            py::arg("area_circ") = g.area_circ);
        },
        py::arg("fill"), "Chord half-angle and areas (units L^2) of a drum filled to the fraction f");
    m.def("velocity_closed_form", &velocity_closed_form, py::arg("C"), py::arg("lam"), py::arg("x"),
          "pred4 corrected: v = sqrt((C/lam)(1 - exp(-2 lam (1+x))))");
    m.def(
        "method_name", [](const std::string& name) { return method_name(method_from_name(name)); },
        py::arg("name"), "Canonical name of a method; ValueError lists the valid ones");
}
