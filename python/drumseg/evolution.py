"""Time: :func:`evolve`, the approach of a drum's bed to its steady segregation, against revolutions.

For the paper's thin-layer scenes (identical, surface, size, percolation, general) the layer is
quasi-steady and the bed carries what was deposited on each circle for that circle's circulation
time (docs/evolve.md states what this reading of the model assumes); the core's ``thin_evolve``
runs it. For the thick-layer scene the core's ``thick_evolve`` (THICK_LAYER.md section 3) does.
"""

from __future__ import annotations

import math
from typing import Callable, Optional, Union

import numpy as np

from . import _core, checks
from .scenes import Drum, Mixture

__all__ = ["evolve", "bed_cells", "FRACTION_63"]

#: The "63 %" of a rise: 1 - 1/e, the fraction a first-order approach reaches after one time constant.
FRACTION_63 = 1.0 - math.exp(-1.0)


def bed_cells(drum: Drum = Drum(), cells: int = 200) -> dict:
    """The bed cells of the thin-layer transient: labels ``x``, edges ``x_edge``, bed ``area`` (L^2),
    ``flux`` (share of the layer's flux) and circulation time ``tau`` (1/omega) of each cell.

    A start profile ``phi0`` for :func:`evolve` is one value per cell, at these ``x``.
    """
    if not isinstance(drum, Drum):
        raise ValueError(f"drum must be a drumseg.Drum, got {type(drum).__name__}")
    cells = checks.integer(cells, "cells", minimum=2)
    return _core.thin_bed_cells(drum.fill, cells)


def _start_profile(phi0, Phi: Optional[float], cells: dict) -> tuple:
    """phi0 on the cells (None: uniform at Phi) and the drum's Phi (from phi0's bed when Phi is None)."""
    if phi0 is None:
        if Phi is None:
            raise ValueError("Phi must be given (in (0, 1), the drum's mean composition) when phi0 is not")
        return None, Phi
    x = np.asarray(cells["x"])
    if callable(phi0):
        values = np.asarray(phi0(x), dtype=np.float64)
    else:
        try:
            values = np.asarray(phi0, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"phi0 must be an array of {x.size} values in [0, 1] (one per bed cell, "
                             f"drumseg.evolution.bed_cells) or a function of x, got {phi0!r}") from None
    if values.ndim == 0:
        values = np.full(x.size, float(values))
    if values.shape != x.shape or not np.all((values >= 0) & (values <= 1)):
        raise ValueError(f"phi0 must hold {x.size} values in [0, 1] (one per bed cell, at "
                         f"drumseg.evolution.bed_cells(...)['x']), got shape {values.shape}")
    area = np.asarray(cells["area"])
    bed_mean = (float(area @ values) + (Phi if Phi is not None else 0.0) * cells["area_dead"]) \
        / (cells["area_circ"] + (cells["area_dead"] if Phi is not None else 0.0))
    if Phi is None:
        Phi = bed_mean
        if not 0 < Phi < 1:
            raise ValueError(f"phi0's bed mean must be in (0, 1) (the drum's Phi), got {Phi!r}")
    elif abs(bed_mean - Phi) > 1e-9:
        raise ValueError(f"phi0 holds a bed of mean {bed_mean:.12g} (dead core at Phi), not Phi = {Phi!r}: the "
                         f"transient conserves the inventory, so give a phi0 of mean Phi, or Phi=None")
    return values, Phi


def _thin(mixture: Mixture, Phi, drum: Drum, revolutions: float, phi0, n_out: int, rtol: float, cells: int,
          steps_per_revolution: float, method: str):
    import xarray as xr

    geometry = bed_cells(drum, cells)
    start, Phi = _start_profile(phi0, Phi, geometry)
    r = _core.thin_evolve(mixture.to_core(), Phi, drum.fill, revolutions, phi0=start, rtol=rtol, method=method,
                          cells=cells, steps_per_revolution=steps_per_revolution, n_out=n_out)
    scalar = {"t50": "revolutions to 50 % of the rise from the start to the steady index",
              "t63": "revolutions to 63 % (1 - 1/e) of the rise from the start to the steady index",
              "t90": "revolutions to 90 % of the rise from the start to the steady index",
              "index_steady": "the steady (fixed-point) index of the bed cells at the same inventory",
              "index_start": "index of the starting bed", "u0_steady": "u_alpha at x = 0 in the steady state"}
    data = {k: ((), float(r[k]), {"long_name": v, **({"note": r["t_note"]} if k.startswith("t") and r["t_note"]
                                                       and not np.isfinite(r[k]) else {})})
            for k, v in scalar.items()}
    # a failed run (status < 0) has no last step: its edge values are NaN, the Dataset says why (message)
    edges = {k: r[k] if np.size(r[k]) == np.size(r["x_edge"]) else np.full(np.size(r["x_edge"]), np.nan)
             for k in ("u_dep_edge", "u_ero_edge")}
    data.update({
        "index": ("revolution", r["index"], {"long_name": "intensity of segregation over the bed (cell means, "
                                             "dead core at Phi), MODEL.md section 7"}),
        "u0": ("revolution", r["u0"], {"long_name": "u_alpha at x = 0 over the step ending at this time"}),
        "phi_alpha": (("revolution", "x"), r["phi_alpha"], {"long_name": "bed composition: mean over each "
                                                            "cell's arc inside the bed (THICK_LAYER.md 5)"}),
        "phi_steady": ("x", r["phi_steady"], {"long_name": "the steady (fixed-point) bed composition"}),
        "cell_area": ("x", r["cell_area"], {"long_name": "bed area of the cell", "units": "L^2"}),
        "tau": ("x", r["tau"], {"long_name": "circulation time of the cell", "units": "1/omega"}),
        "u_deposition": ("edge", edges["u_dep_edge"], {"long_name": "last step: u_alpha at the cell edges, "
                                                    "deposition half"}),
        "u_erosion": ("edge", edges["u_ero_edge"], {"long_name": "last step: u_alpha at the cell edges, erosion half "
                                                "(fed by the bed)"}),
    })
    coords = {"revolution": ("revolution", r["revolution"], {"long_name": "t omega / (2 pi)"}),
              "x": ("x", r["x"], {"long_name": "bed circle label (cell of mean x^2)"}),
              "x_edge": ("edge", r["x_edge"], {"long_name": "cell edges"})}
    attrs = {"model": "thin layer, quasi-steady (docs/evolve.md)", "scene": mixture.scene,
             "mixture": repr(mixture), "Phi": Phi, "fill": drum.fill, "revolutions": revolutions, "rtol": rtol,
             "cells": cells, "step": r["step"], "steps": int(r["steps"]), "status": int(r["status"]),
             "success": int(bool(r["success"])), "message": r["message"], "t_note": r["t_note"],
             "inventory_error": r["inventory_error"], "deposition_solves": int(r["deposition_solves"]),
             "table_degree": int(r["table_degree"]), "nfev": int(r["nfev"])}
    return xr.Dataset(data, coords=coords, attrs=attrs)


#: rtol when none is given: the thin scenes' deposition-half ODE tolerance, and the thick transient's
#: local error per step (RMS over the layer's cells; a second-order method: the index's error over a
#: transient is about rtol / 10, docs/evolve.md "The thick layer's transient").
DEFAULT_RTOL = {"thin": 1e-8, "thick": 1e-3}


def _thick(mixture, Phi, drum: Drum, revolutions: float, phi0, n_out: int, rtol: float):
    """The thick-layer transient (THICK_LAYER.md section 3) of the core's thick_evolve."""
    import xarray as xr

    p = dict(getattr(mixture, "params", {}))
    missing = [k for k in ("eps", "Lambda", "Pe") if k not in p]
    if missing:
        raise ValueError(f"a thick-layer mixture needs {', '.join(missing)} (Mixture.thick(eps=, Lambda=, Pe=))")
    if Phi is None:
        raise ValueError("Phi must be given (in (0, 1), the drum's mean composition)")
    start = None
    if phi0 is not None:
        try:
            start = np.asarray(phi0, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"phi0 must be an array of real numbers (one per bed tube, nx / 2), got {phi0!r}") \
                from None
    r = _core.thick_evolve(p["eps"], p["Lambda"], p["Pe"], Phi, drum.fill, revolutions, n_out=n_out, rtol=rtol,
                           phi0=start)
    data = {
        "index": ("revolution", r["index"], {"long_name": "index over the bed (tube means, dead core at Phi), "
                                             "MODEL.md section 7"}),
        "index_drum": ("revolution", r["index_drum"], {"long_name": "index over the cross-section (layer "
                                                       "included)"}),
        "phi_alpha": (("revolution", "x"), r["phi_alpha"], {"long_name": "bed composition: each tube's mean "
                                                            "content, its circle's arc mean (THICK_LAYER.md 5)"}),
        "phi_steady": ("x", r["phi_steady"], {"long_name": "the steady bed of the same grid and inventory "
                                              "(thick_solve)"}),
        "index_steady": ((), float(r["index_steady"]), {"long_name": "the steady index (thick_solve, same grid)"}),
        "index_drum_steady": ((), float(r["index_drum_steady"]), {"long_name": "the steady index over the "
                                                                  "cross-section"}),
        "index_start": ((), float(r["index_start"]), {"long_name": "index of the starting bed"}),
        "tube_area": ("tube", r["tube_area"], {"long_name": "bed area of the tube", "units": "L^2"}),
        "tube_flux": ("tube", r["tube_flux"], {"long_name": "volume flux through the tube", "units": "L^2 omega"}),
        "tau": ("tube", r["tube_tau"], {"long_name": "transit time of the tube in the bed", "units": "1/omega"}),
    }
    coords = {"revolution": ("revolution", r["revolution"], {"long_name": "t omega / (2 pi)"}),
              "x": ("x", r["x"], {"long_name": "bed circle label (THICK_LAYER.md 5)"}),
              "tube_x1": ("tube", r["tube_x1"], {"long_name": "where the tube's circle meets the interface"})}
    if r["r_inner"].size:
        data["phi_inner"] = (("revolution", "r_inner"), r["phi_inner"],
                             {"long_name": "tubes wholly below the surface's level (fill > 1/2), by radius"})
        coords["r_inner"] = ("r_inner", r["r_inner"], {"long_name": "radius / L"})
    attrs = {"model": "thick layer, transient (THICK_LAYER.md 3; docs/evolve.md)", "scene": "thick",
             "mixture": repr(mixture), "Phi": Phi, "fill": drum.fill, "revolutions": revolutions, "rtol": rtol,
             "status": int(r["status"]), "success": int(bool(r["success"])), "message": r["message"],
             "inventory_error": float(r["inventory_error"]), "steady_status": int(r["steady_status"]),
             "nx": int(r["nx"]), "neta": int(r["neta"]), "steps": int(r["steps"]), "rejected": int(r["rejected"]),
             "factorizations": int(r["factorizations"]), "evaluations": int(r["evaluations"])}
    ds = xr.Dataset(data, coords=coords, attrs=attrs)
    return _with_rise_times(ds)


def _with_rise_times(ds):
    """t50, t63, t90 of the series against the steady index of the same grid (the fixed point the
    transient settles on; the last index when the steady solve failed)."""
    from .measurement.clock import rise_times

    steady = float(ds["index_steady"])
    plateau, what = (steady, "the steady index") if np.isfinite(steady) else \
        (float(ds["index"].values[-1]), "the last index: the steady solve failed")
    t = rise_times(ds["revolution"].values, ds["index"].values, plateau=plateau)
    for k in ("t50", "t63", "t90"):
        ds[k] = ((), t[k], {"long_name": f"revolutions to {k[1:]} % of the rise (plateau: {what})",
                            **({"note": t["note"]} if not np.isfinite(t[k]) else {})})
    ds.attrs["t_note"] = t["note"]
    return ds


def evolve(mixture: Mixture, Phi: Optional[float] = 0.5, drum: Drum = Drum(fill=0.5), revolutions: float = 10.0,
           *, phi0: Union[None, np.ndarray, Callable] = None, n_out: int = 101, rtol: Optional[float] = None,
           cells: int = 200, steps_per_revolution: float = 100.0, method: str = "auto"):
    """The bed's approach to steady segregation from a mixed (or given) start, against revolutions.

    Parameters
    ----------
    mixture : Mixture
        Any scene (``Mixture.surface(s=10)``, ...; the thick-layer scene runs the core's thick_evolve).
    Phi : float
        The drum's mean composition of alpha, in (0, 1). With ``phi0`` it may be None (taken from phi0).
    drum : Drum
        The filled fraction; each bed circle circulates for its arc angle / omega (pi / omega at half fill).
    revolutions : float
        Length of the run, in turns of the drum (> 0).
    phi0 : array or callable, optional
        The starting bed, one value per bed cell (:func:`bed_cells`), or a function of their ``x``;
        default: uniform at Phi. Its bed mean must equal Phi (the inventory is conserved). Thick
        layer: an array, one value per bed tube (nx / 2, ordered like the result's ``tube_x1``),
        whose area-weighted mean is Phi (the layer starts at Phi).
    n_out : int
        Output times, evenly spaced from 0 to ``revolutions``.
    rtol : float, optional
        Thin layer: the deposition half's ODE tolerance (the core's), default 1e-8. Thick layer: the
        local error per time step (RMS over the layer's cells), default 1e-3, in [1e-10, 0.1].
    cells : int
        Bed cells (thin layer): the profile's resolution; the index converges as cells^-2.
    steps_per_revolution : float
        Largest time step 2 pi / steps_per_revolution (smaller where a cell circulates faster).
    method : str
        The deposition half's path, as for :func:`drumseg.solve`.

    Returns
    -------
    xarray.Dataset
        Coordinate ``revolution`` (0 = the start), ``index`` against it, ``phi_alpha`` against
        (revolution, x); ``t50``, ``t63``, ``t90`` (NaN with a ``note`` when not reached), the steady
        state (``index_steady``, ``phi_steady``), attributes ``success``, ``message``, ``inventory_error``.
    """
    if not isinstance(drum, Drum):
        raise ValueError(f"drum must be a drumseg.Drum, got {type(drum).__name__}")
    if Phi is not None:
        Phi = checks.real(Phi, "Phi", "frac", "the drum's mean composition of alpha")
    revolutions = checks.real(revolutions, "revolutions", "pos", "length of the run in turns of the drum")
    n_out = checks.integer(n_out, "n_out", minimum=2)
    thick = getattr(mixture, "scene", None) == "thick"
    rtol = checks.rtol(DEFAULT_RTOL["thick" if thick else "thin"] if rtol is None else rtol)
    if thick:
        return _thick(mixture, Phi, drum, revolutions, phi0, n_out, rtol)
    if not isinstance(mixture, Mixture):
        raise ValueError(f"mixture must be a drumseg.Mixture, got {type(mixture).__name__}")
    cells = checks.integer(cells, "cells", minimum=2)
    steps_per_revolution = checks.real(steps_per_revolution, "steps_per_revolution", "pos",
                                       "time steps per revolution, >= 1")
    if steps_per_revolution < 1:
        raise ValueError(f"steps_per_revolution must be a finite number >= 1, got {steps_per_revolution!r}")
    if not isinstance(method, str):
        raise ValueError(f"method must be a string, got {method!r}")
    return _thin(mixture, Phi, drum, revolutions, phi0, n_out, rtol, cells, steps_per_revolution, method)
