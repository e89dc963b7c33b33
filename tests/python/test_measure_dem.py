"""The real DEM run end to end, on the 6-snapshot extract in tests/data (see tests/data/README.md):
drumseg.measure against the independent analysis printed in the run's README (numbers copied
below), and the `drumseg measure` verb on the same file."""

from pathlib import Path

import numpy as np
import pytest

from drumseg.measurement import measure, read_lammps

EXTRACT = Path(__file__).resolve().parents[1] / "data" / "dem_drum_6snap.dump.gz"

# The README's table (shared/data/dem/README.md): small-grain AREA fraction of the bed by r/R,
# mean over snapshots 140..300 with standard errors from 8 one-revolution blocks; bins R/12 wide.
README_R = np.array([0.375, 0.458, 0.542, 0.625, 0.708, 0.792, 0.875, 0.958])
README_PHI = np.array([0.975, 0.942, 0.874, 0.769, 0.633, 0.457, 0.259, 0.129])
README_ERR = np.array([0.006, 0.007, 0.009, 0.010, 0.012, 0.005, 0.006, 0.006])


@pytest.fixture(scope="module")
def extract():
    return read_lammps(EXTRACT)


@pytest.fixture(scope="module")
def area(extract):
    return measure(extract, 40.0, centre=(0, 0), rotation="ccw", fraction="area", blocks=6)


def test_profile_agrees_with_the_independent_analysis(area):
    np.testing.assert_allclose(area.r.values / 40.0, README_R, atol=6e-4)
    z = (area.phi_alpha.values - README_PHI) / np.hypot(area.phi_alpha_err.values, README_ERR)
    assert np.all(np.abs(z) < 3), z
    assert np.mean(np.abs(z) < 1.5) >= 0.75, z
    assert area.attrs["dropped_bins"].count("[") == 5  # r < R/3 holds no bed grain (a thick flowing layer)


def test_geometry_agrees_with_the_independent_analysis(area):
    a = area.attrs
    assert a["surface_angle"] == pytest.approx(22.2, abs=1.5)  # README: 22.2 +- 1.1 between snapshots
    assert a["fill"] == pytest.approx(0.496, abs=0.01)
    assert a["L"] == pytest.approx(40.0, abs=0.1)
    assert 12.0 <= a["layer_depth"] <= 16.0  # README: 13-14 d_s at mid-chord
    assert a["omega"] == pytest.approx(0.0158107, rel=0.05)  # from the grains near the wall (slip ~ 1 %)


def test_Phi_by_area_and_by_number(extract, area):
    assert float(area.Phi) == pytest.approx(0.500, abs=1e-3)
    number = measure(extract, 40.0, rotation="ccw", fraction="number", blocks=6)
    assert float(number.Phi) == pytest.approx(1276 / 1595, abs=1e-12)
    # by number the small grains dominate every bin even more
    assert np.all(number.phi_alpha.values >= area.phi_alpha.values)
    assert float(area.index) > 0.5 and np.isfinite(float(area.index_err))


def test_cli_on_the_extract(tmp_path, capsys):
    xr = pytest.importorskip("xarray")
    pytest.importorskip("netCDF4")
    from drumseg.cli import main

    out, png = tmp_path / "p.nc", tmp_path / "p.png"
    code = main(["measure", str(EXTRACT), "--drum-radius", "40", "--rotation", "ccw", "--fraction", "area",
                 "--blocks", "6", "--out", str(out), "--plot", str(png), "--no-progress"])
    assert code == 0
    printed = capsys.readouterr().out
    assert "phi_alpha" in printed and "fill" in printed
    ds = xr.open_dataset(out)
    z = (ds.phi_alpha.values - README_PHI) / np.hypot(ds.phi_alpha_err.values, README_ERR)
    assert np.all(np.abs(z) < 3)
    ds.close()
    assert png.stat().st_size > 1000


def test_cli_bad_input_is_one_line(tmp_path, capsys):
    from drumseg.cli import main

    code = main(["measure", str(EXTRACT), "--drum-radius", "20", "--rotation", "ccw", "--out",
                 str(tmp_path / "p.nc"), "--no-progress"])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("drumseg measure: error:") and "outside the drum" in err[0]
