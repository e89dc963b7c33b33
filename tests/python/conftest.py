"""Shared setup of the Python tests.

The independent references the physics tests compare drumseg against live in
:mod:`drumseg.references` (written from the paper's equations and MODEL.md with mpmath / numpy /
scipy only; nothing there calls drumseg's solver). Tests import them from there, e.g.
``from drumseg.references.pred8 import mp_surface_u``. The names below are the same functions,
kept importable from conftest for tests that have not moved their imports yet.
"""

from __future__ import annotations

from drumseg.references.closure import GeneralClosure  # noqa: F401
from drumseg.references.coordinates import mp_t_of_x, np_t_of_x  # noqa: F401
from drumseg.references.geometry import mp_beta, mp_geometry, mp_weight  # noqa: F401
from drumseg.references.percolation import perc_phi, perc_phi_scalar, perc_profile  # noqa: F401
from drumseg.references.pred8 import (DPS, mp_index_half_fill, mp_lnC1, mp_pred8_logit, mp_sigmoid,  # noqa: F401
                                      mp_surface_bed_integrals, mp_surface_phi, mp_surface_u, np_pred8_u,
                                      np_pred8_u_t, surface_shooting_reference)
