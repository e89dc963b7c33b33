"""Honest uncertainties: 200 noisy copies of the model's profile at a known truth per scene; the
stated 1-sigma intervals must hold the truth in 68.3 % of them (within 3 binomial standard
deviations, +- 0.10), and the pulls (value - truth)/error must have mean ~0 and spread ~1.

Seeded; 6 bins of sigma = 0.01 on x in (0.05, 0.95), half fill. The table in docs/fit.md comes
from bench/fit_coverage.py with more repetitions and more cases.
"""

import pytest

from drumseg.fitting.synthetic import coverage

REPS = 200
CASES = [
    ("surface", {"s": 3.0}, ("s",)),
    ("surface", {"s": 3.0}, ("s", "Phi")),
    ("percolation", {"p": 3.0}, ("p",)),
    ("size", {"theta": -0.3, "gamma_c": 0.5}, ("theta", "gamma_c")),
    ("general", {"g_aa": 1.0, "g_ab": 1.2, "g_ba": 0.8, "g_bb": 1.0, "c_a": 2.0, "c_b": 1.0}, ("c_a", "g_ab")),
]


@pytest.mark.parametrize("scene, truth, free", CASES, ids=[f"{c[0]}-{'+'.join(c[2])}" for c in CASES])
def test_68_percent_intervals_cover_the_truth(scene, truth, free):
    out = coverage(scene, truth, free, reps=REPS, sigma=0.01, bins=6, seed=2026)
    assert out["failed"] == 0
    for k in free:
        c = out[k]
        assert 0.583 <= c["covered"] <= 0.783, (k, c)
        assert abs(c["pull_mean"]) < 0.22, (k, c)        # 3 / sqrt(200): the values recover the truth
        assert 0.85 < c["pull_std"] < 1.15, (k, c)      # errors neither too small nor too large
    assert 0.3 < out["median_pvalue"] < 0.7              # chi2 follows its distribution
