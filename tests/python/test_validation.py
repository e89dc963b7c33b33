"""Bad input: every public entry raises ValueError naming the parameter and its allowed range.

API.md: "Bad input (NaN, Phi outside (0,1), fill outside (0,1), negative coefficients, C <= 0,
rtol <= 0, unknown scene or method, wrong array shapes) raises ValueError naming the parameter
and the allowed range. Nothing crashes, hangs or returns silent NaN."

Each case asserts on the message: the parameter's name and (where the contract says so) its
range. The nastiest inputs are also run in a child interpreter, so that an abort inside the
C++ core or GSL would show as a non-zero exit code instead of killing the test run.
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from drumseg import Drum, Flow, Mixture, _core, solve

NAN, INF = float("nan"), float("inf")
BAD_REAL = [NAN, INF, -INF]
POSITIVE = r"(> ?0|positive)"  # allowed-range wording for coefficients
UNIT = r"\(0, ?1\)"


def raises(name, rng=None):
    """pytest.raises(ValueError) whose message names `name` (a regex) and, if given, the range."""
    pattern = name if rng is None else rf"(?s)(?=.*{name})(?=.*{rng})"
    return pytest.raises(ValueError, match=pattern)


# ------------------------------------------------------------------ Mixture
@pytest.mark.parametrize("value", BAD_REAL + [0.0, -1.0, -1e-300])
def test_surface_s(value):
    with raises(r"\bs\b", POSITIVE):
        Mixture.surface(value)


@pytest.mark.parametrize("factory", [Mixture.surface, Mixture.size, Mixture.percolation])
@pytest.mark.parametrize("which", ["gamma_a", "gamma_c"])
@pytest.mark.parametrize("value", BAD_REAL + [0.0, -2.0])
def test_scene_gamma_scalars(factory, which, value):
    first = {Mixture.surface: 2.0, Mixture.size: 0.1, Mixture.percolation: 3.0}[factory]
    with raises(which, POSITIVE):
        factory(first, **{which: value})


@pytest.mark.parametrize("value", BAD_REAL + [-1.0, 1.0, 1.5, -7.0])
def test_size_theta(value):
    with raises("theta", r"\(-1, ?1\)"):
        Mixture.size(value)


@pytest.mark.parametrize("value", BAD_REAL)
def test_percolation_p_non_finite(value):
    with raises(r"\bp\b", "finite"):
        Mixture.percolation(value)


@pytest.mark.parametrize("i,j", [(0, 0), (0, 1), (1, 0), (1, 1)])
@pytest.mark.parametrize("value", BAD_REAL + [0.0, -1.0])
def test_general_gamma_a_entries(i, j, value):
    ga = [[1.0, 1.0], [1.0, 1.0]]
    ga[i][j] = value
    with raises(re.escape(f"gamma_a[{i}][{j}]"), POSITIVE):
        Mixture(gamma_a=ga, gamma_c=(1.0, 1.0))


@pytest.mark.parametrize("i", [0, 1])
@pytest.mark.parametrize("value", BAD_REAL + [0.0, -1.0])
def test_general_gamma_c_entries(i, value):
    gc = [1.0, 1.0]
    gc[i] = value
    with raises(re.escape(f"gamma_c[{i}]"), POSITIVE):
        Mixture(gamma_c=gc)


@pytest.mark.parametrize("value", BAD_REAL + [0.0, -1.0])
def test_general_a(value):
    with raises(r"\ba\b", POSITIVE):
        Mixture(a=value)


@pytest.mark.parametrize("value", BAD_REAL)
def test_general_p(value):
    with raises(r"\bp\b"):
        Mixture(p=value)


@pytest.mark.parametrize("gamma_a", [(1.0, 2.0, 3.0), ((1, 1, 1), (1, 1, 1), (1, 1, 1)), 3.0, None, "ab"])
def test_general_gamma_a_shape(gamma_a):
    with raises("gamma_a"):
        Mixture(gamma_a=gamma_a)


@pytest.mark.parametrize("gamma_c", [(1.0, 2.0, 3.0), 3.0, None, ("a", "b")])
def test_general_gamma_c_shape(gamma_c):
    with raises("gamma_c"):
        Mixture(gamma_c=gamma_c)


@pytest.mark.parametrize("factory,name", [(Mixture.surface, r"\bs\b"), (Mixture.size, "theta"),
                                          (Mixture.percolation, r"\bp\b")])
@pytest.mark.parametrize("value", ["two", None, [1.0], {}, 1 + 2j])
def test_scene_parameter_wrong_type(factory, name, value):
    with raises(name):
        factory(value)


# ------------------------------------------------------------------ Drum
@pytest.mark.parametrize("value", BAD_REAL + [0.0, 1.0, -0.1, 1.5, -1e-300, 1 + 1e-15])
def test_drum_fill(value):
    with raises("fill", UNIT):
        Drum(value)


@pytest.mark.parametrize("value", ["half", None, [0.5], 0.5j])
def test_drum_fill_wrong_type(value):
    with raises("fill"):
        Drum(value)


# ------------------------------------------------------------------ Flow
def test_flow_no_flow_when_tan_theta_below_mu():
    """C = g (sin theta_r - mu cos theta_r) <= 0 means tan theta_r <= mu: the layer does not flow."""
    with raises(r"\bC\b", r"> ?0"):
        Flow(1, 0.3, 0.5)
    with raises(r"\bC\b", r"> ?0"):
        Flow(1, math.atan(0.5), 0.5 + 1e-12)
    with raises(r"tan\(theta_r\) > mu"):
        Flow(2.0, 0.5, 1.0, 0.1)


def test_flow_no_flow_at_one_composition():
    """With per-species angle/friction, C must be > 0 at every composition, not only the ends' mean."""
    with raises(r"\bC\b", "composition"):
        Flow(1, (0.5, 0.2), (0.1, 0.3))


@pytest.mark.parametrize("value", [-1.0, -1e-12] + BAD_REAL)
def test_flow_lam(value):
    with raises("lam", ">= ?0"):
        Flow(1, 0.5, 0.1, value)


@pytest.mark.parametrize("value", [0.0, -0.1, math.pi / 2, 2.0, 3.5] + BAD_REAL)
def test_flow_theta_r(value):
    with raises("theta_r", r"\(0, ?pi/2\)"):
        Flow(1, value, 0.0)


@pytest.mark.parametrize("pair", [(0.5, 0.0), (math.pi / 2, 0.5), (0.5, NAN)])
def test_flow_theta_r_pair(pair):
    with raises("theta_r", r"\(0, ?pi/2\)"):
        Flow(1, pair, 0.0)


@pytest.mark.parametrize("value", [0.0, -1.0] + BAD_REAL)
def test_flow_g(value):
    with raises(r"\bg\b", r"> ?0"):
        Flow(value, 0.5, 0.1)


@pytest.mark.parametrize("value", [-1.0, -1e-300, (0.1, -0.1)] + BAD_REAL)
def test_flow_mu(value):
    with raises("mu", ">= ?0"):
        Flow(1, 0.5, value)


@pytest.mark.parametrize("field,args", [("theta_r", (1, (0.5,), 0.1)), ("theta_r", (1, (0.5, 0.5, 0.5), 0.1)),
                                        ("theta_r", (1, "steep", 0.1)), ("theta_r", (1, None, 0.1)),
                                        ("mu", (1, 0.5, "rough")), ("g", ("one", 0.5, 0.1)),
                                        ("lam", (1, 0.5, 0.1, "lots"))])
def test_flow_wrong_types(field, args):
    with raises(field):
        Flow(*args)


# ------------------------------------------------------------------ solve
S = Mixture.surface(2.0)
ODE = Mixture.percolation(3.0)


@pytest.mark.parametrize("value", BAD_REAL + [0.0, 1.0, -0.1, 1.1, -1e-300, 1 + 1e-16])
@pytest.mark.parametrize("m", [S, ODE], ids=["surface", "ode"])
def test_solve_Phi(m, value):
    with raises("Phi", UNIT):
        solve(m, value)


@pytest.mark.parametrize("value", [None, "half", [0.5], np.array([0.5, 0.5]), 0.5j])
def test_solve_Phi_wrong_type(value):
    with raises("Phi"):
        solve(S, value)


@pytest.mark.parametrize("value", [0.0, -1e-8, -INF, NAN, INF, 1.0, 2.0])
@pytest.mark.parametrize("m", [S, ODE], ids=["surface", "ode"])
def test_solve_rtol(m, value):
    with raises("rtol", UNIT):
        solve(m, 0.5, rtol=value)


@pytest.mark.parametrize("value", [None, "tight", [1e-8]])
def test_solve_rtol_wrong_type(value):
    with raises("rtol"):
        solve(S, 0.5, rtol=value)


@pytest.mark.parametrize("value", ["foo", "", "ode-foo", "RK8PD", "rk45", "closed_form", "auto "])
def test_solve_unknown_method_lists_the_valid_ones(value):
    with pytest.raises(ValueError) as err:
        solve(S, 0.5, method=value)
    msg = str(err.value)
    assert "method" in msg
    for name in ("auto", "closed-form", "rk8pd", "rkck", "rkf45", "rk4imp", "msbdf"):
        assert f"'{name}'" in msg, (name, msg)


@pytest.mark.parametrize("value", [None, 3, ["rk8pd"]])
def test_solve_method_wrong_type(value):
    with raises("method"):
        solve(S, 0.5, method=value)


def test_solve_closed_form_needs_the_surface_scene():
    for m in (ODE, Mixture.size(0.2), Mixture(gamma_a=((1, 2), (3, 4)))):
        with raises("closed-form", "surface"):
            solve(m, 0.5, method="closed-form")


@pytest.mark.parametrize("x", [[1.0], [-1.0], [0.5, 1.0], [1 + 1e-16], [-1 - 1e-16], [2.0], [NAN], [INF],
                               [-INF], [0.0, NAN, 0.5], [None]])
@pytest.mark.parametrize("m", [S, ODE], ids=["surface", "ode"])
def test_solve_x_outside(m, x):
    with raises(r"\bx\b", r"\(-1, ?1\)"):
        solve(m, 0.5, x=x)


@pytest.mark.parametrize("x", [np.zeros((2, 2)), [[0.1, 0.2]], np.zeros((1, 1, 1))])
def test_solve_x_not_1d(x):
    with raises(r"\bx\b", "1-D"):
        solve(S, 0.5, x=x)


@pytest.mark.parametrize("x", ["abc", ["a", "b"], [0.1, "b"], {"x": 1}, [0.5 + 0.5j]])
def test_solve_x_wrong_type(x):
    with raises(r"\bx\b"):
        solve(S, 0.5, x=x)


def test_solve_x_scalar_is_accepted_or_rejected_consistently():
    """The error for a 0-d x says 'x must be a scalar or a 1-D array': then a scalar must work."""
    try:
        sol = solve(S, 0.5, x=0.25)
    except ValueError as err:
        assert "scalar" not in str(err), f"the message allows scalars but a scalar is rejected: {err}"
    else:
        assert np.atleast_1d(sol.x).size == 1 and np.isfinite(np.atleast_1d(sol.u_alpha)).all()


def test_solve_empty_x_is_fine():
    sol = solve(S, 0.5, x=[])
    assert sol.x.size == 0 and sol.u_alpha.size == 0 and np.isfinite(sol.index)


@pytest.mark.parametrize("kw,name", [(dict(mixture="surface"), "mixture"), (dict(mixture=S.to_core()), "mixture"),
                                     (dict(mixture=None), "mixture"), (dict(drum=0.5), "drum"),
                                     (dict(drum=None), "drum"), (dict(flow=1.0), "flow"),
                                     (dict(flow=Flow(1, 0.5, 0.1).to_core()), "flow")])
def test_solve_wrong_object_types(kw, name):
    args = dict(mixture=S, Phi=0.5)
    args.update(kw)
    m = args.pop("mixture")
    with raises(name):
        solve(m, **args)


# ------------------------------------------------------------------ _core.solve_batch
def _cols(n=4, **kw):
    one = np.ones(n)
    cols = dict(g_aa=one, g_ab=one, g_ba=one, g_bb=one, c_a=2 * one, c_b=one, p=0 * one, a=one, Phi=0.5 * one,
                fill=0.5 * one)
    cols.update(kw)
    return cols


NAMES = ["g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "p", "a", "Phi", "fill"]


@pytest.mark.parametrize("name", NAMES)
def test_batch_mismatched_column_lengths(name):
    # the first column sets the expected length, so an odd first column shows as its neighbour
    culprit = "g_ab" if name == "g_aa" else name
    with raises(culprit, "same length"):
        _core.solve_batch(_cols(**{name: np.full(3, 0.5)}), ["index"])


@pytest.mark.parametrize("name", NAMES)
def test_batch_missing_column(name):
    cols = _cols()
    del cols[name]
    with raises(re.escape(f"'{name}'"), "missing"):
        _core.solve_batch(cols, ["index"])


@pytest.mark.parametrize("bad", ["foo", "Index", "psi", ""])
def test_batch_unknown_output_lists_the_valid_ones(bad):
    with pytest.raises(ValueError) as err:
        _core.solve_batch(_cols(), ["index", bad])
    msg = str(err.value)
    assert "outputs" in msg and repr(bad) in msg
    for name in _core.output_names():
        assert f"'{name}'" in msg


@pytest.mark.parametrize("name", ["Phi", "c_a", "fill"])
def test_batch_column_not_1d(name):
    with raises(name, "1-D"):
        _core.solve_batch(_cols(**{name: np.full((4, 1), 0.5)}), ["index"])
    with raises(name, "1-D"):
        _core.solve_batch(_cols(**{name: 0.5}), ["index"])


@pytest.mark.parametrize("name", ["Phi", "g_ab"])
def test_batch_column_wrong_type(name):
    with raises(name):
        _core.solve_batch(_cols(**{name: np.array(["a", "b", "c", "d"])}), ["index"])


@pytest.mark.parametrize("value", [0.0, -1.0, NAN, INF, 1.0])
def test_batch_rtol(value):
    with raises("rtol", UNIT):
        _core.solve_batch(_cols(), ["index"], rtol=value)


def test_batch_unknown_method():
    with pytest.raises(ValueError) as err:
        _core.solve_batch(_cols(), ["index"], method="euler")
    assert "method" in str(err.value) and "'msbdf'" in str(err.value)


def test_batch_nmax_hmin():
    with raises("nmax"):
        _core.solve_batch(_cols(), ["index"], nmax=0)
    with raises("hmin"):
        _core.solve_batch(_cols(), ["index"], hmin=-1.0)
    with raises("hmin"):
        _core.solve_batch(_cols(), ["index"], hmin=NAN)


def test_batch_bad_points_are_flagged_not_raised():
    """A map keeps going past a bad point: that point gets a negative status and NaN outputs."""
    Phi = np.array([0.5, NAN, 1.5, 0.5, 0.5, 0.5])
    fill = np.array([0.5, 0.5, 0.5, 0.0, 0.5, 0.5])
    g_aa = np.array([1.0, 1.0, 1.0, 1.0, -1.0, 1.0])
    cols = _cols(6, Phi=Phi, fill=fill, g_aa=g_aa)
    r = _core.solve_batch(cols, ["index", "u0", "loading_residual"])
    st = r["status"]
    assert st[0] >= 0 and st[5] >= 0
    assert np.all(st[1:5] < 0)
    for k in ("index", "u0", "loading_residual"):
        assert np.all(np.isnan(r[k][1:5])) and np.all(np.isfinite(r[k][[0, 5]]))
    assert "outside" in _core.status_message(int(st[1]))


def test_batch_empty_and_no_outputs():
    r = _core.solve_batch(_cols(0), ["index"])
    assert r["index"].size == 0 and r["status"].size == 0
    r = _core.solve_batch(_cols(), [])
    assert set(r) == {"status"} and np.all(r["status"] >= 0)


# ------------------------------------------------------------------ nothing crashes the interpreter
NASTY = textwrap.dedent(r"""
    import math, numpy as np, drumseg
    from drumseg import _core, Mixture, Drum, Flow, solve
    nan, inf = float("nan"), float("inf")
    names = list(_core.output_names())
    tiny, huge = 5e-324, 1.7976931348623157e308
    # batch: every column at its most hostile, with the harshest solver options
    v = np.array([nan, inf, -inf, 0.0, -0.0, tiny, huge, 1e-300, 1 - 1e-16, -1.0, 0.5, 700.0, -700.0, 1e308])
    n = v.size
    rng = np.random.default_rng(0)
    for method in ("auto", "rk8pd", "rk4imp", "msbdf", "rkf45", "rkck", "closed-form"):
        for rep in range(3):
            cols = {k: rng.permutation(v) for k in ("g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "p", "a",
                                                     "Phi", "fill")}
            r = _core.solve_batch(cols, names, rtol=1e-8, method=method, workers=4, nmax=1000, hmin=0.0)
            assert r["status"].shape == (n,)
    # single points through the public API at extremes that are still legal (kept to what returns
    # within seconds: p = -700 at Phi = 1e-300 with fill -> 1 and rk4imp takes ~40 s, see docs/limits.md)
    pts = [(Mixture.percolation(700.0), 1 - 1e-16), (Mixture.percolation(-700.0), 1e-300),
           (Mixture.percolation(1e300), 0.5), (Mixture.percolation(-1e300), 0.5),
           (Mixture(gamma_a=((tiny, huge), (huge, tiny)), gamma_c=(huge, tiny), a=tiny), 0.5),
           (Mixture(gamma_a=((huge, tiny), (tiny, huge)), gamma_c=(tiny, huge), a=huge, p=1e308), 1e-300),
           (Mixture.size(1 - 1e-16), 1 - 1e-16), (Mixture.surface(huge), 0.5), (Mixture.surface(tiny), 0.5)]
    x = np.array([-np.nextafter(1, 0), -1e-300, 0.0, 5e-324, np.nextafter(1, 0)])
    for m, Phi in pts:
        for fill, methods in ((1e-300, ("auto",)), (0.5, ("auto", "rk4imp", "msbdf")), (1 - 1e-3, ("auto",))):
            for method in methods:
                try:
                    s = solve(m, Phi, drum=Drum(fill), x=x, rtol=1e-12, method=method)
                    assert isinstance(s.message, str)
                except ValueError:
                    pass
    for lam in (0.0, 5e-324, 1e-300, 1e300, huge):
        for th in (1e-300, np.nextafter(math.pi / 2, 0)):
            try:
                solve(Mixture.surface(3.0), 0.5, flow=Flow(huge, (th, 1e-3), (0.0, 0.0), lam), x=x)
            except ValueError:
                pass
    # the module-level helpers must not abort either
    mc = Mixture.size(0.3).to_core()
    for u in (nan, -1.0, 0.0, 1.0, 2.0):
        for q in (nan, -inf, -1.0, 0.0, inf):
            _core.closure_at(mc, u, q)
        _core.wall_limit(mc, u)
    _core.surface_u(huge, 0.5, np.array([0.0, 40.0, 1e300, nan]))
    print("OK")
""")


def test_nastiest_inputs_do_not_crash_the_interpreter():
    proc = subprocess.run([sys.executable, "-c", NASTY], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, \
        f"exit code {proc.returncode}\nstdout: {proc.stdout[-2000:]}\nstderr: {proc.stderr[-4000:]}"
    assert proc.stdout.strip().endswith("OK"), proc.stdout[-2000:]


def test_gsl_error_handler_is_off_in_a_fresh_interpreter():
    """GSL aborts by default on errors (domain, no progress); the core must have turned that off
    before the first call, whichever entry is used first."""
    code = textwrap.dedent(r"""
        import numpy as np
        from drumseg import _core
        cols = {k: np.array([1.0]) for k in ("g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "a")}
        cols.update(p=np.array([-700.0]), Phi=np.array([1 - 1e-16]), fill=np.array([1e-300]))
        _core.solve_batch(cols, ["index", "u0"], rtol=1e-15, method="rk4imp", nmax=1, hmin=0.0)
        print("OK")
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and proc.stdout.strip() == "OK", (proc.returncode, proc.stderr[-3000:])
