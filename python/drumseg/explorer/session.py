"""The explorer's state in one place: the point, its result, the sliders' ranges, the map, the fit.

One :class:`Session` per browser tab. Every change of the point goes through it (a slider, a
click on the map, a fit, a scene switch), and the page draws only what it holds, so the
sliders, the metrics and the pictures cannot show different points:

- the point and its :class:`~drumseg.explorer.state.PointResult` change together
  (:meth:`Session.move`, :meth:`Session.set_point`);
- each slider's range holds the point's value: a value outside a slider's usual window (a fit
  at p = 14.27 against p's window [-10, 10]) widens that slider's range and says so
  (:meth:`Session.range_note`), it is never clipped;
- a fit moves the point only when it succeeded (:meth:`Session.apply_fit`);
- a map belongs to the scene it was started in: a scene switch cancels and drops it, so
  :meth:`Session.current_map` never hands it out, even when its thread finishes afterwards;
- a transient (the time tab: :func:`drumseg.evolve`, timejob.py) belongs to the point and the
  length it was started for: a move of the point or a new length makes it stale, and
  :meth:`Session.current_time` never hands a stale one out, even when it finishes afterwards.
  Its length (``time_revolutions``) and the picture slider's revolution (``time_at``) are kept
  here too, across moves of the point.

The scenes, their parameters and the sliders' windows come from the registry
(:func:`drumseg.explorer.state.slider_spec`), so a scene added there appears here unchanged.
No Panel is needed: the tests drive a Session directly.
"""

from __future__ import annotations

from typing import Dict, Optional, Sequence, Tuple

from . import fitjob, state, timejob
from .mapjob import MapJob, MapSpec, map_params
from .timejob import TimeFrame, TimeJob, TimeSpec

__all__ = ["Session"]


class Session:
    """The one state of a page: see the module's docstring.

    Attributes
    ----------
    point : state.Point
    result : state.PointResult
        ``state.evaluate(point)``, always of the current point.
    windows : dict of str to state.SliderSpec
        Each slider's range as shown (its usual window, widened to hold the point's value).
    profile : xarray.Dataset or None
        The measured profile loaded.
    fit : fitjob.FitOutcome or None
        The last fit.
    time_revolutions : float
        The time tab's run length (revolutions).
    time_at : float
        The revolution the time tab's drum picture is asked at (shown at the nearest output time).
    """

    def __init__(self, scene: str = "surface"):
        self.profile = None
        self.fit: Optional[fitjob.FitOutcome] = None
        self._map: Optional[MapJob] = None
        self._time: Optional[TimeJob] = None       # the current point's transient
        self._time_last: Optional[TimeJob] = None  # the last one started (the next waits for it)
        self.time_revolutions = timejob.DEFAULT_REVOLUTIONS
        self.time_at = timejob.DEFAULT_AT
        self._reset(scene)

    # ---------------------------------------------------------------- the point
    @property
    def names(self) -> Tuple[str, ...]:
        """The sliders of the scene: its parameters, then Phi and fill."""
        return tuple(map_params(self.point.scene))

    def _reset(self, scene: str) -> None:
        self.point = state.default_point(scene)
        self.windows: Dict[str, state.SliderSpec] = {k: state.slider_spec(k) for k in self.names}
        self.result = state.evaluate(self.point)

    def set_point(self, point: state.Point) -> state.PointResult:
        """Move to ``point`` (same scene): widen the sliders that must hold it, evaluate it."""
        if point.scene != self.point.scene:
            raise ValueError(f"set_point keeps the scene {self.point.scene!r}; use switch_scene for {point.scene!r}")
        self.point = point
        self.windows = {k: state.widened(w, point.value(k)) for k, w in self.windows.items()}
        self.result = state.evaluate(point)
        self._drop_stale_time()
        return self.result

    def move(self, **values: float) -> state.PointResult:
        """The point with some values changed (a slider, a click on the map)."""
        return self.set_point(self.point.with_values(**values))

    def switch_scene(self, scene: str) -> None:
        """The new scene at its start values, its sliders' usual windows; any map is dropped."""
        self.cancel_map()
        self._map = None
        self._reset(scene)
        self._drop_stale_time()

    def range_note(self) -> str:
        """The point's values outside their sliders' usual windows, and the widened ranges ("" if none).

        A widened range stays for the scene (a range that shrank back would move under a drag)."""
        notes = []
        for k, w in self.windows.items():
            usual, v = state.slider_spec(k), self.point.value(k)
            if not usual.start <= v <= usual.end:
                notes.append(f"{k} = {self.point.value(k):.6g} lies outside the usual range of its slider, "
                             f"[{usual.start:g}, {usual.end:g}]: the slider now spans [{w.start:.6g}, {w.end:.6g}]")
        return "; ".join(notes)

    # ---------------------------------------------------------------- the map
    def start_map(self, xname: str, yname: str, n: int, around: bool) -> MapJob:
        """Cancel any map, start one around the point over the sliders' ranges (ValueError for bad axes)."""
        spec = MapSpec(self.point, xname, yname, int(n), bool(around),
                       ranges={k: (w.start, w.end) for k, w in self.windows.items()})
        self.cancel_map()
        self._map = MapJob(spec).start()
        return self._map

    def current_map(self) -> Optional[MapJob]:
        """The map to show: the last one started in this scene (None after a scene switch)."""
        job = self._map
        if job is None or job.spec.point.scene != self.point.scene:
            return None
        return job

    def cancel_map(self) -> None:
        if self._map is not None:
            self._map.cancel()

    def map_note(self) -> str:
        """Where the point has left the current map's fixed values ("" when the map holds it)."""
        job = self.current_map()
        if job is None:
            return ""
        off = job.spec.off_map(self.point)
        if not off:
            return ""
        held = ", ".join(f"{k} = {job.spec.point.value(k):g}" for k in off)
        return f"this map holds {held}; the point has moved off it (compute the map again)"

    # ---------------------------------------------------------------- the time tab
    def start_time(self) -> TimeJob:
        """Start the transient of the point over ``time_revolutions``; it waits for the one started
        before (one evolve at a time), which is superseded: it will not start if it has not."""
        spec = TimeSpec(self.point, self.time_revolutions)
        if self._time_last is not None:
            self._time_last.cancel()
        self._time = self._time_last = TimeJob(spec, after=self._time_last).start()
        return self._time

    def current_time(self) -> Optional[TimeJob]:
        """The transient to show: the last one started, if it is of the point and length as they are now."""
        job = self._time
        if job is None or job.spec != TimeSpec(self.point, self.time_revolutions):
            return None
        return job

    def _drop_stale_time(self) -> None:
        """A transient of another point or length is cancelled and dropped (never shown again, even
        when the point comes back to it: it may have been superseded before it ran)."""
        if self._time is not None and self.current_time() is None:
            self._time.cancel()
            self._time = None

    def set_time_revolutions(self, revolutions: float) -> None:
        """A new run length (ValueError outside (0, MAX_REVOLUTIONS]); the current run becomes stale."""
        TimeSpec(self.point, revolutions)          # checks the value
        self.time_revolutions = float(revolutions)
        self.time_at = min(self.time_at, self.time_revolutions)
        self._drop_stale_time()

    def set_time_at(self, revolution: float) -> float:
        """Ask for the picture at ``revolution`` (clipped to the run); the value kept."""
        self.time_at = min(max(float(revolution), 0.0), self.time_revolutions)
        return self.time_at

    def time_frame(self) -> Optional[TimeFrame]:
        """The drum at ``time_at`` of the current transient (None while there is no result)."""
        job = self.current_time()
        if job is None or not job.finished or job.result is None:
            return None
        return timejob.frame(job.result, self.result, self.time_at)

    # ---------------------------------------------------------------- the measured profile and the fit
    def load_profile(self, path, name: Optional[str] = None):
        """Read a measured profile (a ValueError with the reason; the old one stays then)."""
        ds = state.read_profile(path, name=name)
        self.profile = ds
        self.fit = None
        return ds

    def run_fit(self, free: Sequence[str]) -> fitjob.FitOutcome:
        """Fit the scene to the profile from the point; move there only if the fit succeeded."""
        if self.profile is None:
            self.fit = fitjob.FitOutcome(False, "load a measured profile first")
            return self.fit
        self.fit = fitjob.run_fit(self.profile, self.point, free)
        self.apply_fit(self.fit)
        return self.fit

    def apply_fit(self, outcome: fitjob.FitOutcome) -> bool:
        """Move to the fitted point when ``outcome`` is a success (True then); else stay."""
        moved = fitjob.fitted_point(self.point, outcome, self.profile)
        if moved is None:
            return False
        self.set_point(moved)
        return True
