"""Parameter maps: drumseg.sweep / drumseg.save and the ``drumseg map`` verb.

The map is checked against the public :func:`drumseg.solve` point by point (same C++
point solver, so agreement is to rounding), for thread-count, chunk-size and backend
independence (bitwise), for its xarray layout, its files, failed points and input
validation.
"""

from __future__ import annotations

import argparse
import importlib
import math
import pickle
import tracemalloc

import numpy as np
import pytest
import xarray as xr

import drumseg
from drumseg import Drum, Mixture, solve

from drumseg import grid as grid_module, registry, save, sweep, sweeps
from drumseg.cli import common as cli_common, main as cli_main

ALL = ("u0", "index", "lacey", "phi_core", "phi_wall", "asymmetry", "loading_residual", "nfev")
METRICS = ("u0", "index", "lacey", "phi_core", "phi_wall", "asymmetry")
NO_X = np.array([], dtype=np.float64)


def mixture_of(scene, v):
    """The drumseg.Mixture of a map point, built with the public constructors."""
    a = v.get("a", 1.0)
    if scene == "identical":
        m = Mixture.identical()
    elif scene == "surface":
        m = Mixture.surface(v["s"], v.get("gamma_a", 1.0), v.get("gamma_c", 1.0))
    elif scene == "size":
        m = Mixture.size(v["theta"], v.get("gamma_a", 1.0), v.get("gamma_c", 1.0))
    elif scene == "percolation":
        m = Mixture.percolation(v["p"], v.get("gamma_a", 1.0), v.get("gamma_c", 1.0))
    else:
        g = {k: v.get(k, 1.0) for k in ("g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b")}
        return Mixture(((g["g_aa"], g["g_ab"]), (g["g_ba"], g["g_bb"])), (g["c_a"], g["c_b"]),
                       p=v.get("p", 0.0), a=a)
    return Mixture(m.gamma_a, m.gamma_c, p=m.p, a=a) if a != 1.0 else m


def point(ds, flat):
    """Parameter values (swept and scalar) and the dataset index of flat index `flat`."""
    idx = np.unravel_index(flat, ds.status.shape)
    v = {d: float(ds[d].values[i]) for d, i in zip(ds.status.dims, idx)}
    for k in [p.name for p in registry.SCENES[ds.attrs["scene"]].all_params]:
        if k not in v:
            v[k] = float(ds.attrs[k])
    return v, idx


def close(a, b, rel):
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= rel * abs(b) + 1e-300


# grids: every scene, fill != 1/2 included, a != 1 and gamma != 1 where the scene has them
GRIDS = {
    "identical": dict(Phi=[0.2, 0.6], fill=[0.3, 0.5, 0.8], a=1.5),
    "surface": dict(s=np.geomspace(0.5, 50.0, 4), Phi=[0.15, 0.5, 0.85], fill=[0.3, 0.5, 0.7], gamma_c=2.0),
    "size": dict(theta=[-0.3, 0.05, 0.3], Phi=[0.25, 0.5], fill=[0.35, 0.5, 0.65], gamma_a=1.3),
    "percolation": dict(p=[-2.0, 1.0, 5.0], Phi=[0.3, 0.7], fill=[0.3, 0.5], a=2.0, gamma_c=0.8),
    "general": dict(g_ab=[0.6, 1.8], c_a=[0.7, 3.0], Phi=[0.4], fill=[0.4, 0.5], g_aa=1.2, g_ba=0.9, p=0.5),
}


@pytest.mark.parametrize("scene", list(GRIDS))
def test_map_equals_public_solve(scene):
    """Every output at sampled points equals drumseg.solve(x=[]) to ~1e-12 (same code path)."""
    ds = sweep(scene, outputs=ALL, progress=False, **GRIDS[scene])
    rng = np.random.default_rng(1)
    n = ds.status.size
    flats = rng.choice(n, size=min(n, 10), replace=False)
    fills = set()
    for flat in flats:
        v, idx = point(ds, int(flat))
        fills.add(v["fill"])
        sol = solve(mixture_of(scene, v), v["Phi"], drum=Drum(v["fill"]), x=NO_X)
        assert int(ds.status.values[idx]) == sol.status, v
        for o in METRICS:
            assert close(float(ds[o].values[idx]), getattr(sol, o), 1e-12), (o, v)
        assert abs(float(ds.loading_residual.values[idx]) - sol.loading_residual) <= 1e-15, v
        assert int(ds.nfev.values[idx]) == sol.nfev, v
    assert any(f != 0.5 for f in fills)  # the shooting path is covered


@pytest.mark.parametrize("scene", ["surface", "size", "percolation"])
def test_default_outputs_agree_with_solve(scene):
    """With only index, phi_core, phi_wall the core skips the asymmetry grid and the erosion
    half; in asymmetric scenes the step sequence then differs, and percolation at half fill
    goes through the variance table (variance_table.hpp), so agreement is to the requested
    accuracy (not to rounding)."""
    ds = sweep(scene, progress=False, **GRIDS[scene])
    assert list(ds.data_vars) == ["index", "phi_core", "phi_wall", "status"]
    for flat in range(0, ds.status.size, 5):
        v, idx = point(ds, flat)
        sol = solve(mixture_of(scene, v), v["Phi"], drum=Drum(v["fill"]), x=NO_X)
        rel = 1e-12 if scene == "surface" else 1e-7
        for o in ("index", "phi_core", "phi_wall"):
            assert close(float(ds[o].values[idx]), getattr(sol, o), rel), (o, v)


@pytest.mark.parametrize("scene, kw", [
    ("size", dict(theta=np.linspace(-0.4, 0.4, 5), Phi=[0.2, 0.5, 0.8], fill=[0.3, 0.5], outputs=ALL)),
    # the variance table's path: a point's work must not depend on its neighbours in a chunk
    ("percolation", dict(p=[0.5, 3.0, 40.0], Phi=np.linspace(0.01, 0.99, 23), outputs=("index", "phi_wall", "nfev"))),
])
def test_threads_and_chunks_bitwise_identical(scene, kw):
    kw = dict(kw, progress=False)
    one = sweep(scene, workers=1, **kw)
    two = sweep(scene, workers=2, **kw)
    small = sweep(scene, workers=2, chunk_size=7, **kw)
    # >= 16 chunks on 2 workers: chunks side by side, one C++ thread each (sweep._run_threads)
    tiny = sweep(scene, workers=2, chunk_size=1, **kw)
    assert one.status.size >= 16
    for other in (two, small, tiny):
        assert other.identical(one)
        for name in one.data_vars:
            a, b = one[name].values, other[name].values
            assert a.dtype == b.dtype
            assert a.tobytes() == b.tobytes(), name  # bitwise, NaN patterns included


def test_dims_coords_attrs():
    s = np.geomspace(1.0, 100.0, 4)
    Phi = np.linspace(0.1, 0.9, 3)
    ds = sweep("surface", Phi=Phi, gamma_a=2.0, s=s, fill=[0.5], outputs=("index", "nfev"), rtol=1e-7,
               progress=False)
    assert ds.index.dims == ("Phi", "s", "fill")  # keyword order, scalars not swept
    assert ds.index.shape == (3, 4, 1)
    np.testing.assert_array_equal(ds.Phi.values, Phi)
    np.testing.assert_array_equal(ds.s.values, s)
    assert ds.index.dtype == np.float64 and ds.nfev.dtype == np.int64 and ds.status.dtype == np.int32
    assert set(ds.data_vars) == {"index", "nfev", "status"}
    assert ds.Phi.attrs["long_name"] == registry.SCENES["surface"].param("Phi").long_name
    assert ds.fill.attrs["long_name"] == registry.SCENES["surface"].param("fill").long_name
    assert "capture ratio" in ds.s.attrs["long_name"]
    a = ds.attrs
    assert a["scene"] == "surface" and a["rtol"] == 1e-7 and a["method"] == "auto"
    assert a["drumseg_version"] == drumseg.__version__
    assert a["gamma_a"] == 2.0 and a["gamma_c"] == 1.0 and a["a"] == 1.0
    assert "Phi" not in a and "s" not in a and "fill" not in a
    assert a["description"]
    assert np.all(ds.status.values == 0)
    # a scalar-only call is a 0-d map
    one = sweep("surface", s=3.0, progress=False)
    assert one.index.dims == () and one.attrs["s"] == 3.0 and one.attrs["Phi"] == 0.5


def test_failing_point_is_marked_not_fatal():
    # rkf45 with a step limit of 400 cannot follow the stiff s = 1e6 profile (decay rate s - 1):
    # those points fail ("ODE step limit nmax reached"); s = 1 (no segregation) needs few steps
    # (~60 at rtol 1e-8 since the bed integrals' per-step floor is 1e-4 atol).
    # Half fill, so that no shooting is involved (u0 = Phi exactly).
    # (Phi <= 1/2: above it the labels are exchanged and the stiff layer is the other species')
    kw = dict(Phi=[0.3, 0.4, 0.5], method="rkf45", outputs=("index", "phi_core", "nfev"), progress=False)
    ds = sweep("surface", s=[1.0, 1e6], nmax=400, **kw)
    st = ds.status.values
    assert np.all(st[0] == 0)
    assert np.all(st[1] < 0)
    for code in np.unique(st[1]):
        assert drumseg._core.status_message(int(code)) != "unknown status"
    assert np.all(np.isnan(ds.index.values[1])) and np.all(np.isnan(ds.phi_core.values[1]))
    assert np.all(np.isfinite(ds.index.values[0]))
    assert np.all(ds.nfev.values[1] > 0)  # the work done is still reported
    ok = sweep("surface", s=[1.0], **kw)
    np.testing.assert_array_equal(ds.index.values[:1], ok.index.values)


@pytest.mark.parametrize("ext", [".zarr", ".nc"])
def test_save_round_trip(tmp_path, ext):
    ds = sweep("surface", s=[1.0, 1e6], Phi=[0.3, 0.5], fill=0.5, method="rkf45", nmax=50,
               outputs=("index", "phi_wall", "nfev"), progress=False)
    assert np.isnan(ds.index.values).any()  # NaN must round-trip too
    path = tmp_path / f"map{ext}"
    assert save(ds, path) == str(path)
    opened = xr.open_zarr(path) if ext == ".zarr" else xr.open_dataset(path)
    with opened as back:
        back = back.load()
    assert back.identical(ds)
    for name in ds.variables:
        assert back[name].dtype == ds[name].dtype, name
    save(ds, path)  # overwrites


def test_save_rejects_other_extensions(tmp_path):
    ds = sweep("identical", progress=False)
    with pytest.raises(ValueError, match=r"\.zarr.*\.nc"):
        save(ds, tmp_path / "map.h5")
    with pytest.raises(ValueError, match="xarray.Dataset"):
        save({"index": 1}, tmp_path / "map.nc")


def test_grid_and_chunk_function_pickle():
    """What dask ships to workers: the Grid (small) and the module-level solve_chunk."""
    grid = grid_module.make_grid("size", {"theta": np.array([0.1, 0.2]), "fill": 0.3}, ("index",), 1e-8, "auto",
                         200000, 1e-14)
    g2, f2 = pickle.loads(pickle.dumps((grid, sweeps.solve_chunk)))
    assert f2 is sweeps.solve_chunk
    r = f2(g2, 0, 2)
    np.testing.assert_array_equal(r["index"], sweeps.solve_chunk(grid, 0, 2)["index"])


def test_dask_backend_identical_to_threads():
    distributed = pytest.importorskip("distributed")
    kw = dict(theta=[-0.3, 0.2], Phi=[0.3, 0.6], fill=[0.3, 0.5], outputs=ALL, progress=False)
    ref = sweep("size", **kw)
    with pytest.raises(ValueError, match="client"):  # no cluster running
        sweep("size", backend="dask", **kw)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            by_client = sweep("size", backend="dask", client=client, chunk_size=3, **kw)
            current = sweep("size", backend="dask", **kw)  # the current (default) client
        by_address = sweep("size", backend="dask", address=cluster.scheduler_address, chunk_size=5, **kw)
    for ds in (by_client, current, by_address):
        assert ds.identical(ref)


# ------------------------------------------------------------------ validation
BAD = [
    (("sand",), {"s": 2.0}, r"unknown scene 'sand'.*surface"),
    (("surface",), {"s": 2.0, "theta": 0.1}, r"unknown parameter 'theta' for scene 'surface'.*'s'"),
    (("surface",), {}, r"needs the parameter 's'"),
    (("surface",), {"s": [1.0, np.nan]}, r"s must be a finite number > 0.*got nan"),
    (("surface",), {"s": np.inf}, r"s must be a finite number > 0.*got inf"),
    (("surface",), {"s": 2.0, "Phi": 1.0}, r"Phi must be in \(0, 1\)"),
    (("surface",), {"s": 2.0, "Phi": [0.5, 0.0]}, r"Phi must be in \(0, 1\)"),
    (("surface",), {"s": 2.0, "fill": 1.2}, r"fill must be in \(0, 1\)"),
    (("surface",), {"s": -1.0}, r"s must be a finite number > 0.*got -1.0"),
    (("surface",), {"s": 2.0, "gamma_c": 0.0}, r"gamma_c must be a finite number > 0"),
    (("general",), {"c_b": [1.0, -2.0]}, r"c_b must be a finite number > 0.*got -2.0"),
    (("percolation",), {"p": 1.0, "a": 0.0}, r"a must be a finite number > 0"),
    (("size",), {"theta": [0.0, 1.0]}, r"theta must be in \(-1, 1\)"),
    (("surface",), {"s": np.ones((2, 2))}, r"s must be a number or a 1-D array, got shape \(2, 2\)"),
    (("surface",), {"s": []}, r"s is an empty array"),
    (("surface",), {"s": "big"}, r"s must be a finite number > 0.*'big'"),
    (("surface",), {"s": 1e200, "gamma_c": 1e200}, r"coefficient c_a .* finite and > 0 in float64, got inf at s = 1e\+200"),
    (("surface",), {"s": 2.0, "outputs": ("index", "mixing")}, r"unknown output 'mixing'"),
    (("surface",), {"s": 2.0, "outputs": ()}, r"outputs must name"),
    (("surface",), {"s": 2.0, "rtol": 0.0}, r"rtol must be in \(0, 1\)"),
    (("surface",), {"s": 2.0, "rtol": 2.0}, r"rtol must be in \(0, 1\)"),
    (("surface",), {"s": 2.0, "method": "euler"}, r"method must be one of"),
    (("size",), {"theta": 0.1, "method": "closed-form"}, r"closed-form"),
    (("surface",), {"s": 2.0, "backend": "mpi"}, r"unknown backend 'mpi'.*threads"),
    (("surface",), {"s": 2.0, "workers": 0}, r"workers must be an integer >= 1"),
    (("surface",), {"s": 2.0, "chunk_size": 0}, r"chunk_size must be an integer >= 1"),
    (("surface",), {"s": 2.0, "address": "tcp://x:1"}, r"only apply to backend='dask'"),
]


@pytest.mark.parametrize("args,kw,match", BAD, ids=[m for _, _, m in BAD])
def test_validation_names_the_parameter(args, kw, match):
    with pytest.raises(ValueError, match=match):
        sweep(*args, progress=False, **kw)


@pytest.mark.parametrize("name", ["g", "theta_r", "mu", "lam"])
def test_flow_parameters_refused_with_reason(name):
    with pytest.raises(ValueError, match=rf"flow parameters \({name}\) do not affect the segregation outputs"):
        sweep("surface", s=2.0, progress=False, **{name: 1.0})


def test_progress_bar_quiet_for_short_maps(capsys):
    sweep("surface", s=[2.0, 3.0], progress=True)  # tqdm delay=1 s: nothing for a quick map
    sweep("surface", s=[2.0, 3.0], progress=False)
    out, err = capsys.readouterr()
    assert out == "" and err == ""


def test_memory_stays_bounded():
    """Beyond its outputs a map holds one chunk of columns at a time (here 2^12 points)."""
    kw = dict(Phi=np.linspace(0.01, 0.99, 100), a=np.linspace(1.0, 2.0, 200), progress=False)
    tracemalloc.start()
    try:
        ds = sweep("identical", chunk_size=1 << 12, **kw)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    outputs = sum(v.nbytes for v in ds.data_vars.values())
    assert peak < outputs + (1 << 12) * 400 + 200_000, (peak, outputs)


# ------------------------------------------------------------------ the CLI
def cli(argv):
    return cli_main(argv)


def test_parse_values():
    np.testing.assert_array_equal(cli_common.parse_values("0.1:0.9:5"), np.linspace(0.1, 0.9, 5))
    np.testing.assert_array_equal(cli_common.parse_values("1:100:7:log"), np.geomspace(1, 100, 7))
    np.testing.assert_array_equal(cli_common.parse_values("1,2.5,4"), [1.0, 2.5, 4.0])
    assert cli_common.parse_values("0.3") == 0.3
    for bad, match in (("1:2", "LO:HI:N"), ("1:2:x", "N must be an integer"), ("0:1:5:log", "LO > 0"),
                       ("1:2:0", ">= 1"), ("abc", "expected a number"), ("1:2:3:lin", "'log'")):
        with pytest.raises(ValueError, match=match):
            cli_common.parse_values(bad, "s")


def test_cli_map_2d_with_plot(tmp_path, capsys):
    out, png = tmp_path / "m.nc", tmp_path / "m.png"
    rc = cli(["map", "surface", "--Phi", "0.1:0.9:4", "--s", "1:100:5:log", "--gamma-c", "2",
              "--outputs", "index,phi_core", "--rtol", "1e-9", "--workers", "2", "--no-progress",
              "--out", str(out), "--plot", str(png)])
    assert rc == 0
    printed = capsys.readouterr().out.split()
    assert printed == [str(out), str(png)]
    assert png.stat().st_size > 10_000
    with xr.open_dataset(out) as back:
        back = back.load()
    ref = sweep("surface", Phi=np.linspace(0.1, 0.9, 4), s=np.geomspace(1, 100, 5), gamma_c=2.0,
                outputs=("index", "phi_core"), rtol=1e-9, progress=False)
    assert back.index.dims == ("Phi", "s")  # command-line order
    assert back.identical(ref)


def test_cli_map_1d_zarr_negative_range(tmp_path, capsys):
    out = tmp_path / "m.zarr"
    rc = cli(["map", "size", "--theta=-0.2:0.2:3", "--fill", "0.4", "--no-progress", "--out", str(out)])
    assert rc == 0
    assert capsys.readouterr().out.split() == [str(out)]
    back = xr.open_zarr(out).load()
    np.testing.assert_allclose(back.theta.values, [-0.2, 0.0, 0.2])
    assert back.attrs["fill"] == 0.4 and back.index.dims == ("theta",)


@pytest.mark.parametrize("argv,match", [
    (["map", "size", "--theta", "2", "--out", "X.nc"], "theta must be in"),
    (["map", "size", "--theta", "0.1", "--mu", "0.3", "--out", "X.nc"], "flow parameters"),
    (["map", "surface", "--s", "3", "--out", "X.csv"], r"--out: path must end in \.zarr .* or \.nc"),
    (["map", "surface", "--s", "1:2:3", "--out", "X.nc", "--plot", "P.png"], "needs a 2-D map"),
    (["map", "surface", "--s", "1:2", "--out", "X.nc"], "LO:HI:N"),
    (["map", "surface", "--s", "2", "--outputs", "index,foo", "--out", "X.nc"], "unknown output 'foo'"),
])
def test_cli_errors_exit_2(tmp_path, capsys, monkeypatch, argv, match):
    monkeypatch.chdir(tmp_path)
    assert cli(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("drumseg map: error:") and __import__("re").search(match, err), err
    assert not any(tmp_path.iterdir())  # nothing written
