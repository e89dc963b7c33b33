"""evolve for the thick-layer scene (the core's thick_evolve, THICK_LAYER.md 3): the Dataset, its
steady state against thick_solve called here, conservation, the refusals by name, the CLI."""

import json

import numpy as np
import pytest

import drumseg
from drumseg import _core
from drumseg.cli import main

MIX = drumseg.Mixture.thick(eps=0.3, Lambda=1.0, Pe=5.0)


@pytest.fixture(scope="module")
def run():
    return drumseg.evolve(MIX, 0.5, drumseg.Drum(0.3), 12.0, n_out=61)


def test_dataset_and_steady_state(run):
    ds = run
    assert ds.attrs["success"] == 1 and ds.attrs["scene"] == "thick"
    assert ds["phi_alpha"].dims == ("revolution", "x") and ds["index_drum"].dims == ("revolution",)
    # the steady state found directly, at the same (default) grid and Phi
    s = _core.thick_solve(0.3, 1.0, 5.0, 0.5, 0.3)
    assert float(ds.index_steady) == s["index"]
    np.testing.assert_allclose(ds["phi_steady"].values, s["phi_alpha"], rtol=0, atol=0)
    # the transient settles on it (THICK_LAYER.md 6), from a uniform start
    assert float(ds["index"][0]) <= 1e-12
    np.testing.assert_allclose(ds["phi_alpha"].values[-1], s["phi_alpha"], atol=1e-6)
    assert abs(float(ds["index"][-1]) - s["index"]) <= 1e-6
    assert abs(float(ds["index_drum"][-1]) - s["index_drum"]) <= 1e-6
    # rise times read against the steady index, in order
    assert 0 < float(ds.t50) < float(ds.t63) < float(ds.t90) < 12
    assert ds.attrs["inventory_error"] <= 1e-13


def test_phi0_refused_by_name():
    n = _core.thick_default_grid()[0] // 2
    for bad in (np.full(n - 1, 0.5), np.full(n, 0.7), np.r_[np.full(n - 1, 0.5), 1.5], "abc"):
        with pytest.raises(ValueError, match="phi0"):
            drumseg.evolve(MIX, 0.5, drumseg.Drum(0.5), 1.0, phi0=bad)


@pytest.mark.parametrize("kw,name", [({"revolutions": 0.0}, "revolutions"), ({"n_out": 1}, "n_out"),
                                     ({"rtol": 0.5}, "rtol"), ({"Phi": 1.2}, "Phi")])
def test_bad_input_refused_by_name(kw, name):
    args = dict(mixture=MIX, Phi=0.5, drum=drumseg.Drum(0.5), revolutions=1.0)
    args.update(kw)
    with pytest.raises(ValueError, match=name):
        drumseg.evolve(**args)


def test_core_refuses_by_name():
    with pytest.raises(ValueError, match="dt_max"):
        _core.thick_evolve(0.3, 1.0, 5.0, 0.5, 0.5, 1.0, dt_max=-1.0)
    with pytest.raises(ValueError, match="eps"):
        _core.thick_evolve(0.95, 1.0, 5.0, 0.5, 0.5, 1.0)


def test_cli_json(tmp_path, run):
    js = tmp_path / "run.json"
    rc = main(["evolve", "thick", "--eps", "0.3", "--Lambda", "1", "--Pe", "5", "--Phi", "0.5", "--fill", "0.3",
               "--revolutions", "12", "--n-out", "61", "--json", str(js)])
    assert rc == 0
    out = json.loads(js.read_text())
    ds = run  # the same call through the API
    assert out["scene"] == "thick" and out["index"] == [float(v) for v in ds["index"].values]
    assert out["index_drum"] == [float(v) for v in ds["index_drum"].values]
    assert out["t63"] == float(ds.t63) and out["index_steady"] == float(ds.index_steady)
