"""The explorer's Time tab: drumseg.evolve of the point, the index against revolutions, the drum in time.

Compared with independent values: ``drumseg.evolve`` called here for the same point (the series,
the rise times, the bed at a revolution), the uniform start (Phi on every circle), ``drumseg.solve``'s
steady bed averaged over evolve's cells (the last picture), synthetic data of known truth (the
picture's interpolation between labels). A run of an earlier point is never shown; a refused scene
shows evolve's message. The real page in chromium: test_explore_browser.py::test_time_tab_in_the_browser
(on that module's page, not a second server and browser).
"""

from __future__ import annotations

import html
import math
import threading

import numpy as np
import pytest

import drumseg
from drumseg.explorer import state, timejob
from drumseg.explorer.session import Session

THIN = tuple(s for s in state.scenes() if s != "thick")


def _evolve(point, revolutions=10.0):
    """drumseg.evolve of ``point`` called here (not through the explorer), n_out as documented:
    20 output times per revolution plus the start."""
    mixture = drumseg.Mixture.from_scene(point.scene, **point.params)
    return drumseg.evolve(mixture, point.Phi, drum=drumseg.Drum(point.fill), revolutions=revolutions,
                          n_out=int(round(20 * revolutions)) + 1)


def _run(session):
    job = session.start_time()
    job.join(60)
    assert job.finished and job.error == "", job.error
    return job


def _explorer(scene):
    """An in-process page with the Time tab open and its first run drawn."""
    from drumseg.explorer.app import Explorer

    e = Explorer(scene)
    e.tabs.active = 1
    assert e.time_shown
    _settle(e)
    return e


def _settle(e):
    """Wait for the current run and draw it, as the page's poll would."""
    job = e.session.current_time()
    if job is not None:
        job.join(60)
    e.poll_time()


@pytest.mark.parametrize("scene", THIN)
def test_series_is_that_of_evolve_for_the_same_point(scene):
    s = Session(scene)
    s.move(fill=0.4, Phi=0.3)
    ds = _run(s).result
    ref = _evolve(s.point)
    np.testing.assert_array_equal(ds["revolution"].values, ref["revolution"].values)
    np.testing.assert_array_equal(ds["index"].values, ref["index"].values)
    for k in ("t50", "t63", "t90", "index_steady"):
        a, b = float(ds[k]), float(ref[k])
        assert (math.isnan(a) and math.isnan(b)) or a == b, k
    m = timejob.marks(ds)
    assert m["t"] == [float(ref[k]) for k in ("t50", "t63", "t90") if math.isfinite(float(ref[k]))]
    if scene == "identical":           # no rise: nothing marked, and the page says why
        assert m["t"] == [] and "t50, t63, t90 not reached" in timejob.status_text(s.current_time())


def test_the_page_draws_the_series_the_rise_times_and_the_slider():
    e = _explorer("percolation")
    e.sliders["fill"].value = 0.3            # a move with the tab open runs the new point
    _settle(e)
    ref = _evolve(state.Point("percolation", dict(e.point.params), 0.5, 0.3))
    np.testing.assert_array_equal(e.time_view.line.data["index"], ref["index"].values)
    np.testing.assert_array_equal(e.time_view.line.data["revolution"], ref["revolution"].values)
    assert e.time_view.rise.data["t"] == [float(ref[k]) for k in ("t50", "t63", "t90")]
    assert e.time_view.steady.data["y"] == [float(ref["index_steady"])] * 2
    assert f"t63 = {float(ref.t63):.4g}" in e.time_text.object and "success" in e.time_text.object
    assert e.time_slider.end == 10.0 and e.time_slider.value == pytest.approx(timejob.DEFAULT_AT, abs=1e-12)
    e.time_slider.value = 0.2                # the picture at 0.2 revolution
    row = int(np.argmin(np.abs(ref["revolution"].values - 0.2)))
    assert e.time_frame_text.object == (f"<div id='time-frame'>revolution {float(ref.revolution[row])!r}: "
                                        f"index {float(ref['index'][row])!r}</div>")
    assert e.time_view.at.data == {"revolution": [float(ref.revolution[row])], "index": [float(ref["index"][row])]}
    assert e.session.time_at == 0.2
    e.time_revolutions.value = 3             # a shorter run: the slider's range follows
    _settle(e)
    assert e.time_slider.end == 3.0 and len(e.time_view.line.data["index"]) == 61


def _cell_means_of_solve(point, edges, cells):
    """solve's steady phi_alpha averaged over x dx on each of evolve's cells ``cells`` (16-point
    Gauss-Legendre): what the transient's cell means settle on (docs/evolve.md, Numerics)."""
    t, w = np.polynomial.legendre.leggauss(16)
    a, b = edges[cells][:, None], edges[cells + 1][:, None]
    x = 0.5 * (b - a) * t + 0.5 * (b + a)
    phi = drumseg.solve(point.mixture(), point.Phi, drum=drumseg.Drum(point.fill), x=x.ravel()).phi_alpha
    return np.sum(w * x * phi.reshape(x.shape), axis=1) / np.sum(w * x, axis=1)


@pytest.mark.parametrize("fill, revolutions, tol", [(0.5, 10.0, 2e-6), (0.7, 40.0, 5e-5)])
def test_the_picture_starts_uniform_and_ends_on_the_steady_bed(fill, revolutions, tol):
    s = Session("size")
    s.move(fill=fill, Phi=0.4)
    s.set_time_revolutions(revolutions)
    ds = _run(s).result
    sec = s.result.section
    xm = 0.5 * (sec.x_edges[1:] + sec.x_edges[:-1])          # each ring's mid deposition point
    s.set_time_at(0.0)
    fr = s.time_frame()
    assert fr.revolution == 0.0 and fr.index == 0.0
    assert np.all(fr.picture.section.phi_ring == 0.4)          # the uniform start: Phi on every circle
    s.set_time_at(revolutions)
    fr = s.time_frame()
    assert fr.revolution == pytest.approx(revolutions, rel=1e-14) and fr.index == float(ds["index"][-1])
    edges = ds["x_edge"].values
    cells = np.searchsorted(edges, xm, side="right") - 1
    steady = _cell_means_of_solve(s.point, edges, cells)
    np.testing.assert_allclose(fr.picture.section.phi_ring, steady, rtol=0, atol=tol)
    # the steady picture of the point tab is solve's at the rings' mid-points: the same bed to the
    # cells' resolution (a few 1e-3 where the profile is steep)
    np.testing.assert_allclose(fr.picture.section.phi_ring, sec.phi_ring, rtol=0, atol=2e-2)
    # in between: the ring's value is evolve's cell at that revolution, asked for between outputs
    s.set_time_at(0.33)                                        # outputs every 0.05: 0.35 is nearest
    fr = s.time_frame()
    ref = _evolve(s.point, revolutions)
    assert fr.revolution == float(ref.revolution[7]) and fr.row == 7
    np.testing.assert_array_equal(fr.picture.section.phi_ring, ref["phi_alpha"].values[7][cells])
    if fill > 0.5:                                             # the dead core stays at Phi
        assert fr.picture.section.has_dead_core and fr.picture.section.Phi == 0.4
    # the flowing layer is not drawn in time (evolve reports the bed); the rings all have values
    assert np.isnan(fr.picture.section.u_active).all() and fr.picture.section.valid_ring.all()


def test_bed_between_labels_for_a_transient_without_cells():
    """A Dataset with bed labels only (the thick scene's layout): linear between them, the end
    labels' values beyond; rings the steady picture has no value on (the thick layer's) stay so."""
    import xarray as xr

    x = np.linspace(0.3, 1.0, 8)
    ds = xr.Dataset({"phi_alpha": (("revolution", "x"), np.vstack([0.2 + 0.5 * x, 0.9 - 0.5 * x])),
                     "index": ("revolution", [0.0, 0.1])}, coords={"revolution": [0.0, 1.0], "x": x})
    at = np.array([0.1, 0.3, 0.55, 0.999, 1.0])
    np.testing.assert_allclose(timejob.bed_at(ds, 1, at), [0.75, 0.75, 0.625, 0.4005, 0.4], rtol=1e-14)
    np.testing.assert_allclose(timejob.bed_at(ds.isel(x=slice(None, None, -1)), 1, at),   # labels in any order
                               [0.75, 0.75, 0.625, 0.4005, 0.4], rtol=1e-14)
    steady = state.evaluate(state.default_point("thick"))
    bed = np.isfinite(steady.section.phi_ring)
    assert bed.any() and not bed.all()                          # the thick picture: layer circles without
    fr = timejob.frame(ds, steady, 0.8)
    sec = steady.section
    xm = 0.5 * (sec.x_edges[1:] + sec.x_edges[:-1])
    assert fr.row == 1
    np.testing.assert_array_equal(fr.picture.section.valid_ring, bed)
    np.testing.assert_allclose(fr.picture.section.phi_ring[bed], np.interp(xm[bed], x, 0.9 - 0.5 * x), rtol=1e-14)
    assert np.isnan(fr.picture.section.phi_ring[~bed]).all()


def _gated(monkeypatch):
    """TimeSpec.run made to wait for a gate (a run that is still going when the point moves), and to
    record the points it ran for."""
    gate, ran = threading.Event(), []
    real = timejob.TimeSpec.run

    def run(spec):
        gate.wait(60)
        ran.append(spec.point)
        return real(spec)

    monkeypatch.setattr(timejob.TimeSpec, "run", run)
    return gate, ran


def test_a_run_of_an_earlier_point_is_never_shown(monkeypatch):
    gate, ran = _gated(monkeypatch)
    from drumseg.explorer.app import Explorer

    e = Explorer("percolation")
    e.tabs.active = 1                            # run A (Phi = 0.5) starts and waits at the gate
    old = e.session.current_time()
    assert old is not None and "computing..." in e.time_text.object
    e.sliders["Phi"].value = 0.4                 # run B starts, waits for A
    middle = e.session.current_time()
    e.sliders["Phi"].value = 0.3                 # run C supersedes B before B ran
    assert e.session.current_time() not in (old, middle)
    gate.set()
    e.session.current_time().join(60)
    old.join(60)
    middle.join(60)
    assert old.result is not None                # A ran to the end after the move ...
    assert middle.result is None and middle.error == "superseded"
    assert [p.Phi for p in ran] == [0.5, 0.3]    # one evolve at a time, the superseded one never
    e.poll_time()                                # ... but the page shows C, of the point as it is
    ref = _evolve(e.point)
    assert e.point.Phi == 0.3
    np.testing.assert_array_equal(e.time_view.line.data["index"], ref["index"].values)
    e.sliders["Phi"].value = 0.5                 # back at A's point: a new run, not A's
    assert e.session.current_time() is not old


def test_a_session_drops_a_stale_run_even_when_it_finishes_later(monkeypatch):
    gate, _ = _gated(monkeypatch)
    s = Session("surface")
    job = s.start_time()
    s.move(s=3.0)
    gate.set()
    job.join(60)
    assert job.result is not None and s.current_time() is None and s.time_frame() is None
    s.set_time_revolutions(5)                    # a new length makes a run stale as well
    job = _run(s)
    s.set_time_revolutions(6)
    assert s.current_time() is None
    with pytest.raises(ValueError, match=r"revolutions must be a number in \(0, 100\]"):
        s.set_time_revolutions(0)
    with pytest.raises(ValueError, match="revolutions"):
        timejob.TimeSpec(s.point, "ten")


def test_a_scene_whose_evolve_is_refused_shows_the_message():
    from drumseg.explorer.app import Explorer

    e = Explorer("thick")
    e.time_revolutions.value = 2                 # short: the thick transient, once built, takes seconds
    e.tabs.active = 1
    _settle(e)
    point = e.point
    try:
        ref = _evolve(point, 2.0)
    except ValueError as exc:                    # today: the thick transient is not built
        assert e.time_text.object == (f"<div id='time-text' style='color:#b71c1c'>drumseg.evolve: "
                                      f"{html.escape(str(exc))}</div>")
        assert len(e.time_view.line.data["index"]) == 0 and e.time_drum_view.bed.data["value"] == []
        assert e.time_frame_text.object == "<div id='time-frame'></div>"
    else:                                        # once it is: its series, as for every scene
        np.testing.assert_array_equal(e.time_view.line.data["index"], ref["index"].values)
        e.time_slider.value = 0.0                # and the uniform start on every bed circle
        bed = np.asarray(e.time_drum_view.bed.data["value"], float)
        assert np.isfinite(bed).any() and np.all(bed[np.isfinite(bed)] == point.Phi)
    e.scene_select.value = "surface"             # the page lives on: another scene runs
    _settle(e)
    np.testing.assert_array_equal(e.time_view.line.data["index"], _evolve(e.point, 2.0)["index"].values)


def test_any_refusal_of_evolve_is_a_message_on_the_page(monkeypatch):
    def refuse(spec):
        raise ValueError("Phi: a refusal <of> this point")

    monkeypatch.setattr(timejob.TimeSpec, "run", refuse)
    e = _explorer("surface")
    assert "drumseg.evolve: Phi: a refusal &lt;of&gt; this point" in e.time_text.object
    assert len(e.time_view.line.data["index"]) == 0

    def broken(spec):                        # not a refusal, a bug: named, and the page lives on
        return {}["index"]

    monkeypatch.setattr(timejob.TimeSpec, "run", broken)
    e.sliders["s"].value = 3.0
    _settle(e)
    assert "drumseg.evolve: failed: KeyError: 'index'" in html.unescape(e.time_text.object)
