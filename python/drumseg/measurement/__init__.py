"""Measured grains -> the model's profile: readers, the particle container and :func:`measure`.

``drumseg.measure`` (this package's :func:`measure`) takes particle snapshots of a rotating
drum and returns the bed composition phi_alpha(x) on the model's streamlines with block
errors, the metrics of ``drumseg.solve``, and the geometry (docs/measure.md).
"""

from .pipeline import measure
from .plot import plot_cross_section, plot_index_series, plot_profile
from .readers import read_csv, read_lammps, read_vtu
from .snapshots import Snapshot, Snapshots
from .synthetic import sample_drum

__all__ = ["measure", "read_lammps", "read_csv", "read_vtu", "Snapshot", "Snapshots", "plot_profile",
           "plot_index_series", "plot_cross_section", "sample_drum"]
