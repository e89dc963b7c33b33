"""Shared setup of the Python tests.

The independent references the physics tests compare drumseg against live in
:mod:`drumseg.references` (written from the paper's equations and MODEL.md with mpmath / numpy /
scipy only; nothing there calls drumseg's solver). Tests import them from there, e.g.
``from drumseg.references.pred8 import mp_surface_u``, never from conftest or another test module.
"""
