"""Fits of the model to measurements: ``fit`` one scene, ``compare`` several.

``fit(data, scene, free=..., fixed=..., **start) -> FitResult`` (weighted least squares through
scipy's least_squares, every Jacobian one batch of model points); ``compare(data, scenes)``
ranks scenes fitted to the same data by AIC (or BIC, chi2). See docs/fit.md.
"""

from .data import FitData, fit_data
from .engine import fit
from .ranking import Comparison, compare
from .result import FitResult

__all__ = ["fit", "FitResult", "compare", "Comparison", "FitData", "fit_data"]
