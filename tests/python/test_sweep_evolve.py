"""Maps of the transient's outputs (t50, t63, t90): the same numbers as drumseg.evolve, and at half
fill the closed form of the one-pass ramp (docs/evolve.md: every circle circulates in half a
revolution and the first pass already deposits the steady bed, so the index's rise is linear for
half a revolution: t_q = q / 2 revolutions for the share q of the rise)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import drumseg


def test_half_fill_ramp_closed_form():
    ds = drumseg.sweep("surface", s=[3.0, 10.0], Phi=[0.3, 0.6], outputs=("t50", "t63", "t90"), progress=False)
    assert np.all(ds.status.values >= 0)
    np.testing.assert_allclose(ds.t50.values, 0.25, rtol=1e-6)
    np.testing.assert_allclose(ds.t63.values, 0.5 * (1.0 - math.exp(-1.0)), rtol=1e-6)
    np.testing.assert_allclose(ds.t90.values, 0.45, rtol=1e-6)


def test_map_equals_evolve_at_another_fill():
    ps, fill = [1.0, 3.0], 0.3
    ds = drumseg.sweep("percolation", p=ps, fill=fill, outputs=("index", "t63", "t90"), revolutions=20.0,
                       progress=False)
    for i, p in enumerate(ps):
        ev = drumseg.evolve(drumseg.Mixture.percolation(p), Phi=0.5, drum=drumseg.Drum(fill), revolutions=20.0)
        assert ds.t63.values[i] == pytest.approx(float(ev.t63), rel=1e-9)
        assert ds.t90.values[i] == pytest.approx(float(ev.t90), rel=1e-9)
        sol = drumseg.solve(drumseg.Mixture.percolation(p), 0.5, drum=drumseg.Drum(fill))
        assert ds.index.values[i] == sol.index  # the steady outputs beside them: the per-point path


def test_revolutions_is_checked():
    with pytest.raises(ValueError, match="revolutions"):
        drumseg.sweep("surface", s=2.0, outputs=("t63",), revolutions=-1.0, progress=False)


def test_thick_map_of_rise_times_equals_evolve():
    """sweep('thick', outputs=('t63', ...)): each point's rise times are drumseg.evolve's, the steady index
    beside them thick_solve's; slower segregation (smaller Lambda at the same Pe) takes longer."""
    lams = [1.0, 0.3]
    ds = drumseg.sweep("thick", eps=0.3, Lambda=lams, Pe=3.0, fill=0.5, outputs=("index", "t63", "t90"),
                       revolutions=4.0, progress=False)
    assert np.all(ds.status.values >= 0)
    for i, lam in enumerate(lams):
        mix = drumseg.Mixture.thick(eps=0.3, Lambda=lam, Pe=3.0)
        ev = drumseg.evolve(mix, Phi=0.5, drum=drumseg.Drum(0.5), revolutions=4.0)
        assert ds.t63.values[i] == float(ev.t63) and ds.t90.values[i] == float(ev.t90)
        assert ds.index.values[i] == pytest.approx(drumseg.solve(mix, 0.5).index, abs=1e-9)
    assert ds.t63.values[1] > ds.t63.values[0]
