"""``drumseg explore``: a local web page with sliders that shows the model move.

The computation is separate from the widgets: :mod:`~drumseg.explorer.state` (a point, its
solution, exports, the measured profile), :mod:`~drumseg.explorer.mapjob` (the map in a
thread), :mod:`~drumseg.explorer.timejob` (``drumseg.evolve`` in a thread, the drum at a
revolution), :mod:`~drumseg.explorer.fitjob` (``drumseg.fit``), :mod:`~drumseg.explorer.shapes`
(the pictures as numbers) and :mod:`~drumseg.explorer.picture` (the PNG export) need no Panel;
:mod:`~drumseg.explorer.views` (bokeh figures) and :mod:`~drumseg.explorer.app` (Panel, the
optional extra ``drumseg[app]``) draw them. See docs/explore.md.
"""

__all__ = ["serve"]


def serve(port: int = 5006, show: bool = True, threaded: bool = False, scene: str = "surface"):
    """Serve the page on 127.0.0.1 (see :func:`drumseg.explorer.app.serve`); needs ``drumseg[app]``."""
    from ..cli.common import need

    need("panel", "app", "drumseg explore")
    from .app import serve as _serve

    return _serve(port=port, show=show, threaded=threaded, scene=scene)
