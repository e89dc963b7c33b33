"""``drumseg evolve``: the JSON holds what evolve computed; bad input is one line and exit status 2."""

import json

import pytest

import drumseg
from drumseg.cli import main


def test_json_out_and_plot(tmp_path, capsys):
    js, nc, png = tmp_path / "run.json", tmp_path / "run.nc", tmp_path / "run.png"
    rc = main(["evolve", "percolation", "--p", "3", "--Phi", "0.4", "--fill", "0.3", "--revolutions", "3",
               "--json", str(js), "--out", str(nc), "--plot", str(png)])
    assert rc == 0
    out = json.loads(js.read_text())
    assert {"scene", "revolution", "index", "t50", "t63", "t90"} <= set(out)
    ds = drumseg.evolve(drumseg.Mixture.percolation(p=3), 0.4, drumseg.Drum(0.3), 3.0)
    assert out["scene"] == "percolation" and out["t63"] == float(ds.t63)
    assert out["index"] == [float(v) for v in ds["index"].values]
    xr = pytest.importorskip("xarray")
    with xr.open_dataset(nc) as back:
        assert float(back.t63) == float(ds.t63)
    assert png.stat().st_size > 1000


@pytest.mark.parametrize("argv", [["evolve", "surface", "--s", "10", "--revolutions", "-2"],
                                  ["evolve", "surface", "--revolutions", "2"],
                                  ["evolve", "surface", "--s", "10", "--cells", "1"]])
def test_bad_input_one_line_exit_2(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("drumseg evolve: error:")


def _measured_profile(path, k):
    """A measured index series that is percolation p = 3's predicted rise at half fill slowed k times (plus
    AR-free noise of 0.005), 301 snapshots over 15 revolutions: the truth time_scale must find."""
    import numpy as np
    import xarray as xr

    ds = drumseg.evolve(drumseg.Mixture.percolation(p=3), 0.5, drumseg.Drum(0.5), 15.0, n_out=3001)
    m = ds["index"].values
    rev = np.arange(301) / 20.0
    z = np.interp(rev / k, ds["revolution"].values, (m - m[0]) / (m[-1] - m[0]))
    y = 0.1 + (m[-1] - 0.1) * z + np.random.default_rng(3).normal(0, 0.005, rev.size)
    xr.Dataset({"index_series": ("snapshot", y)}, coords={"revolution": ("snapshot", rev)}).to_netcdf(path)


def test_against_gives_the_measured_times_and_the_fitted_slowing(tmp_path, capsys):
    pytest.importorskip("netCDF4")
    prof, js = tmp_path / "measured.nc", tmp_path / "run.json"
    _measured_profile(prof, k=3.0)
    rc = main(["evolve", "percolation", "--p", "3", "--Phi", "0.5", "--fill", "0.5", "--revolutions", "15",
               "--against", str(prof), "--json", str(js)])
    assert rc == 0
    out = json.loads(js.read_text())
    ts = out["measured"]["time_scale"]
    assert abs(ts["k"] - 3.0) < 3 * ts["k_err"] and ts["k_err"] < 0.1
    assert out["measured"]["t63"] == pytest.approx(3.0 * out["t63"], rel=0.05)  # the slowed rise's own t63
    assert "slowed k = " in capsys.readouterr().out


def test_from_fit_takes_the_fitted_parameters_and_refuses_a_clash(tmp_path, capsys):
    fit = tmp_path / "fit.json"
    fit.write_text(json.dumps({"scene": "percolation", "success": True, "values": {"p": 3.0},
                               "fixed": {"Phi": 0.4, "fill": 0.3}}))
    js = tmp_path / "run.json"
    assert main(["evolve", "percolation", "--from-fit", str(fit), "--revolutions", "3", "--json", str(js)]) == 0
    out = json.loads(js.read_text())
    ds = drumseg.evolve(drumseg.Mixture.percolation(p=3), 0.4, drumseg.Drum(0.3), 3.0)
    assert out["Phi"] == 0.4 and out["fill"] == 0.3 and out["t63"] == float(ds.t63)
    assert main(["evolve", "percolation", "--from-fit", str(fit), "--p", "4"]) == 2
    assert "--p is given and also in --from-fit" in capsys.readouterr().err
    assert main(["evolve", "surface", "--from-fit", str(fit)]) == 2
