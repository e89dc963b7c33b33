"""Away from half fill the explicit steppers shoot u0 by Newton with the loading's sensitivity
(cpp/src/shooting.cpp), the implicit ones by Brent: both against the independent SciPy reference
(``drumseg.references.ode``: DOP853 at rtol 1e-13 with its own closure, brentq on the loading),
within the tolerance guarantee of test_honesty_core (u0: 1000 rtol min(Phi, 1-Phi); index: 100 rtol)."""

import pytest

import drumseg
from drumseg.benchmark.cases import Case
from drumseg.references.ode import ode_reference

CASES = [
    Case("perc-fill0.15", "percolation", {"p": 2}, fill=0.15),
    Case("size-fill0.7", "size", {"theta": 0.1}, Phi=0.6, fill=0.7),
]


@pytest.fixture(scope="module", params=CASES, ids=lambda c: c.name)
def case_and_ref(request):
    case = request.param
    return case, ode_reference(case.closure, case.Phi, case.fill, [0.5])


@pytest.mark.parametrize("method", ["rk8pd", "rkck", "msbdf"])
@pytest.mark.parametrize("rtol", [1e-6, 1e-9])
def test_shooting_meets_reference(case_and_ref, method, rtol):
    case, ref = case_and_ref
    sol = drumseg.solve(case.mixture, case.Phi, case.drum, x=[0.5], rtol=rtol, method=method)
    assert sol.success, sol.message
    m = min(case.Phi, 1 - case.Phi)
    assert abs(sol.u0 - ref["u0"]) <= 1000 * rtol * m + 1e-14, (sol.u0, ref["u0"])
    assert abs(sol.index - ref["index"]) <= 100 * rtol + 1e-14, (sol.index, ref["index"])
    assert abs(sol.loading_residual) <= 1e3 * rtol * m + 1e-13
