"""The paper's printed closed forms, and the first-order solution that replaces two of them.

Chakraborty, Nott & Ravi Prakash print closed forms for their half-filled drum (u(0) = Phi,
profiles in the surface coordinate x in (-1, 1), t = -ln(1-x^2)). Three of them contradict
the model's own equations (MODEL.md section 6, "Errata in the printed paper"); the
reproduction draws them "as printed" beside the model so that a reader sees which is which:

==========================  ===========================================  ==========================
function                    what                                         MODEL.md
==========================  ===========================================  ==========================
:func:`pert6`               pert6 as printed (slightly different sizes,  section 6, erratum 4
                            very smooth grains g_c/g_a << 1)
:func:`pert11`              pert11 as printed (very rough, g_c/g_a >> 1) section 6, erratum 4
:func:`perc3_printed`       perc3 as printed, phi(u) with e^{+pu}        section 6, erratum 3
:func:`perc3_profile`       the half-fill profile perc3 gives            section 6, erratum 3
:func:`size_first_order`    first order in theta from (A) and (B) (the   section 5 (pred12-14)
                            curve the model tends to, replacing pert1)
:func:`curves`              the curves above that apply to one point,    -
                            for overlays (figures, ``drumseg explore``)
==========================  ===========================================  ==========================

Only :func:`perc3_profile` (and :func:`curves` through it) calls the solver: the printed perc3
is the model's percolation closure with p -> -p, so its profile is a model solve at -p.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Tuple

import numpy as np

__all__ = ["pert6", "pert11", "perc3_printed", "size_first_order", "perc3_profile", "Curve", "curves", "HALF_FILL_ONLY"]

#: Why :func:`curves` gives nothing away from half fill.
HALF_FILL_ONLY = "the paper's closed forms are for a half-filled drum (u(0) = Phi); none at this fill"


def pert6(x, theta: float, gc_over_ga: float, Phi: float) -> Tuple[np.ndarray, np.ndarray]:
    """The paper's pert6 as printed (very smooth grains), (u_alpha, phi_alpha).

    u = Phi + theta (g_c/g_a) Phi(1-Phi) ln(1-x^2), phi = Phi + theta (g_c/g_a) Phi(1-Phi) [1 + ln(1-x^2)].
    MODEL.md section 6, erratum 4: this does not follow from the model's equations (A), (B);
    it would need K0 < 0, i.e. F outside (0, 1).

    Parameters
    ----------
    x : array_like
        Points in (-1, 1).
    theta : float
        Size-difference parameter.
    gc_over_ga : float
        gamma_c / gamma_a (small for very smooth grains).
    Phi : float
        Mean number fraction of alpha.

    Returns
    -------
    (u_alpha, phi_alpha) : tuple of ndarray
    """
    x = np.asarray(x, float)
    L = np.log1p(-x * x)
    k = theta * gc_over_ga * Phi * (1.0 - Phi)
    return Phi + k * L, Phi + k * (1.0 + L)


def pert11(x, theta: float, Phi: float) -> Tuple[np.ndarray, np.ndarray]:
    """The paper's pert11 as printed (very rough grains), (u_alpha, phi_alpha).

    u = Phi - theta Phi(1-Phi) ln(1-x^2), phi = Phi - theta Phi(1-Phi) [1 + ln(1-x^2)].
    MODEL.md section 6, erratum 4: the model gives it only where K0 ~ g_c/g_a (large a).

    Parameters
    ----------
    x : array_like
        Points in (-1, 1).
    theta : float
        Size-difference parameter.
    Phi : float
        Mean number fraction of alpha.

    Returns
    -------
    (u_alpha, phi_alpha) : tuple of ndarray
    """
    x = np.asarray(x, float)
    L = np.log1p(-x * x)
    k = theta * Phi * (1.0 - Phi)
    return Phi - k * L, Phi - k * (1.0 + L)


def perc3_printed(u, p: float) -> np.ndarray:
    """The paper's perc3 as printed: phi = u / (u + (1-u) e^{+p u}) (MODEL.md section 6, erratum 3).

    It equals the model's percolation closure u e^{pu}/(u e^{pu} + 1 - u) (MODEL.md section 5)
    with p -> -p, so the printed profile is ``solve(Mixture.percolation(-p), ...)``.

    Parameters
    ----------
    u : array_like
        Number fraction of alpha in the active layer, in [0, 1].
    p : float
        Percolation exponent.

    Returns
    -------
    ndarray
        phi_alpha at the interface, as printed.
    """
    u = np.asarray(u, float)
    return u / (u + (1.0 - u) * np.exp(p * u))


def size_first_order(x, mixture, Phi: float) -> Tuple[np.ndarray, np.ndarray]:
    """First order in theta of the small-size scene, half-filled drum (MODEL.md section 5).

    From (A) and (B) linearised about u = phi = Phi (pred12-14): ``phi' - u' = -(g_a/g_c) K0 Phi(1-Phi)``
    with ``K0 = (a g_c - q)/(a g_a + q)``, ``q = 2x/(1-x^2)``, and ``du'/dt = u' - phi'``,
    ``u'(0) = 0``. The right-hand side does not involve u', so
    ``u'(x) = (g_a/g_c) Phi(1-Phi) J(x)``, ``J = int_0^x K0 q dx``, which is elementary:
    with A = a g_a, B = a g_c and r1,2 = (1 +- sqrt(1+A^2))/A the roots of A x^2 - 2x - A,

        J(x) = -t - (A+B)/sqrt(1+A^2) [r1 ln|1 - x/r1| - r2 ln|1 - x/r2|],   t = -ln(1-x^2).

    J diverges at x = r2 < 0 (erosion half, a g_a + q = 0: F -> 1), the first-order
    counterpart of the nonlinear closure losing its root; NaN is returned for x <= r2.
    MODEL.md section 6, erratum 4: this, not the printed pert1/pert6/pert11, is what the
    model's nonlinear solution converges to, as O(theta^2).

    Parameters
    ----------
    x : array_like
        Points in (-1, 1).
    mixture : Mixture
        A ``Mixture.size(theta, gamma_a, gamma_c)`` scene.
    Phi : float
        Mean number fraction of alpha.

    Returns
    -------
    (u_alpha, phi_alpha) : tuple of ndarray
        Phi + theta u', Phi + theta phi'.
    """
    if mixture.scene != "size":
        raise ValueError(f"size_first_order needs a Mixture.size(...) scene, got {mixture!r}")
    theta = mixture.params["theta"]
    g_a = mixture.gamma_a[0][0]
    g_c = mixture.gamma_c[0]
    A, B = mixture.a * g_a, mixture.a * g_c
    x = np.asarray(x, float)
    sq = math.sqrt(1.0 + A * A)
    r1, r2 = (1.0 + sq) / A, (1.0 - sq) / A
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -np.log1p(-x * x)
        J = -t - (A + B) / sq * (r1 * np.log(np.abs(1.0 - x / r1)) - r2 * np.log(np.abs(1.0 - x / r2)))
        q = 2.0 * x / (1.0 - x * x)
        K0 = (B - q) / (A + q)
    c = (g_a / g_c) * Phi * (1.0 - Phi)
    up = c * J
    php = up - c * K0
    bad = x <= r2
    up = np.where(bad, np.nan, up)
    php = np.where(bad, np.nan, php)
    return Phi + theta * up, Phi + theta * php


def perc3_profile(mixture, Phi: float, x):
    """The half-fill profile the printed perc3 gives (MODEL.md section 6, erratum 3).

    du/dt = u - phi_printed(u) in t = -ln(1-x^2), u(0) = Phi, with phi_printed of
    :func:`perc3_printed`: the model's percolation closure with p -> -p, so this is the
    model solved for the same coefficients at -p.

    Parameters
    ----------
    mixture : Mixture
        A percolation mixture (its p is reversed).
    Phi : float
        Mean number fraction of alpha.
    x : array_like
        Points in (-1, 1).

    Returns
    -------
    Solution
        ``u_alpha``, ``phi_alpha`` as printed (its metrics are those of the printed closure).
    """
    from .scenes import Drum, Mixture
    from .solution import solve

    reversed_p = Mixture(gamma_a=mixture.gamma_a, gamma_c=mixture.gamma_c, p=-mixture.p, a=mixture.a)
    return solve(reversed_p, Phi, drum=Drum(0.5), x=x)


@dataclass(frozen=True)
class Curve:
    """One reference curve at a point: u_alpha and phi_alpha against the given x.

    Attributes
    ----------
    name : str
        Short name ("pert6", "pert11", "perc3", "first order").
    label : str
        Legend text, saying whether it is printed or derived.
    u_alpha, phi_alpha : ndarray
        Number fractions of alpha at x (NaN where undefined).
    printed : bool
        True for the paper's formula as printed, False for the one derived from the model.
    """

    name: str
    label: str
    u_alpha: np.ndarray
    phi_alpha: np.ndarray
    printed: bool


def curves(mixture, Phi: float, fill: float, x) -> Tuple[List[Curve], str]:
    """The paper's closed forms that apply to one point, evaluated at x.

    Small size difference: the first-order solution (MODEL.md section 5) and the printed
    pert6 (gamma_c < gamma_a, the smooth limit) or pert11 (gamma_c >= gamma_a, the rough
    limit). Percolation: the profile the printed perc3 gives. The surface scene's pred8 is
    the model itself (no erratum), so no separate curve; likewise for identical grains.

    Parameters
    ----------
    mixture : Mixture
    Phi : float
        Mean number fraction of alpha.
    fill : float
        Filled fraction; the formulas are for fill = 1/2 only.
    x : array_like
        Points in (-1, 1).

    Returns
    -------
    (list of Curve, str)
        The curves, and a note saying why there are none (empty when there are some).
    """
    x = np.asarray(x, float)
    if fill != 0.5:
        return [], HALF_FILL_ONLY
    scene = mixture.scene
    if scene == "size":
        u1, p1 = size_first_order(x, mixture, Phi)
        out = [Curve("first order", "first order in theta (MODEL.md section 5)", u1, p1, False)]
        g_a, g_c, theta = mixture.gamma_a[0][0], mixture.gamma_c[0], mixture.params["theta"]
        if g_c < g_a:
            up, pp = pert6(x, theta, g_c / g_a, Phi)
            out.append(Curve("pert6", "pert6 as printed (erratum 4)", up, pp, True))
        else:
            up, pp = pert11(x, theta, Phi)
            out.append(Curve("pert11", "pert11 as printed (erratum 4)", up, pp, True))
        return out, ""
    if scene == "percolation":
        sol = perc3_profile(mixture, Phi, x)
        return [Curve("perc3", "perc3 as printed (erratum 3): e^{+pu}", sol.u_alpha, sol.phi_alpha, True)], ""
    if scene == "surface":
        return [], "the printed pred8 is the model's own closed form here (no erratum)"
    return [], f"the paper prints no closed form for the {scene} scene"
