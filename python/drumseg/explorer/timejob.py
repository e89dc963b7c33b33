"""The time tab's computation: :func:`drumseg.evolve` of the current point, in the background.

A :class:`TimeJob` runs ``drumseg.evolve(mixture, Phi, Drum(fill), revolutions)`` from the uniform
start (docs/evolve.md) in a thread, so a slow transient (the thick scene's, seconds) never blocks
the page; the page waits a moment for it (a thin-layer scene's takes milliseconds) and polls it
otherwise. Only one evolve runs at a time: a job started while another runs waits for it, and
does not run at all when a newer job has superseded it meanwhile (a dragged slider starts many).
A scene whose evolve raises ValueError (the thick scene until its transient is built) gives
that message as the job's ``error``, never an exception.

:func:`frame` is the drum at one revolution: the bed's circles coloured by ``phi_alpha`` at that
time in the steady picture's geometry (the point's :class:`~drumseg.explorer.state.PointResult`
with its Section's ring compositions replaced), so :class:`~drumseg.explorer.views.DrumView`
draws it unchanged. :func:`series`, :func:`marks` and the texts are the rest of the tab as
numbers and words. No Panel, no bokeh here.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Dict, Optional

import numpy as np

from .background import BackgroundJob
from .state import Point, PointResult

__all__ = ["TimeSpec", "TimeJob", "TimeFrame", "frame", "bed_at", "series", "marks", "status_text",
           "frame_text", "steady_index", "DEFAULT_REVOLUTIONS", "DEFAULT_AT", "MAX_REVOLUTIONS",
           "OUTPUTS_PER_REVOLUTION"]

#: The run's length when the page opens (revolutions).
DEFAULT_REVOLUTIONS = 10.0
#: The revolution the drum picture is shown at when the page opens.
DEFAULT_AT = 1.0
#: The longest run the page asks for (the revolutions slider's end).
MAX_REVOLUTIONS = 100.0
#: Output times per revolution: the index curve's points and the picture slider's step
#: (1/20 revolution resolves a thin-layer scene's half-revolution rise in 10 points).
OUTPUTS_PER_REVOLUTION = 20

#: The rise times marked on the index curve (evolve's outputs of those names).
RISE_TIMES = ("t50", "t63", "t90")


@dataclass(frozen=True)
class TimeSpec:
    """Which transient: the point (from the uniform start at its Phi) and the run's length."""

    point: Point
    revolutions: float = DEFAULT_REVOLUTIONS

    def __post_init__(self):
        r = self.revolutions
        try:
            v = float(r)
        except (TypeError, ValueError):
            v = math.nan
        if isinstance(r, (bool, str)) or not (math.isfinite(v) and 0 < v <= MAX_REVOLUTIONS):
            raise ValueError(f"revolutions must be a number in (0, {MAX_REVOLUTIONS:g}], got {r!r}")
        object.__setattr__(self, "revolutions", v)   # one type: equal lengths, equal specs

    @property
    def n_out(self) -> int:
        """Output times from 0 to ``revolutions``, OUTPUTS_PER_REVOLUTION per revolution (at least 2)."""
        return max(int(round(OUTPUTS_PER_REVOLUTION * self.revolutions)) + 1, 2)

    def run(self):
        """``drumseg.evolve`` of the point (ValueError when the scene or a value is refused)."""
        import drumseg

        p = self.point
        return drumseg.evolve(p.mixture(), p.Phi, drum=drumseg.Drum(p.fill), revolutions=float(self.revolutions),
                              n_out=self.n_out)


class TimeJob(BackgroundJob):
    """One transient computed in a background thread.

    Attributes
    ----------
    spec : TimeSpec
    result : xarray.Dataset or None
        ``spec.run()``'s Dataset once the job has finished without error.
    error : str
        Why there is no result ("" otherwise): evolve's ValueError message, or "superseded".

    ``cancel()`` keeps the evolve from starting if it has not; one that runs cannot be stopped
    (it ends, and the session never hands its result out: it is of another point).
    """

    THREAD_NAME = "drumseg-explore-time"

    def __init__(self, spec: TimeSpec, after: Optional["TimeJob"] = None):
        super().__init__()
        self.spec = spec
        self.result = None
        self._after = after          # the job to wait for: one evolve at a time

    def _run(self) -> None:
        if self._after is not None:
            self._after.join()
            self._after = None       # nothing to keep alive behind this job
        if self._cancel.is_set():
            self.error = "superseded"
            return
        try:
            self.result = self.spec.run()
        except ValueError as exc:    # the scene or a value refused: the message, on the page
            self.error = str(exc)
        except Exception as exc:     # noqa: BLE001 - anything else (a bug) named on the page, which lives on
            self.error = f"failed: {type(exc).__name__}: {str(exc)[:300]}"


def series(ds) -> Dict[str, np.ndarray]:
    """The index against revolutions (empty without a result)."""
    if ds is None:
        return {"revolution": np.array([]), "index": np.array([])}
    return {"revolution": np.asarray(ds["revolution"].values, float), "index": np.asarray(ds["index"].values, float)}


def marks(ds) -> Dict[str, list]:
    """The rise times evolve gives (t50, t63, t90, those that are finite), each with the index
    on the curve there (linear between output times) and a label."""
    out = {"t": [], "index": [], "label": []}
    if ds is None:
        return out
    s = series(ds)
    for k in RISE_TIMES:
        t = float(ds[k]) if k in ds else math.nan
        if math.isfinite(t):
            out["t"].append(t)
            out["index"].append(float(np.interp(t, s["revolution"], s["index"])))
            out["label"].append(f"{k} = {t:.3g}")
    return out


def steady_index(ds) -> float:
    """evolve's steady (fixed-point) index, NaN when the Dataset has none."""
    return float(ds["index_steady"]) if ds is not None and "index_steady" in ds else math.nan


@dataclass(frozen=True)
class TimeFrame:
    """The drum at one output time of a transient.

    ``revolution`` is the output time shown (the nearest to the one asked for), ``row`` its row
    in the Dataset, ``index`` evolve's index there, ``picture`` what DrumView draws.
    """

    revolution: float
    row: int
    index: float
    picture: PointResult


def bed_at(ds, row: int, x: np.ndarray) -> np.ndarray:
    """``phi_alpha`` of output ``row`` on the bed circles of labels ``x``.

    With cell edges (the thin-layer transient: ``x_edge``, ``phi_alpha`` the cell means over
    x dx, docs/evolve.md) each x gets its cell's value, what evolve computed, not an
    interpolation; otherwise (labels only: the thick transient's tube means at their labels)
    linear between the labels, and the end labels' values beyond them (the first and last
    tubes reach from their labels to the bed's ends).
    """
    phi = np.asarray(ds["phi_alpha"].values[row], float)
    x = np.asarray(x, float)
    if "x_edge" in ds.coords or "x_edge" in ds:
        edges = np.asarray(ds["x_edge"].values, float)
        cell = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, phi.size - 1)
        return phi[cell]
    labels = np.asarray(ds["x"].values, float)
    order = np.argsort(labels)
    return np.interp(x, labels[order], phi[order])


def frame(ds, steady: PointResult, revolution: float) -> TimeFrame:
    """The drum at the output time nearest ``revolution`` (clipped to the run).

    The picture is ``steady`` (the point's own result: its rings, chord, dead core) with each
    ring's composition replaced by the transient's at that time, on the ring's mid deposition
    point (as the steady picture takes solve's there, cross_section.section). Rings that the
    steady picture draws without a value (the thick scene's circles inside its flowing layer,
    not bed) stay without one, marked as there (``valid_ring`` False). The flowing layer is left
    undrawn (NaN): evolve reports the bed, not u_alpha along the chord at every time. The dead
    core stays at Phi, as in evolve.
    """
    t = np.asarray(ds["revolution"].values, float)
    row = int(np.argmin(np.abs(t - float(revolution))))
    index = float(ds["index"].values[row])
    sec = steady.section
    if sec is None:
        return TimeFrame(float(t[row]), row, index, steady)
    xm = 0.5 * (sec.x_edges[1:] + sec.x_edges[:-1])
    phi = np.where(np.isfinite(sec.phi_ring), bed_at(ds, row, xm), np.nan)
    shown = dataclasses.replace(sec, phi_ring=phi, valid_ring=np.isfinite(phi),
                                u_active=np.full_like(np.asarray(sec.u_active, float), np.nan))
    return TimeFrame(float(t[row]), row, index, dataclasses.replace(steady, section=shown))


def status_text(job: Optional[TimeJob]) -> str:
    """The tab's line: computing, the refusal, or the rise times, the steady index and evolve's message."""
    if job is None or not job.finished:
        return "computing..."
    if job.error or job.result is None:
        return f"drumseg.evolve: {job.error or 'no result'}"
    ds = job.result
    times = {k: float(ds[k]) if k in ds else math.nan for k in RISE_TIMES}
    reached = [f"{k} = {t:.4g}" for k, t in times.items() if math.isfinite(t)]
    missed = [k for k, t in times.items() if not math.isfinite(t)]
    rise = ([", ".join(reached) + " revolutions"] if reached else []) + ([", ".join(missed) + " not reached"]
                                                                       if missed else [])
    parts = [", ".join(rise), f"index after {job.spec.revolutions:g} revolutions {float(ds['index'].values[-1]):.6g}"]
    steady = steady_index(ds)
    if math.isfinite(steady):
        parts.append(f"steady index {steady:.6g}")
    message = str(ds.attrs.get("message", ""))
    ok = bool(ds.attrs.get("success", 1))
    if not message.startswith("success"):   # evolve's message, led by its outcome
        message = ("success" if ok else "failed") + (f": {message}" if message else "")
    parts.append(message)
    note = str(ds.attrs.get("t_note", ""))
    if note and note not in message:
        parts.append(note)
    return "; ".join(parts)


def frame_text(fr: TimeFrame) -> str:
    """The shown time and evolve's index there, every digit (repr): the page equals evolve exactly."""
    return f"revolution {fr.revolution!r}: index {fr.index!r}"
