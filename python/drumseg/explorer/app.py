"""The explorer's page: Panel widgets wired to the state (state.py) and the bokeh views (views.py).

One :class:`Explorer` per browser session, drawing its :class:`~drumseg.explorer.session.Session`
(the one state: point, result, the sliders' ranges, map, fit). Moving a slider moves the
session's point (:func:`drumseg.explorer.state.evaluate`: one solve for the profiles, one for
the rings) and redraws every view, the sliders included, from the session; the map runs in a
thread (:class:`~drumseg.explorer.mapjob.MapJob`) polled by a periodic callback; the Fit button
calls ``drumseg.fit`` (fitjob.py) and moves the point only when the fit succeeded. The Time tab
runs ``drumseg.evolve`` of the point (timejob.py) while it is shown: again after every move of
the point, in a thread the page waits for briefly and polls after that.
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

from . import fitjob, picture, state, timejob, upload
from .session import Session
from .views import DrumView, MapView, ProfileView, TimeView

__all__ = ["Explorer", "serve"]

#: Poll period of a running map or transient (ms).
_POLL_MS = 150
#: How long a move waits for its transient before the page answers and polls for it (s): a
#: thin-layer scene's takes milliseconds and is drawn with the move, a slower one in the thread.
_TIME_WAIT_S = 0.2
#: The tabs, in their order on the page.
_TABS = ("Point", "Time", "Map", "Measured profile & fit")


def _tagged(id_: str, text: str, pre: bool = False) -> str:
    """HTML of ``text`` in an element with an id (tests and users find it by the id)."""
    if pre:  # lines kept, long ones wrapped in the pane's width (never wider than the window)
        return f"<pre id='{id_}' style='white-space: pre-wrap; overflow-wrap: anywhere'>{html.escape(text)}</pre>"
    return f"<div id='{id_}'>{html.escape(text)}</div>"


def _widget(cls, label: str, **kwargs):
    """A Panel widget with its visible label (``label`` in newer Panel, where ``name`` is deprecated)."""
    key = "label" if "label" in cls.param else "name"
    return cls(**{key: label}, **kwargs)


def _fmt(v: float) -> str:
    """A metric as shown: every digit (repr), so the page equals solve() exactly."""
    return "nan" if isinstance(v, float) and math.isnan(v) else repr(float(v))


class Explorer:
    """The widgets and views of one session; what they show is :attr:`session`'s (session.py)."""

    def __init__(self, scene: str = "surface"):
        self.session = Session(scene)
        self._poll = None
        self._time_poll = None
        self._syncing = False  # set while the code moves the sliders (map click, fit, scene)
        self._map_whole = False  # the current map is on the page whole (its job had ended when drawn)
        self.last_update_ms = math.nan
        self._make_views()
        self._make_point_widgets(scene)
        self._make_map_widgets()
        self._make_fit_widgets()
        self._make_time_widgets()
        self.downloads = pn.Row(
            pn.widgets.FileDownload(callback=self._export_json, filename="drumseg_point.json", label="point (JSON)"),
            pn.widgets.FileDownload(callback=self._export_csv, filename="drumseg_profile.csv", label="profile (CSV)"),
            pn.widgets.FileDownload(callback=self._export_png, filename="drumseg_point.png", label="picture (PNG)"))
        self._build_sliders()
        self.layout = self._layout()
        self.update()

    @property
    def point(self) -> state.Point:
        return self.session.point

    @property
    def result(self) -> state.PointResult:
        return self.session.result

    # ---------------------------------------------------------------- widgets and layout
    def _make_views(self) -> None:
        self.drum_view = DrumView()
        self.u_view = ProfileView("u_alpha")
        self.phi_view = ProfileView("phi_alpha")
        self.map_view = MapView()
        self.map_view.figure.on_event(Tap, self._on_map_tap)
        self.time_view = TimeView()
        self.time_drum_view = DrumView(name="time_drum_figure",
                                       title="bed phi_alpha at the slider's revolution (layer grey)")

    def _make_point_widgets(self, scene: str) -> None:
        self.scene_select = _widget(pn.widgets.Select, "scene", options=list(state.scenes()), value=scene,
                                    css_classes=["scene-select"])
        self.scene_select.param.watch(self._on_scene, "value")
        self._all_sliders: Dict[str, pn.widgets.FloatSlider] = {}
        self.sliders: Dict[str, pn.widgets.FloatSlider] = {}
        self.slider_box = pn.Column()
        self.range_pane = pn.pane.HTML("", css_classes=["range-note"], width=350)
        self.printed_toggle = _widget(pn.widgets.Checkbox, "show the paper's closed forms (dashed)", value=False)
        self.printed_toggle.param.watch(self._on_printed, "value")
        self.printed_note = pn.pane.HTML("", css_classes=["printed-note"], styles={"font-size": "0.85em"})
        self.metrics_pane = pn.pane.HTML("", css_classes=["metrics"], width=350)
        self.status_pane = pn.pane.HTML("", css_classes=["status"], width=350)

    def _make_map_widgets(self) -> None:
        self.map_x = _widget(pn.widgets.Select, "map across")
        self.map_y = _widget(pn.widgets.Select, "map up")
        self.map_n = _widget(pn.widgets.IntSlider, "points per axis", start=10, end=80, step=5, value=25)
        self.map_around = _widget(pn.widgets.Checkbox, "around the current point (half of each range)", value=True)
        self.map_button = _widget(pn.widgets.Button, "compute map")
        self.map_button.on_click(self._on_map_start)
        self.map_progress = _widget(pn.indicators.Progress, "map progress", value=0, max=100, width=300)
        self.map_text = pn.pane.HTML(_tagged("map-text", "no map yet"), css_classes=["map-status"], width=300)

    def _make_fit_widgets(self) -> None:
        self.file_input = _widget(pn.widgets.FileInput, "measured profile (.nc)", accept=".nc",
                                  css_classes=["profile-input"])
        self.file_input.param.watch(self._on_file, "value")
        # the browser's report of a file over the size limit that it did not send (upload.GUARD_JS)
        self.refused_input = _widget(pn.widgets.TextInput, upload.REFUSED_TITLE, visible=False)
        self.refused_input.param.watch(self._on_refused, "value")
        self.profile_text = pn.pane.HTML(_tagged("profile-text", "no measured profile loaded"),
                                         css_classes=["profile-status"], width=500)
        self.free_select = _widget(pn.widgets.MultiChoice, "free parameters")
        self.fit_button = _widget(pn.widgets.Button, "Fit", css_classes=["fit-button"])
        self.fit_button.on_click(self._on_fit)
        self.fit_text = pn.pane.HTML(_tagged("fit-text", "" if fitjob.fit_available() else fitjob.NOT_AVAILABLE),
                                     css_classes=["fit-result"], width=500)

    def _make_time_widgets(self) -> None:
        s = self.session
        self.time_revolutions = _widget(pn.widgets.IntSlider, "revolutions", start=1,
                                        end=int(timejob.MAX_REVOLUTIONS), step=1, value=int(s.time_revolutions),
                                        css_classes=["slider-revolutions"], width=330)
        self.time_revolutions.param.watch(self._on_time_revolutions, "value")
        self.time_slider = _widget(pn.widgets.FloatSlider, "drum at revolution", start=0.0,
                                   end=s.time_revolutions, step=1.0 / timejob.OUTPUTS_PER_REVOLUTION,
                                   value=s.time_at, css_classes=["slider-time"], width=330, format="0[.]00")
        self.time_slider.param.watch(self._on_time_at, "value")
        self.time_frame_text = pn.pane.HTML(_tagged("time-frame", ""), css_classes=["time-frame"], width=400)
        self.time_text = pn.pane.HTML(_tagged("time-text", "shown when this tab is open"),
                                      css_classes=["time-status"], width=400)

    def _layout(self):
        # widths that fit a 1280-pixel window: side 360, the drum ~430, the profiles ~420 (legends below)
        point_tab = pn.Row(pn.pane.Bokeh(self.drum_view.figure),
                           pn.Column(pn.pane.Bokeh(self.u_view.figure), pn.pane.Bokeh(self.phi_view.figure)))
        map_tab = pn.Row(pn.Column(self.map_x, self.map_y, self.map_n, self.map_around, self.map_button,
                                   self.map_progress, self.map_text), pn.pane.Bokeh(self.map_view.figure))
        time_tab = pn.Row(pn.Column(pn.pane.Bokeh(self.time_view.figure), self.time_revolutions, self.time_slider,
                                    self.time_frame_text, self.time_text),
                          pn.pane.Bokeh(self.time_drum_view.figure))
        fit_tab = pn.Column(self.file_input, self.refused_input, self.profile_text, self.free_select,
                            self.fit_button, self.fit_text)
        side = pn.Column("## drumseg explore", self.scene_select, self.slider_box, self.range_pane,
                         self.printed_toggle, self.printed_note, self.metrics_pane, self.status_pane,
                         self.downloads, width=360)
        tabs = {"Point": point_tab, "Time": time_tab, "Map": map_tab, "Measured profile & fit": fit_tab}
        self.tabs = pn.Tabs(*((name, tabs[name]) for name in _TABS))
        self.tabs.param.watch(lambda event: self._refresh_time(), "active")
        return pn.Row(side, self.tabs)

    def _slider(self, name: str) -> pn.widgets.FloatSlider:
        """The one slider of parameter ``name`` (made once, kept across scenes: one widget per name)."""
        if name not in self._all_sliders:
            spec = state.slider_spec(name)
            w = _widget(pn.widgets.FloatSlider, name, start=spec.start, end=spec.end, step=spec.step,
                        value=spec.value, css_classes=[f"slider-{name}"], width=330, format="0[.]00")
            w.param.watch(lambda event, name=name: self._on_slider(name, event.new), "value")
            self._all_sliders[name] = w
        return self._all_sliders[name]

    def _build_sliders(self) -> None:
        """The scene's sliders (its parameters, Phi, fill), the map's axes and the fit's choices."""
        names = self.session.names
        self.sliders = {name: self._slider(name) for name in names}
        self._sync_sliders()
        self.slider_box.objects = list(self.sliders.values())
        self.map_x.options, self.map_y.options = list(names), list(names)
        self.map_x.value, self.map_y.value = names[0], "Phi"
        self.free_select.options = list(names)
        self.free_select.value = list(state.scene_params(self.point.scene))[:1]

    def _sync_sliders(self) -> None:
        """Each slider to the session's range and the point's value, without evaluating once per slider."""
        self._syncing = True
        try:
            for name, w in self.sliders.items():
                win = self.session.windows[name]
                w.param.update(start=win.start, end=win.end, value=self.point.value(name))
        finally:
            self._syncing = False

    # ---------------------------------------------------------------- the point
    def update(self) -> None:
        """Redraw everything from the session (its point and result; the sliders follow them)."""
        t0 = time.perf_counter()
        self._sync_sliders()
        with pn.io.hold():  # one message to the browser for all the changes, not one per property
            for view in (self.drum_view, self.u_view, self.phi_view):
                view.update(self.result)
            self.metrics_pane.object = self._metrics_html()
            self.status_pane.object = self._status_html()
            self.range_pane.object = _tagged("range-note", self.session.range_note())
            note = self.result.curves_note or ("; ".join(c.label for c in self.result.curves))
            self.printed_note.object = html.escape(f"closed forms: {note}")
            self._mark_map()
        self._refresh_time()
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
        """Move to ``point``: the session evaluates it, the sliders and the views follow."""
        self.session.set_point(point)
        self.update()

    def _on_slider(self, name: str, value: float) -> None:
        if self._syncing or value == self.point.value(name):
            return
        self.session.move(**{name: value})
        self.update()

    def _on_scene(self, event) -> None:
        self.session.switch_scene(event.new)
        self._stop_poll()
        self.map_view.clear()
        self.map_progress.value = 0
        self.map_text.object = _tagged("map-text", "no map yet")
        self._build_sliders()
        self.update()

    def _on_printed(self, event) -> None:
        for view in (self.u_view, self.phi_view):
            view.show_printed(event.new)

    # ---------------------------------------------------------------- the map
    def _on_map_start(self, event=None) -> None:
        try:
            self.session.start_map(self.map_x.value, self.map_y.value, int(self.map_n.value),
                                   bool(self.map_around.value))
        except ValueError as exc:
            self.map_text.object = _tagged("map-text", str(exc))
            return
        self.map_progress.value = 0
        self._map_whole = False
        self.map_view.clear()
        self.map_text.object = _tagged("map-text", "computing...")
        if self._poll is None and pn.state.curdoc is not None and pn.state.curdoc.session_context is not None:
            self._poll = pn.state.add_periodic_callback(self.poll_map, period=_POLL_MS)

    def poll_map(self) -> None:
        """Draw the session's current map (a map of another scene is never drawn); stop when it is done."""
        job = self.session.current_map()
        if job is None:
            self._stop_poll()
            return
        finished = job.finished  # read before the map: the last poll draws the whole of it
        self.map_progress.value = int(100 * job.done / job.total)
        self.map_view.show(job.x, job.y, job.index, job.spec.xname, job.spec.yname)
        self._map_whole = finished
        self._mark_map()
        if finished:
            self._stop_poll()

    def _map_status(self, job) -> str:
        """The map's line: computing, why it stopped, or done (its blank points, whether the point left it)."""
        if not self._map_whole:  # "done" only once the whole map is on the page
            return "computing..."
        if job.error:
            return job.error
        bad = int((job.status < 0).sum())
        note = self.session.map_note()
        return (f"done: {job.total} points" + (f", {bad} without a physical solution (blank)" if bad else "")
                + (f"; {note}" if note else ""))

    def _stop_poll(self) -> None:
        if self._poll is not None:
            self._poll.stop()
            self._poll = None

    def _mark_map(self) -> None:
        """The point's cross on the current map, and the map's line."""
        job = self.session.current_map()
        if job is None:
            return
        self.map_view.mark(self.point.value(job.spec.xname), self.point.value(job.spec.yname))
        self.map_text.object = _tagged("map-text", self._map_status(job))

    def _on_map_tap(self, event) -> None:
        job = self.session.current_map()
        if job is None:
            return
        spec = job.spec
        self.set_point(self.point.with_values(**{spec.xname: self._clip(spec.xname, event.x),
                                                 spec.yname: self._clip(spec.yname, event.y)}))

    def _clip(self, name: str, v: float) -> float:
        w = self.session.windows[name]
        return min(max(float(v), w.start), w.end)

    # ---------------------------------------------------------------- the time tab
    @property
    def time_shown(self) -> bool:
        """The Time tab is the one open (a transient is computed only for it)."""
        return getattr(self, "tabs", None) is not None and self.tabs.active == _TABS.index("Time")

    def _refresh_time(self) -> None:
        """With the Time tab open: start the point's transient unless it has one, then draw."""
        if not self.time_shown:
            return
        job = self.session.current_time()
        if job is None:
            try:
                job = self.session.start_time()
            except ValueError as exc:   # a length the spec refuses: the reason, on the page
                self.time_text.object = _tagged("time-text", str(exc))
                return
            job.join(_TIME_WAIT_S)
        self.draw_time()
        if not job.finished and self._time_poll is None and pn.state.curdoc is not None \
                and pn.state.curdoc.session_context is not None:
            self._time_poll = pn.state.add_periodic_callback(self.poll_time, period=_POLL_MS)

    def poll_time(self) -> None:
        """Draw the current transient once it has finished (a stale one is never drawn); then stop."""
        job = self.session.current_time()
        if job is None or job.finished:
            self.draw_time()
            if self._time_poll is not None:
                self._time_poll.stop()
                self._time_poll = None

    def draw_time(self) -> None:
        """The Time tab from the session: the index curve, the slider's range, the drum at its revolution."""
        job = self.session.current_time()
        ds = job.result if job is not None and job.finished else None
        with pn.io.hold():
            self.time_view.show(ds)
            ok = ds is not None and bool(ds.attrs.get("success", 1))
            colour = "#1b5e20" if ok else "#b71c1c" if job is not None and job.finished else "#555555"
            self.time_text.object = (f"<div id='time-text' style='color:{colour}'>"
                                     f"{html.escape(timejob.status_text(job))}</div>")
            self._syncing = True   # the tab's sliders follow the session (its length, the run's span)
            try:
                self.time_revolutions.value = int(round(self.session.time_revolutions))
                if ds is not None:
                    end = float(job.spec.revolutions)
                    self.time_slider.param.update(end=end, value=min(self.time_slider.value, end))
            finally:
                self._syncing = False
            self._draw_time_frame()

    def _draw_time_frame(self, move_slider: bool = True) -> None:
        """The drum at the session's revolution; the slider moved to the output time shown, unless
        the slider itself asked (an echo of 0.15000000000000002 for its 0.15 would reach the browser
        after the user's next step and pull the handle back)."""
        fr = self.session.time_frame()
        self.time_view.mark(fr)
        if fr is None:
            self.time_drum_view.update(state.PointResult(self.point, ok=False))
            self.time_frame_text.object = _tagged("time-frame", "")
            return
        if move_slider:
            self._syncing = True
            try:
                self.time_slider.value = fr.revolution
            finally:
                self._syncing = False
        self.time_drum_view.update(fr.picture)
        self.time_frame_text.object = _tagged("time-frame", timejob.frame_text(fr))

    def _on_time_revolutions(self, event) -> None:
        if self._syncing:
            return
        self.session.set_time_revolutions(event.new)
        self._refresh_time()

    def _on_time_at(self, event) -> None:
        if self._syncing:
            return
        self.session.set_time_at(event.new)
        with pn.io.hold():
            self._draw_time_frame(move_slider=False)

    # ---------------------------------------------------------------- measured profile and fit
    def _on_file(self, event) -> None:
        """An uploaded file: read it, or the reason on the page (never an exception: Panel would log
        the event, the file's bytes with it)."""
        data, name = event.new, self.file_input.filename or "profile.nc"
        if not data:
            return
        if upload.too_big(len(data)):
            self._profile_message(upload.refused_text(name, len(data)))
            return
        try:
            with tempfile.TemporaryDirectory() as tmp:
                path = pathlib.Path(tmp) / "profile.nc"
                path.write_bytes(data)
                self.load_profile(path, name=name)
        except Exception as exc:  # noqa: BLE001 - whatever the reader raises, one line on the page
            self._profile_message(f"cannot read {name!r}: {type(exc).__name__}: {str(exc)[:300]}")

    def _on_refused(self, event) -> None:
        report = upload.parse_report(event.new)
        if report is not None:
            self._profile_message(upload.refused_text(*report))

    def _profile_message(self, text: str) -> None:
        self.profile_text.object = _tagged("profile-text", text)

    def load_profile(self, path, name: Optional[str] = None) -> None:
        """Read and overlay a measured profile (a bad file: the reason on the page)."""
        try:
            ds = self.session.load_profile(path, name=name)
        except ValueError as exc:
            self._profile_message(str(exc))
            return
        self.phi_view.show_measured(ds)
        cond = state.profile_condition(ds)
        self._profile_message(f"{name or path}: {int((ds['count'].values > 0).sum())} bins, "
                              f"Phi = {cond['Phi']:g}, fill = {cond['fill']:g}")

    def _on_fit(self, event=None) -> None:
        try:
            outcome = self.session.run_fit(self.free_select.value)
        except Exception as exc:  # noqa: BLE001 - a fit's failure is shown, the page lives on
            outcome = fitjob.FitOutcome(False, f"the fit failed: {type(exc).__name__}: {str(exc)[:300]}")
            self.session.fit = outcome
        self.fit_text.object = _tagged("fit-text", outcome.text(), pre=True)
        self.update()

    # ---------------------------------------------------------------- exports
    def _export_json(self):
        return io.StringIO(state.point_json(self.result))

    def _export_csv(self):
        return io.StringIO(state.profile_csv(self.result))

    def _export_png(self):
        return io.BytesIO(picture.png(self.result, self.printed_toggle.value, self.session.profile))


def _page(scene: str):
    """One session's page, with the browser-side size check of uploads armed when it is ready."""
    from bokeh.models import CustomJS

    explorer = Explorer(scene)
    doc = pn.state.curdoc
    if doc is not None:
        doc.js_on_event("document_ready", CustomJS(args={"limit": upload.PROFILE_MAX_BYTES,
                                                         "title": upload.REFUSED_TITLE}, code=upload.GUARD_JS))
    return explorer.layout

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
    return pn.serve(lambda: _page(scene), port=port, address="127.0.0.1", show=show, threaded=threaded,
                    websocket_origin=origins, title="drumseg explore", print_url=False,
                    websocket_max_message_size=upload.WEBSOCKET_MAX_BYTES)
