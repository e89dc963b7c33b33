"""The page's bokeh figures: the drum cross-section, the u and phi profiles, the map, the index in time.

Each figure keeps its ColumnDataSources; ``update(result)`` replaces their data with
:mod:`drumseg.explorer.shapes` of a new point, so a slider move only sends numbers.
"""

from __future__ import annotations

import numpy as np
from bokeh.models import ColorBar, ColumnDataSource, HoverTool, Legend, LinearColorMapper, Range1d
from bokeh.palettes import Viridis256
from bokeh.plotting import figure

from . import shapes, timejob
from .state import PointResult

__all__ = ["DrumView", "ProfileView", "MapView", "TimeView", "colour_mapper"]

_NAN_GREY = "#cccccc"
_BAND_GREY = "#b8b8b8"


def colour_mapper() -> LinearColorMapper:
    """Number fraction of alpha on [0, 1] (viridis, as the figures), grey where undefined."""
    return LinearColorMapper(palette=Viridis256, low=0.0, high=1.0, nan_color=_NAN_GREY)


def _same(a, b) -> bool:
    """Equal columns (lists or arrays, NaN equal to NaN)."""
    try:
        return len(a) == len(b) and all(np.array_equal(np.asarray(u, float), np.asarray(v, float), equal_nan=True)
                                        if not isinstance(u, str) else u == v for u, v in zip(a, b))
    except (TypeError, ValueError):
        return False


def _replace(source: ColumnDataSource, data: dict) -> None:
    """source.data = data, unless nothing changed (every assignment makes the browser redraw the figure)."""
    old = source.data
    if set(old) == set(data) and all(_same(old[k], data[k]) for k in data):
        return
    source.data = data


class DrumView:
    """The cross-section coloured by bed composition per streamline, with the flowing layer,
    the dead core (dashed outline) and the validity band (hatched)."""

    #: The point tab's title; the time tab's drum names its own (its colours are of one revolution).
    TITLE = "bed phi_alpha by streamline, flowing layer u_alpha"

    def __init__(self, name: str = "drum_figure", title: str = TITLE):
        self.mapper = colour_mapper()
        self._key = None  # geometry of the outlines on the page (shapes.geometry_key)
        self.bed = ColumnDataSource(dict(shapes.EMPTY_PATCHES))
        self.band = ColumnDataSource({"xs": [], "ys": []})
        self.core = ColumnDataSource(dict(shapes.EMPTY_PATCHES))
        self.core_edge = ColumnDataSource({"x": [], "y": []})
        self.layer = ColumnDataSource(dict(shapes.EMPTY_PATCHES))
        self.wall = ColumnDataSource({"x": [], "y": []})
        self.chord = ColumnDataSource({"x": [], "y": []})
        # equal frame width and height over equal ranges: circles stay circles
        # (the wall's radius 1/sin(beta) stays below 1.4 for fill in [0.05, 0.95])
        f = figure(frame_width=340, frame_height=340, tools="pan,wheel_zoom,reset,save", title=title,
                   x_range=Range1d(-1.6, 1.6), y_range=Range1d(-1.6, 1.6), name=name)
        f.add_layout(Legend(label_text_font_size="8pt"), "below")
        f.grid.visible = False
        fill = {"field": "value", "transform": self.mapper}
        # no strokes and few hatched polygons: what a browser paints slowly (a move is one paint)
        f.patches("xs", "ys", source=self.bed, fill_color=fill, line_color=None, legend_label="bed")
        f.patches("xs", "ys", source=self.band, fill_alpha=0.0, line_color=None, hatch_pattern="/",
                  hatch_color="black", hatch_alpha=0.45, hatch_scale=8,
                  legend_label="deposited outside the validity band (hatched)")
        f.patches("xs", "ys", source=self.core, fill_color=fill, line_color=fill,
                  legend_label="dead core (kept at Phi)")
        f.line("x", "y", source=self.core_edge, color="black", line_dash="dashed", line_width=1)
        f.patches("xs", "ys", source=self.layer, fill_color=fill, line_color=None,
                  legend_label="flowing layer (exaggerated)")
        f.line("x", "y", source=self.wall, color="black", line_width=2)
        f.line("x", "y", source=self.chord, color="black", line_width=1)
        f.add_layout(ColorBar(color_mapper=self.mapper, title="phi_alpha, u_alpha", width=10), "right")
        self.figure = f

    def update(self, result: PointResult) -> None:
        key = shapes.geometry_key(result)
        if key is not None and key == self._key:
            # same fill: the outlines stay, only the colours (and the band) move (a small message)
            n = result.section.resolution
            self.bed.patch({"value": [(slice(0, n), shapes.bed_values(result))]})
            _replace(self.band, shapes.validity_band(result))
            _replace(self.core, shapes.dead_core(result))
            _replace(self.core_edge, shapes.dead_core_edge(result))
            m = len(result.section.u_active)
            self.layer.patch({"value": [(slice(0, m), [float(v) for v in result.section.u_active])]})
            return
        self._key = key
        self.bed.data = shapes.bed(result)
        self.band.data = shapes.validity_band(result)
        self.core.data = shapes.dead_core(result)
        self.core_edge.data = shapes.dead_core_edge(result)
        self.layer.data = shapes.flowing_layer(result)
        lines = shapes.outline(result)
        self.wall.data = lines["wall"]
        self.chord.data = lines["chord"]


class ProfileView:
    """u_alpha or phi_alpha against x, the validity band shaded, the printed formulas (toggle),
    and (phi only) a measured profile with error bars."""

    def __init__(self, quantity: str):
        self.quantity = quantity
        self.line = ColumnDataSource({"x": [], "y": []})
        self.band = ColumnDataSource({"left": [], "right": [], "bottom": [], "top": []})
        self.printed = ColumnDataSource({"xs": [], "ys": [], "label": []})
        self.derived = ColumnDataSource({"xs": [], "ys": [], "label": []})
        self.measured = ColumnDataSource({"x": [], "phi_alpha": [], "lo": [], "hi": []})
        title = ("u_alpha in the flowing layer" if quantity == "u_alpha"
                 else "phi_alpha at the interface")
        # legend below in two columns, toolbar above: the figure is ~400 pixels wide, so the page
        # fits a 1280-pixel window
        f = figure(frame_width=330, frame_height=190, x_range=Range1d(-1.0, 1.0), y_range=Range1d(-0.02, 1.02),
                   tools="pan,wheel_zoom,reset,save", title=title, name=f"{quantity}_figure",
                   toolbar_location="above")
        f.add_layout(Legend(label_text_font_size="8pt", ncols=2, padding=2, spacing=0, margin=4), "below")
        f.xaxis.axis_label = "x (-1 upper end, x > 0 deposition)"
        f.yaxis.axis_label = quantity
        f.quad(left="left", right="right", bottom="bottom", top="top", source=self.band, fill_color=_BAND_GREY,
               fill_alpha=0.45, line_color=None, legend_label="outside validity band")
        f.line("x", "y", source=self.line, line_width=2, legend_label="model")
        self.printed_renderer = f.multi_line("xs", "ys", source=self.printed, line_dash="dashed", color="#d62728",
                                             line_width=1.5, legend_label="as printed (toggle)")
        self.derived_renderer = f.multi_line("xs", "ys", source=self.derived, line_dash="dotted", color="#d62728",
                                             line_width=1.5, legend_label="first order (toggle)")
        self.printed_renderer.visible = self.derived_renderer.visible = False
        if quantity == "phi_alpha":
            f.segment("x", "lo", "x", "hi", source=self.measured, color="black")
            f.scatter("x", "phi_alpha", source=self.measured, color="black", size=5, legend_label="measured")
        f.add_tools(HoverTool(tooltips=[("x", "@x{0.000}"), (quantity, "@y{0.0000}")], renderers=[f.renderers[1]]))
        f.legend.click_policy = "hide"
        self.figure = f

    def update(self, result: PointResult) -> None:
        prof = shapes.profiles(result)
        self.line.data = {"x": prof["x"], "y": prof[self.quantity]}
        _replace(self.band, shapes.band(result))
        _replace(self.printed, shapes.printed_curves(result, self.quantity, printed=True))
        _replace(self.derived, shapes.printed_curves(result, self.quantity, printed=False))

    def show_printed(self, on: bool) -> None:
        self.printed_renderer.visible = self.derived_renderer.visible = bool(on)

    def show_measured(self, ds) -> None:
        self.measured.data = shapes.measured(ds)


class MapView:
    """The index over two parameters (an image), the current point marked; a tap picks a point."""

    def __init__(self):
        self.mapper = colour_mapper()
        self.image = ColumnDataSource({"image": [], "x": [], "y": [], "dw": [], "dh": []})
        self.marker = ColumnDataSource({"x": [], "y": []})
        f = figure(width=560, height=480, tools="tap,pan,wheel_zoom,reset,save", name="map_figure",
                   title="segregation index (click to move there)", x_range=Range1d(0.0, 1.0),
                   y_range=Range1d(0.0, 1.0))
        f.image("image", x="x", y="y", dw="dw", dh="dh", source=self.image, color_mapper=self.mapper)
        f.scatter("x", "y", source=self.marker, marker="x", size=16, line_width=3, color="red")
        f.add_layout(ColorBar(color_mapper=self.mapper, title="index", width=10), "right")
        self.figure = f

    def show(self, x: np.ndarray, y: np.ndarray, index: np.ndarray, xname: str, yname: str) -> None:
        """Draw ``index`` (len(y), len(x)) on cells centred at x, y."""
        dx = (x[-1] - x[0]) / max(x.size - 1, 1)
        dy = (y[-1] - y[0]) / max(y.size - 1, 1)
        self.image.data = {"image": [np.array(index, float)], "x": [x[0] - dx / 2], "y": [y[0] - dy / 2],
                           "dw": [x[-1] - x[0] + dx], "dh": [y[-1] - y[0] + dy]}
        self.figure.x_range.start, self.figure.x_range.end = x[0] - dx / 2, x[-1] + dx / 2
        self.figure.y_range.start, self.figure.y_range.end = y[0] - dy / 2, y[-1] + dy / 2
        self.figure.xaxis.axis_label = xname
        self.figure.yaxis.axis_label = yname

    def clear(self) -> None:
        """No map (a scene switch: the old scene's map must not stay on screen)."""
        self.image.data = {"image": [], "x": [], "y": [], "dw": [], "dh": []}
        self.marker.data = {"x": [], "y": []}
        self.figure.xaxis.axis_label = self.figure.yaxis.axis_label = ""

    def mark(self, x: float, y: float) -> None:
        self.marker.data = {"x": [x], "y": [y]}


class TimeView:
    """The index against revolutions (drumseg.evolve from the uniform start), the steady index
    dashed, the rise times t50/t63/t90 marked, the picture slider's revolution as a red dot.

    Renderers in this order (the browser tests read them by number): 0 the index, 1 the steady
    index, 2 the rise times' drop lines, 3 their dots, 4 their labels, 5 the slider's dot.
    """

    def __init__(self):
        self.line = ColumnDataSource({"revolution": [], "index": []})
        self.steady = ColumnDataSource({"x": [], "y": []})
        self.rise = ColumnDataSource({"t": [], "index": [], "zero": [], "label": []})
        self.at = ColumnDataSource({"revolution": [], "index": []})
        f = figure(frame_width=330, frame_height=230, tools="pan,wheel_zoom,reset,save", name="time_figure",
                   title="segregation index from a mixed start", toolbar_location="above")
        f.add_layout(Legend(label_text_font_size="8pt", ncols=2, padding=2, spacing=0, margin=4), "below")
        f.xaxis.axis_label = "revolutions"
        f.yaxis.axis_label = "index"
        f.line("revolution", "index", source=self.line, line_width=2, legend_label="drumseg.evolve")
        f.line("x", "y", source=self.steady, line_dash="dashed", color="black", legend_label="steady")
        f.segment("t", "zero", "t", "index", source=self.rise, color="#d62728", line_dash="dotted")
        f.scatter("t", "index", source=self.rise, color="#d62728", size=6, legend_label="t50, t63, t90")
        f.text("t", "index", text="label", source=self.rise, text_font_size="8pt", x_offset=4, y_offset=-2)
        f.scatter("revolution", "index", source=self.at, color="red", size=10, marker="circle",
                  legend_label="the drum's revolution")
        f.add_tools(HoverTool(tooltips=[("revolution", "@revolution{0.00}"), ("index", "@index{0.0000}")],
                              renderers=[f.renderers[0]]))
        self.figure = f

    def show(self, ds) -> None:
        """Draw a transient (``None``: clear)."""
        s = timejob.series(ds)
        self.line.data = {"revolution": s["revolution"], "index": s["index"]}
        steady = timejob.steady_index(ds)
        self.steady.data = ({"x": [s["revolution"][0], s["revolution"][-1]], "y": [steady, steady]}
                            if np.isfinite(steady) and s["revolution"].size else {"x": [], "y": []})
        m = timejob.marks(ds)
        self.rise.data = {"t": m["t"], "index": m["index"], "zero": [0.0] * len(m["t"]), "label": m["label"]}
        if ds is None:
            self.at.data = {"revolution": [], "index": []}

    def mark(self, fr) -> None:
        """The picture slider's revolution on the curve (``None``: no dot)."""
        self.at.data = {"revolution": [], "index": []} if fr is None else {"revolution": [fr.revolution],
                                                                            "index": [fr.index]}
