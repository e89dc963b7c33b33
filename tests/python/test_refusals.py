"""Requests refused before any work, with a ValueError naming the parameter (issue 14 item 7).

Randomized over the entry points and the kinds of bad value, not only the reported examples.
"""

from __future__ import annotations

import numpy as np
import pytest

import drumseg
from drumseg import Drum, Flow, Mixture, cli, registry, solve, sweep

RNG = np.random.default_rng(20261216)
#: Values that are not numbers, though NumPy or float() would take some of them for one.
NOT_NUMBERS = ["0.5", b"0.5", True, np.bool_(False), 0.5 + 0j, np.complex128(0.5), None, [0.5, 0.5], {}, object()]


def _entries():
    """(name of the parameter, a call taking the bad value) for every public numeric input."""
    m = Mixture.surface(2.0)
    yield "s", lambda v: Mixture.surface(v)
    yield "theta", lambda v: Mixture.size(v)
    yield "p", lambda v: Mixture.percolation(v)
    yield "gamma_c", lambda v: Mixture.percolation(1.0, gamma_c=v)
    yield "a", lambda v: Mixture(a=v)
    yield "fill", lambda v: Drum(v)
    yield "Phi", lambda v: solve(m, v)
    yield "rtol", lambda v: solve(m, 0.5, rtol=v)
    yield "atol", lambda v: solve(m, 0.5, atol=v)
    yield "hmin", lambda v: solve(m, 0.5, hmin=v)
    yield "nmax", lambda v: solve(m, 0.5, nmax=v)
    yield "lam", lambda v: Flow(1.0, 0.6, 0.3, v)
    yield "g", lambda v: Flow(v, 0.6, 0.3)
    for sc in registry.SCENES.values():
        required = {p.name: 0.3 for p in sc.params if p.required}
        for p in sc.all_params:
            yield p.name, (lambda v, sc=sc, p=p, required=required:
                           sweep(sc.name, progress=False, **dict(required, **{p.name: v})))
    yield "rtol", lambda v: sweep("surface", s=2.0, rtol=v, progress=False)
    yield "hmin", lambda v: sweep("surface", s=2.0, hmin=v, progress=False)
    yield "nmax", lambda v: sweep("surface", s=2.0, nmax=v, progress=False)
    yield "workers", lambda v: sweep("surface", s=2.0, workers=v, progress=False)


ENTRIES = list(_entries())
CASES = [(name, call, NOT_NUMBERS[RNG.integers(len(NOT_NUMBERS))]) for name, call in ENTRIES for _ in range(3)]


@pytest.mark.parametrize("name,call,value", CASES, ids=[f"{n}-{type(v).__name__}" for n, _, v in CASES])
def test_not_a_number_is_refused_naming_the_parameter(name, call, value):
    if name == "nmax" and isinstance(value, list) or name == "workers" and value is None:
        value = "1"  # None is valid for workers; a list is not an int either way
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        call(value)


@pytest.mark.parametrize("seed", range(6))
def test_repeated_or_unsorted_axes_are_refused(seed):
    rng = np.random.default_rng(seed)
    axis = np.sort(rng.uniform(0.05, 0.95, 12))
    bad = axis.copy()
    if seed % 2:  # a repeated value
        k = rng.integers(1, bad.size)
        bad[k] = bad[k - 1]
        what = "repeats a value"
    else:  # shuffled
        while np.all(np.diff(bad) > 0) or np.all(np.diff(bad) < 0):
            bad = rng.permutation(axis)
        what = "is not sorted"
    with pytest.raises(ValueError, match=rf"Phi {what}"):
        sweep("surface", s=2.0, Phi=bad, progress=False)
    # the same axis sorted either way is fine
    sweep("surface", s=2.0, Phi=axis[::-1], outputs=("u0",), progress=False)


@pytest.mark.parametrize("seed", range(4))
def test_maps_beyond_memory_are_refused_before_allocation(seed):
    """Random axis lengths whose product is far beyond memory (up to overflowing int64)."""
    rng = np.random.default_rng(seed)
    names = [p.name for p in registry.SCENES["general"].all_params]
    k = rng.integers(4, len(names) + 1)
    n = int(rng.integers(2000, 4000)) if k < 8 else 200
    params = {name: np.linspace(0.1, 0.9, n) for name in names[:k]}
    with pytest.raises(ValueError, match=r"points .* GiB, more than half this machine's"):
        sweep("general", progress=False, **params)


@pytest.mark.parametrize("argv,match", [
    (["figures", "--out", "x", "--map-points", "-1"], "--map-points must be an integer >= 0"),
    (["solve", "surface", "--s", "2", "--points", "0"], "--points must be an integer >= 1"),
])
def test_cli_counts_are_refused(argv, match, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert cli.main(argv) == 2
    assert match in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_tiny_positive_coefficients_are_accepted_and_printed_in_full():
    """percolation(600, gamma_c=1e-100) is valid; a bad value is printed in full, not as 0.000000."""
    Mixture.percolation(600, gamma_c=1e-100)
    with pytest.raises(ValueError, match=r"got -1e-300"):
        Mixture.percolation(600, gamma_c=-1e-300)
