"""The DEM's clock (drumseg.measurement.clock) on synthetic index series with a known time constant.

Truth: I(t) = I0 + (I_inf - I0)(1 - e^{-t/T}) reaches 50, 63 (1 - 1/e) and 90 % of its rise at
T ln 2, T and T ln 10. The noise is AR(1) (correlated from snapshot to snapshot, as a DEM's index is).
"""

import math

import numpy as np
import pytest

from drumseg.measurement.synthetic import ar1_noise as ar1
from drumseg.measurement.clock import FRACTIONS, clock, rise_times

T, I0, I_INF = 2.0, 0.1, 0.6
REV = np.arange(301) / 20.0  # the shared drum's snapshots: 1/20 revolution apart, 15 revolutions


def truth(t):
    return I0 + (I_INF - I0) * -np.expm1(-t / T)




def test_rise_times_of_an_exact_exponential():
    t = np.linspace(0, 15, 30001)
    r = rise_times(t, truth(t), plateau=I_INF)
    assert r["t50"] == pytest.approx(T * math.log(2), abs=1e-6)
    assert r["t63"] == pytest.approx(T, abs=1e-6)
    assert r["t90"] == pytest.approx(T * math.log(10), abs=1e-6)
    assert r["note"] == ""
    assert set(FRACTIONS) == {"t50", "t63", "t90"}


def test_rise_times_not_reached_are_nan_and_said():
    t = np.linspace(0, 3, 301)  # 1 - e^{-1.5} = 78 % of the rise
    r = rise_times(t, truth(t), plateau=I_INF)
    assert np.isfinite(r["t50"]) and np.isnan(r["t90"]) and "t90" in r["note"]


def test_noiseless_series_reads_its_time_constant():
    r = clock(truth(REV), REV, steady_from=10.0, n_boot=20)
    # the plateau is the window's mean (within e^{-5} of I_inf), the times within the snapshots' spacing
    assert r.t63 == pytest.approx(T, abs=0.05)
    assert r.start == pytest.approx(I0)


def test_bootstrap_errors_cover_the_truth():
    rng = np.random.default_rng(7)
    hits, n = {k: 0 for k in FRACTIONS}, 60
    truth_t = {"t50": T * math.log(2), "t63": T, "t90": T * math.log(10)}
    for _ in range(n):
        y = truth(REV) + ar1(rng, REV.size, 0.02, 0.5)
        r = clock(y, REV, steady_from=10.0, n_boot=200, seed=int(rng.integers(1 << 30)))
        for k in FRACTIONS:
            hits[k] += abs(getattr(r, k) - truth_t[k]) <= getattr(r, k + "_err")
    # one-sigma errors: about 68 % coverage; 60 series leave a binomial spread of +-6 %
    for k in FRACTIONS:
        assert 0.5 <= hits[k] / n <= 0.88, (k, hits[k])


def test_dataset_input_needs_a_revolution_coordinate():
    xr = pytest.importorskip("xarray")
    ds = xr.Dataset({"index_series": ("snapshot", truth(REV))})
    with pytest.raises(ValueError, match="revolution"):
        clock(ds)
    ds = ds.assign_coords(revolution=("snapshot", REV))
    assert clock(ds, steady_from=10.0, n_boot=20).t63 == pytest.approx(T, abs=0.05)


@pytest.mark.parametrize("kwargs, name", [(dict(steady_from=20.0), "steady_from"), (dict(n_boot=3), "n_boot"),
                                          (dict(block=0), "block")])
def test_bad_input_names_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=name):
        clock(truth(REV), REV, **kwargs)


def test_time_scale_recovers_a_known_stretch():
    """The measured rise is the model's slowed by k = T / T_model: time_scale finds k within its errors."""
    from drumseg.measurement.clock import time_scale

    tm = np.linspace(0, 15, 1501)
    im = -np.expm1(-tm / 0.3)  # the model: time constant 0.3 revolutions, so k = T / 0.3
    exact = time_scale(truth(REV), tm, im, REV, steady_from=10.0, n_boot=20)
    # noise-free: off only by the plateau window's own rise (e^-5 of it left at t = 10: the window's mean is
    # 0.3 % short of the plateau, which stretches the normalised rise) and the model grid's interpolation
    assert exact.k == pytest.approx(T / 0.3, rel=1e-2)
    rng = np.random.default_rng(7)
    for seed in range(3):
        y = truth(REV) + ar1(rng, REV.size, 0.02, 0.5)
        r = time_scale(y, tm, im, REV, steady_from=10.0, n_boot=60, seed=seed)
        assert abs(r.k - T / 0.3) < 3.5 * r.k_err
        assert 0 < r.k_err < 0.2 * r.k
        assert r.chi2 / r.ndf == pytest.approx(1.0, abs=0.6)  # the stretched shape is the true one


@pytest.mark.parametrize("kwargs, word", [
    (dict(index_model=np.zeros(50)), "does not rise"),
    (dict(revolution_model=np.linspace(1, 0, 50)), "revolution_model"),
    (dict(bounds=(2.0, 1.0)), "bounds"),
    (dict(n_boot=3), "n_boot"),
])
def test_time_scale_refusals_name_the_parameter(kwargs, word):
    from drumseg.measurement.clock import time_scale

    args = dict(revolution_model=np.linspace(0, 15, 50), index_model=-np.expm1(-np.linspace(0, 15, 50)))
    args.update(kwargs)
    with pytest.raises(ValueError, match=word):
        time_scale(truth(REV), args.pop("revolution_model"), args.pop("index_model"), REV, steady_from=10.0, **args)
