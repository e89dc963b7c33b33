"""The explorer's page: Panel widgets wired to the state (state.py) and the bokeh views (views.py).

One :class:`Explorer` per browser session. Moving a slider evaluates the point
(:func:`drumseg.explorer.state.evaluate`: one solve for the profiles, one for the rings) and
replaces the views' data; the map runs in a thread (:class:`~drumseg.explorer.mapjob.MapJob`)
polled by a periodic callback; the Fit button calls ``drumseg.fit`` (fitjob.py).
"""

from __future__ import annotations

import html
import io
import math
import pathlib
import tempfile
import time
from typing import Dict, Optional

import panel as pn
from bokeh.events import Tap

from . import fitjob, picture, state
from .mapjob import MapJob, MapSpec, map_params
from .views import DrumView, MapView, ProfileView

__all__ = ["Explorer", "serve"]

#: Poll period of a running map (ms).
_POLL_MS = 150


def _tagged(id_: str, text: str, pre: bool = False) -> str:
    """HTML of ``text`` in an element with an id (tests and users find it by the id)."""
    tag = "pre" if pre else "div"
    return f"<{tag} id='{id_}'>{html.escape(text)}</{tag}>"


def _widget(cls, label: str, **kwargs):
    """A Panel widget with its visible label (``label`` in newer Panel, where ``name`` is deprecated)."""
    key = "label" if "label" in cls.param else "name"
    return cls(**{key: label}, **kwargs)


def _fmt(v: float) -> str:
    """A metric as shown: every digit (repr), so the page equals solve() exactly."""
    return "nan" if isinstance(v, float) and math.isnan(v) else repr(float(v))


class Explorer:
    """The widgets and views of one session, and what they show."""

    def __init__(self, scene: str = "surface"):
        self.point = state.default_point(scene)
        self.result: Optional[state.PointResult] = None
        self.profile = None  # a measured profile (xarray.Dataset)
        self.job: Optional[MapJob] = None
        self._poll = None
        self._syncing = False  # set while the sliders are moved by the code (map click, fit)
        self.last_update_ms = math.nan

        self.drum_view = DrumView()
        self.u_view = ProfileView("u_alpha")
        self.phi_view = ProfileView("phi_alpha")
        self.map_view = MapView()
        self.map_view.figure.on_event(Tap, self._on_map_tap)

        self.scene_select = _widget(pn.widgets.Select, "scene", options=list(state.scenes()), value=scene,
                                              css_classes=["scene-select"])
        self.scene_select.param.watch(self._on_scene, "value")
        self._all_sliders: Dict[str, pn.widgets.FloatSlider] = {}
        self.sliders: Dict[str, pn.widgets.FloatSlider] = {}
        self.slider_box = pn.Column()
        self.printed_toggle = _widget(pn.widgets.Checkbox, "show the paper's closed forms (dashed)", value=False)
        self.printed_toggle.param.watch(self._on_printed, "value")
        self.printed_note = pn.pane.HTML("", css_classes=["printed-note"], styles={"font-size": "0.85em"})
        self.metrics_pane = pn.pane.HTML("", css_classes=["metrics"], width=370)
        self.status_pane = pn.pane.HTML("", css_classes=["status"], width=370)

        self.map_x = _widget(pn.widgets.Select, "map across")
        self.map_y = _widget(pn.widgets.Select, "map up")
        self.map_n = _widget(pn.widgets.IntSlider, "points per axis", start=10, end=80, step=5, value=25)
        self.map_around = _widget(pn.widgets.Checkbox, "around the current point (half of each range)", value=True)
        self.map_button = _widget(pn.widgets.Button, "compute map")
        self.map_button.on_click(self._on_map_start)
        self.map_progress = _widget(pn.indicators.Progress, "map progress", value=0, max=100, width=300)
        self.map_text = pn.pane.HTML(_tagged("map-text", "no map yet"), css_classes=["map-status"])

        self.file_input = _widget(pn.widgets.FileInput, "measured profile (.nc)", accept=".nc",
                                               css_classes=["profile-input"])
        self.file_input.param.watch(self._on_file, "value")
        self.profile_text = pn.pane.HTML(_tagged("profile-text", "no measured profile loaded"),
                                         css_classes=["profile-status"])
        self.free_select = _widget(pn.widgets.MultiChoice, "free parameters")
        self.fit_button = _widget(pn.widgets.Button, "Fit", css_classes=["fit-button"])
        self.fit_button.on_click(self._on_fit)
        self.fit_text = pn.pane.HTML(_tagged("fit-text", "" if fitjob.fit_available() else fitjob.NOT_AVAILABLE),
                                     css_classes=["fit-result"])

        self.downloads = pn.Row(
            pn.widgets.FileDownload(callback=self._export_json, filename="drumseg_point.json", label="point (JSON)"),
            pn.widgets.FileDownload(callback=self._export_csv, filename="drumseg_profile.csv", label="profile (CSV)"),
            pn.widgets.FileDownload(callback=self._export_png, filename="drumseg_point.png", label="picture (PNG)"))

        self._build_sliders()
        self.layout = self._layout()
        self.update()

    # ---------------------------------------------------------------- layout
    def _layout(self):
        point_tab = pn.Row(pn.pane.Bokeh(self.drum_view.figure),
                           pn.Column(pn.pane.Bokeh(self.u_view.figure), pn.pane.Bokeh(self.phi_view.figure)))
        map_tab = pn.Row(pn.Column(self.map_x, self.map_y, self.map_n, self.map_around, self.map_button,
                                   self.map_progress,
                                   self.map_text), pn.pane.Bokeh(self.map_view.figure))
        fit_tab = pn.Column(self.file_input, self.profile_text, self.free_select, self.fit_button, self.fit_text)
        side = pn.Column("## drumseg explore", self.scene_select, self.slider_box, self.printed_toggle,
                         self.printed_note, self.metrics_pane, self.status_pane, self.downloads, width=380)
        return pn.Row(side, pn.Tabs(("Point", point_tab), ("Map", map_tab), ("Measured profile & fit", fit_tab)))

    def _slider(self, name: str) -> pn.widgets.FloatSlider:
        """The one slider of parameter ``name`` (made once, kept across scenes: one widget per name)."""
        if name not in self._all_sliders:
            spec = state.slider_spec(name)
            w = _widget(pn.widgets.FloatSlider, name, start=spec.start, end=spec.end, step=spec.step,
                        value=spec.value, css_classes=[f"slider-{name}"], width=350, format="0[.]00")
            w.param.watch(lambda event, name=name: self._on_slider(name, event.new), "value")
            self._all_sliders[name] = w
        return self._all_sliders[name]

    def _build_sliders(self) -> None:
        """The scene's sliders, then Phi and fill, at the current point's values."""
        names = list(state.scene_params(self.point.scene)) + ["Phi", "fill"]
        self.sliders = {name: self._slider(name) for name in names}
        self._sync_sliders()
        self.slider_box.objects = list(self.sliders.values())
        names = list(map_params(self.point.scene))
        self.map_x.options, self.map_y.options = names, names
        self.map_x.value, self.map_y.value = names[0], "Phi"
        self.free_select.options = names
        self.free_select.value = [n for n in state.scene_params(self.point.scene)][:1]

    def _sync_sliders(self) -> None:
        """Sliders to the current point's values, without evaluating once per slider."""
        self._syncing = True
        try:
            for name, w in self.sliders.items():
                p = self.point
                v = p.Phi if name == "Phi" else p.fill if name == "fill" else p.params[name]
                w.value = min(max(v, w.start), w.end)
        finally:
            self._syncing = False

    # ---------------------------------------------------------------- the point
    def update(self) -> None:
        """Evaluate the current point and redraw everything that depends on it."""
        t0 = time.perf_counter()
        self.result = state.evaluate(self.point)
        with pn.io.hold():  # one message to the browser for all the changes, not one per property
            for view in (self.drum_view, self.u_view, self.phi_view):
                view.update(self.result)
            self.metrics_pane.object = self._metrics_html()
            self.status_pane.object = self._status_html()
            note = self.result.curves_note or ("; ".join(c.label for c in self.result.curves))
            self.printed_note.object = html.escape(f"closed forms: {note}")
            if self.job is not None:
                self._mark_map()
        self.last_update_ms = 1e3 * (time.perf_counter() - t0)

    def _metrics_html(self) -> str:
        rows = "".join(f"<tr><td>{k}</td><td id='metric-{k}' class='metric'>{_fmt(v)}</td></tr>"
                       for k, v in self.result.metrics.items())
        return f"<table class='metrics-table'>{rows}</table>"

    def _status_html(self) -> str:
        r = self.result
        colour = "#1b5e20" if r.ok and r.solution.status == 0 and r.solution.success else "#b71c1c"
        lines = [f"<div id='status-text' style='color:{colour}'>{html.escape(r.status_text)}</div>"]
        if r.ok:
            lines.append(f"<div id='band-text'>{html.escape(r.band_text)}</div>")
        return "".join(lines)

    def set_point(self, point: state.Point) -> None:
        """Move to ``point``: sliders follow (without re-evaluating once per slider)."""
        self.point = point
        self._sync_sliders()
        self.update()

    def _on_slider(self, name: str, value: float) -> None:
        if self._syncing:
            return
        self.point = self.point.with_values(**{name: value})
        self.update()

    def _on_scene(self, event) -> None:
        self.point = state.default_point(event.new)
        self._build_sliders()
        self.update()

    def _on_printed(self, event) -> None:
        for view in (self.u_view, self.phi_view):
            view.show_printed(event.new)

    # ---------------------------------------------------------------- the map
    def _on_map_start(self, event=None) -> None:
        if self.job is not None:
            self.job.cancel()
        try:
            spec = MapSpec(self.point, self.map_x.value, self.map_y.value, int(self.map_n.value),
                           bool(self.map_around.value))
        except ValueError as exc:
            self.map_text.object = _tagged("map-text", str(exc))
            return
        self.job = MapJob(spec).start()
        self.map_progress.value = 0
        self.map_text.object = _tagged("map-text", "computing...")
        if self._poll is None:
            self._poll = pn.state.add_periodic_callback(self._poll_map, period=_POLL_MS)

    def _poll_map(self) -> None:
        job = self.job
        if job is None:
            return
        self.map_progress.value = int(100 * job.done / job.total)
        self.map_view.show(job.x, job.y, job.index, job.spec.xname, job.spec.yname)
        self._mark_map()
        if job.finished:
            bad = int((job.status < 0).sum())
            self.map_text.object = _tagged("map-text", job.error or f"done: {job.total} points" + (
                f", {bad} without a physical solution (blank)" if bad else ""))
            if self._poll is not None:
                self._poll.stop()
                self._poll = None

    def _mark_map(self) -> None:
        spec = self.job.spec
        get = lambda k: self.point.Phi if k == "Phi" else self.point.fill if k == "fill" else self.point.params.get(k)
        if self.point.scene == spec.point.scene:
            self.map_view.mark(get(spec.xname), get(spec.yname))

    def _on_map_tap(self, event) -> None:
        if self.job is None or self.point.scene != self.job.spec.point.scene:
            return
        spec = self.job.spec
        self.set_point(self.point.with_values(**{spec.xname: self._clip(spec.xname, event.x),
                                                 spec.yname: self._clip(spec.yname, event.y)}))

    def _clip(self, name: str, v: float) -> float:
        w = self.sliders[name]
        return min(max(float(v), w.start), w.end)

    # ---------------------------------------------------------------- measured profile and fit
    def _on_file(self, event) -> None:
        if not event.new:
            return
        with tempfile.TemporaryDirectory() as tmp:
            path = pathlib.Path(tmp) / "profile.nc"
            path.write_bytes(event.new)
            self.load_profile(path, name=self.file_input.filename or "profile.nc")

    def load_profile(self, path, name: Optional[str] = None) -> None:
        """Read and overlay a measured profile (a bad file: the reason on the page)."""
        try:
            ds = state.read_profile(path)
        except ValueError as exc:
            self.profile_text.object = _tagged("profile-text", str(exc))
            return
        self.profile = ds
        self.phi_view.show_measured(ds)
        cond = state.profile_condition(ds)
        self.profile_text.object = _tagged(
            "profile-text",
            f"{name or path}: {int((ds['count'].values > 0).sum())} bins, "
            f"Phi = {cond['Phi']:g}, fill = {cond['fill']:g}")

    def _on_fit(self, event=None) -> None:
        if self.profile is None:
            self.fit_text.object = _tagged("fit-text", "load a measured profile first")
            return
        outcome = fitjob.run_fit(self.profile, self.point, self.free_select.value)
        self.fit_text.object = _tagged("fit-text", outcome.text(), pre=True)
        moved = fitjob.fitted_point(self.point, outcome, self.profile)
        if moved is not None:
            self.set_point(moved)

    # ---------------------------------------------------------------- exports
    def _export_json(self):
        return io.StringIO(state.point_json(self.result))

    def _export_csv(self):
        return io.StringIO(state.profile_csv(self.result))

    def _export_png(self):
        return io.BytesIO(picture.png(self.result, self.printed_toggle.value, self.profile))


def serve(port: int = 5006, show: bool = True, threaded: bool = False, scene: str = "surface"):
    """Serve the explorer on 127.0.0.1:port (only there), a new :class:`Explorer` per session.

    Parameters
    ----------
    port : int
        TCP port.
    show : bool
        Open the page in the default browser.
    threaded : bool
        Run the server in a thread and return it (tests); else block until interrupted.
    scene : str
        The scene the page starts with.
    """
    origins = [f"127.0.0.1:{port}", f"localhost:{port}"]
    return pn.serve(lambda: Explorer(scene).layout, port=port, address="127.0.0.1", show=show, threaded=threaded,
                    websocket_origin=origins, title="drumseg explore", print_url=False)
