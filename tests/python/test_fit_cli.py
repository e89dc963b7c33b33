"""drumseg fit: a profile file in, the fit printed, JSON with API.md's keys, a figure; exit codes."""

import json

import numpy as np
import pytest

from drumseg.cli import main
from drumseg.fitting.synthetic import synthetic_profile


@pytest.fixture
def profile(tmp_path):
    ds = synthetic_profile("percolation", {"p": 4.0}, bins=8, sigma=0.005, rng=np.random.default_rng(1))
    path = tmp_path / "profile.nc"
    ds.to_netcdf(path)
    return path


def test_fit_writes_json_and_plot(profile, tmp_path, capsys):
    out, png = tmp_path / "fit.json", tmp_path / "fit.png"
    rc = main(["fit", str(profile), "--scene", "percolation", "--free", "p,Phi", "--json", str(out),
               "--plot", str(png)])
    assert rc == 0
    d = json.loads(out.read_text())
    assert {"scene", "values", "errors", "chi2", "ndf", "pvalue", "success", "message"} <= set(d)
    assert d["scene"] == "percolation" and set(d["values"]) == {"p", "Phi"}
    assert abs(d["values"]["p"] - 4.0) < 4 * d["errors"]["p"]
    assert d["ndf"] == 6 and d["success"] is True
    assert png.stat().st_size > 10000
    assert "p =" in capsys.readouterr().out


def test_fixed_and_start_options(profile, tmp_path):
    out = tmp_path / "fit.json"
    assert main(["fit", str(profile), "--scene", "percolation", "--fixed", "Phi=0.5", "--start", "p=2",
                 "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["fixed"]["Phi"] == 0.5 and list(d["values"]) == ["p"]


@pytest.mark.parametrize("argv, msg", [
    (["--scene", "surface", "--free", "p"], "free parameter 'p' is not a parameter of scene 'surface'"),
    (["--scene", "surface", "--fixed", "s"], "--fixed takes NAME=VALUE"),
    (["--scene", "surface", "--start", "s=x"], "--start: s must be a number"),
])
def test_bad_options_exit_2_with_one_line(profile, capsys, argv, msg):
    assert main(["fit", str(profile)] + argv) == 2
    err = capsys.readouterr().err
    assert msg in err and err.count("\n") == 1


def test_missing_file_exits_2(tmp_path, capsys):
    assert main(["fit", str(tmp_path / "none.nc"), "--scene", "surface"]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_failed_fit_exits_1(tmp_path, capsys):
    # size scene with gamma_c = 0.02: the model fails near the wall at every start (status 3)
    ds = synthetic_profile("surface", {"s": 2.0}, bins=4, x_range=(0.5, 0.99), sigma=0.01)
    path = tmp_path / "p.nc"
    ds.to_netcdf(path)
    assert main(["fit", str(path), "--scene", "size", "--fixed", "gamma_c=0.02"]) == 1
    assert "fails at every start point" in capsys.readouterr().out
