"""solve_batch(..., x=...) returns the profiles u_alpha, phi_alpha of every point, (n, len(x)),
bit for bit those of _core.solve at the same point and x, NaN where the point failed."""

from __future__ import annotations

import numpy as np
import pytest

from drumseg import _core

MIXTURES = {  # raw e16 coefficients (g_aa, g_ab, g_ba, g_bb, c_a, c_b, p, a)
    "surface": (1, 1, 1, 1, 3.0, 1, 0.0, 1),
    "percolation": (1, 1, 1, 1, 1, 1, 4.0, 1),
    "size": (1, 1.4, 0.6, 1, 1, 1, 0.0, 1),
    "general": (1.2, 0.9, 1.1, 0.8, 2.0, 0.5, 1.5, 1.3),
}
NAMES = ("g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "p", "a")


def _columns(rows):
    cols = {k: np.array([r[j] for r in rows], dtype=float) for j, k in enumerate(NAMES + ("Phi", "fill"))}
    return cols


def test_profiles_equal_single_solves():
    rng = np.random.default_rng(2)
    rows = []
    for name, m in MIXTURES.items():
        for _ in range(6):
            rows.append(m + (float(rng.uniform(0.01, 0.99)), float(rng.choice([0.5, rng.uniform(0.1, 0.9)]))))
    rows.append(MIXTURES["size"] + (1.5, 0.5))  # invalid Phi: NaN rows, status -7
    x = np.array([-0.99, -0.5, 0.0, 0.3, 0.7, 0.999999])
    r = _core.solve_batch(_columns(rows), ["u_alpha", "phi_alpha", "index", "u0"], rtol=1e-8, workers=2, x=x)
    assert r["u_alpha"].shape == (len(rows), len(x)) and r["u_alpha"].dtype == np.float64
    assert r["phi_alpha"].shape == (len(rows), len(x))
    for i, row in enumerate(rows[:-1]):
        s = _core.solve(_core.Mixture(*row[:6], p=row[6], a=row[7]), row[8], row[9], None, x, rtol=1e-8)
        assert r["status"][i] == s["status"]
        np.testing.assert_array_equal(r["u_alpha"][i], s["u_alpha"])
        np.testing.assert_array_equal(r["phi_alpha"][i], s["phi_alpha"])
        assert r["index"][i] == s["index"] and r["u0"][i] == s["u0"]
        if r["status"][i] == 0:  # (status 1, 3: NaN where the closure breaks, as in solve)
            assert np.isfinite(r["u_alpha"][i]).all()
    assert r["status"][-1] == -7
    assert np.isnan(r["u_alpha"][-1]).all() and np.isnan(r["phi_alpha"][-1]).all()


def test_profiles_need_x_in_range():
    cols = _columns([MIXTURES["surface"] + (0.3, 0.5)])
    with pytest.raises(ValueError, match="need x"):
        _core.solve_batch(cols, ["u_alpha"])
    with pytest.raises(ValueError, match=r"x must lie in \(-1, 1\).*got 1$"):
        _core.solve_batch(cols, ["u_alpha"], x=np.array([0.0, 1.0]))
    with pytest.raises(ValueError, match="1-D"):
        _core.solve_batch(cols, ["u_alpha"], x=np.zeros((2, 2)))
    # x without a profile output changes nothing
    a = _core.solve_batch(cols, ["index"], x=np.array([0.5]))
    b = _core.solve_batch(cols, ["index"])
    np.testing.assert_array_equal(a["index"], b["index"])
    assert "u_alpha" in _core.profile_output_names() and "u_alpha" not in _core.output_names()
