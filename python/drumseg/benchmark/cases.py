"""The benchmark's cases: a registry scene at one parameter point, the charge Phi and the fill.

Every scene fact (parameters, the map to e16's coefficients) comes from :mod:`drumseg.registry`;
a case only names the point, the profile points x where errors are measured and the methods
worth timing there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Dict, Optional

import numpy as np

from .. import _core, registry
from ..references.closure import MixtureClosure
from ..scenes import Drum, Mixture

__all__ = ["METHODS", "ODE_METHODS", "RTOLS_FULL", "RTOLS_QUICK", "BASELINES_FULL", "BASELINES_QUICK",
           "TARGET_ERROR", "X_DEP", "X_ERO_ASYM", "Case", "CASES", "STIFF_CASES", "ALL_CASES"]

METHODS = ("closed-form", "rk8pd", "rkck", "rkf45", "rk4imp", "msbdf")
ODE_METHODS = ("rk8pd", "rkck", "rkf45", "rk4imp", "msbdf")
RTOLS_FULL = tuple(10.0 ** -k for k in range(4, 13))
RTOLS_QUICK = (1e-4, 1e-6, 1e-8, 1e-10, 1e-12)
BASELINES_FULL = ("RK45", "DOP853", "LSODA")
BASELINES_QUICK = ("RK45", "DOP853", "LSODA")
TARGET_ERROR = 1e-8

# Profile points: both halves. The erosion half of asymmetric scenes loses its closure root
# near x = -(sqrt(2) - 1) (MODEL.md section 2, validity band), so there only |x| <= 0.35.
X_DEP = (0.05, 0.2, 0.4, 0.6, 0.8, 0.9, 0.97, 0.99, 0.999, 0.99999)
X_ERO_ASYM = (-0.05, -0.1, -0.2, -0.3, -0.35)


@dataclass(frozen=True)
class Case:
    """One measured configuration: registry scene ``scene`` at ``params``, charge Phi, fill."""

    name: str
    scene: str
    params: Dict[str, float] = field(default_factory=dict)
    Phi: float = 0.3
    fill: float = 0.5
    label: str = ""
    stiff: bool = False             # a stiff extreme (for the auto rule)
    methods: tuple = METHODS        # the drumseg methods worth measuring here
    baselines: Optional[tuple] = None   # override of the baseline variants

    @cached_property
    def mixture(self) -> Mixture:
        return Mixture.from_scene(self.scene, **self.params)

    @cached_property
    def drum(self) -> Drum:
        return Drum(self.fill)

    @cached_property
    def coefficients(self) -> _core.Mixture:
        """The e16 coefficients (attributes g_aa, g_ab, g_ba, g_bb, c_a, c_b, p, a)."""
        return self.mixture.to_core()

    @property
    def closure(self) -> MixtureClosure:
        """The independent reference closure of this mixture (drumseg.references)."""
        c = self.coefficients
        return MixtureClosure.of(c.g_aa, c.g_ab, c.g_ba, c.g_bb, c.c_a, c.c_b, c.p, c.a)

    @property
    def symmetric(self) -> bool:
        """Equal amplification: phi does not depend on x, the profile is even in x."""
        return self.mixture.equal_amplification

    @property
    def closed_form(self) -> bool:
        """The surface scene's closed form (pred8) holds: equal amplification and p = 0."""
        return self.symmetric and self.mixture.p == 0.0

    def x_points(self) -> np.ndarray:
        ero = tuple(-x for x in X_DEP) if self.symmetric else X_ERO_ASYM
        return np.array(sorted(ero) + list(X_DEP))

    def columns(self, n: int) -> Dict[str, np.ndarray]:
        """The columns of ``_core.solve_batch`` for n identical points (the registry's map)."""
        sc = registry.scene(self.scene)
        return sc.core_columns(sc.check({**self.params, "Phi": self.Phi, "fill": self.fill}), n)


def _general(g, c, p):
    """Parameters of the registry's general scene: g = ((g_aa, g_ab), (g_ba, g_bb)), c = (c_a, c_b)."""
    (g_aa, g_ab), (g_ba, g_bb) = g
    return dict(g_aa=g_aa, g_ab=g_ab, g_ba=g_ba, g_bb=g_bb, c_a=c[0], c_b=c[1], p=p)


CASES: Dict[str, Case] = {c.name: c for c in [
    Case("surface", "surface", {"s": 10}, label="surface s=10, Phi=0.3"),
    Case("percolation", "percolation", {"p": 2}, label="percolation p=2, Phi=0.3"),
    Case("size", "size", {"theta": 0.1}, label="size theta=0.1, Phi=0.3"),
    Case("general", "general", _general(((1, 1.3), (0.8, 1.1)), (1.5, 1), 0.5),
         label="general g=((1,1.3),(0.8,1.1)), c=(1.5,1), p=0.5, Phi=0.3"),
    Case("surface-fill0.15", "surface", {"s": 10}, fill=0.15, label="surface s=10, Phi=0.3, fill 0.15"),
    Case("percolation-fill0.15", "percolation", {"p": 2}, fill=0.15, label="percolation p=2, Phi=0.3, fill 0.15"),
]}


def _interior(name, log_cb, p, label):
    # A stable interior fixed point u* of u = phi(u) (c_a e^{p u*} = c_b) with relaxation rate
    # lam = p u*(1-u*): the trajectory sits on it up to the wall, so an explicit stepper pays
    # ~lam T steps. Stress tests of the stiffness switch (capture ratios e^35 ... e^700 are
    # not physical; they isolate the mechanism).
    return Case(name, "general", _general(((1, 1), (1, 1)), (1.0, math.exp(log_cb)), p), stiff=True,
                methods=ODE_METHODS, label=label)


# Stiff extremes, for the rule of method="auto" (ODE steppers only; explicit ones that cannot
# finish within the core's step limit are recorded as failures).
STIFF_CASES: Dict[str, Case] = {c.name: c for c in [
    Case("surface-s1e3-ode", "surface", {"s": 1e3}, label="surface s=1e3 via ODE", stiff=True, methods=ODE_METHODS),
    Case("surface-s1e6-ode", "surface", {"s": 1e6}, label="surface s=1e6 via ODE", stiff=True,
         methods=("rk4imp", "msbdf", "rk8pd")),
    Case("surface-s100-ode", "surface", {"s": 100}, label="surface s=100 via ODE", stiff=True, methods=ODE_METHODS),
    Case("percolation-p50", "percolation", {"p": 50}, label="percolation p=50", stiff=True, methods=ODE_METHODS),
    Case("percolation-p700", "percolation", {"p": 700}, label="percolation p=700", stiff=True, methods=ODE_METHODS),
    _interior("interior-lam33", 35.0, 700, "interior fixed point u*=0.05, lam=33 (p=700, c_b=e^35)"),
    _interior("interior-lam60", 66.0, 700, "interior fixed point u*=0.094, lam=60 (p=700, c_b=e^66)"),
    _interior("interior-lam112", 140.0, 700, "interior fixed point u*=0.2, lam=112 (p=700, c_b=e^140)"),
    _interior("interior-lam455", 700.0, 2000, "interior fixed point u*=0.35, lam=455 (p=2000, c_b=e^700)"),
]}
ALL_CASES: Dict[str, Case] = {**CASES, **STIFF_CASES}
