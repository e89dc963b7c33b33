"""Synthetic drums: grains sampled from a KNOWN bed profile, to test :func:`drumseg.measure`.

The sampler is deliberately simple, so that what a measurement should find is known in
closed form or by quadrature: grain centres are uniform in the charge (a grain of radius
r_g inside r <= R - r_g: no centre nearer the wall than its radius, below the surface line);
a grain deeper than the flowing layer ``delta(s) = layer_depth sqrt(1 - (s/L)^2)`` is in the
bed, is of species alpha with the probability that makes the local ``fraction`` of alpha equal ``phi_alpha(x(r))``
(x = sqrt(rho^2 - cot^2 beta), MODEL.md section 4; the dead core, r < |d|, at
``core_phi``) and moves in solid-body rotation; a grain in the layer is alpha with
probability ``layer_phi`` and flows downslope at ``surface_speed (1 - depth / delta)``.
Grains whose top would stick out of the surface are dropped. For area and volume fractions
the bed's solids are uniform, as in a packing: its centres are thinned to the number density
the local composition has (:func:`solids_acceptance`), so that a bin's measured fraction is the
bed-area mean of phi_alpha that ``drumseg.fit`` models (with uniform centres instead, the
density of solids would follow the composition, by up to the size ratio). Velocities get
Gaussian noise. Each snapshot is an independent draw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional, Tuple

import numpy as np

from .snapshots import Snapshot, Snapshots

__all__ = ["sample_drum", "fill_to_offset", "alpha_probability", "solids_acceptance", "model_profile", "ar1_noise"]


def fill_to_offset(fill: float, drum_radius: float) -> float:
    """Distance d of the chord below the centre for a filled fraction (f = (beta - sin b cos b)/pi)."""
    if not 0 < fill < 1:
        raise ValueError(f"fill must be in (0, 1), got {fill}")
    lo, hi = 0.0, math.pi
    for _ in range(100):  # bisection on beta: f(beta) is increasing
        mid = 0.5 * (lo + hi)
        if (mid - math.sin(mid) * math.cos(mid)) / math.pi < fill:
            lo = mid
        else:
            hi = mid
    return drum_radius * math.cos(0.5 * (lo + hi))


def alpha_probability(phi, size_a: float, size_b: float):
    """Per-grain probability of alpha that makes the local fraction (weights size_a, size_b) equal phi."""
    phi = np.asarray(phi, dtype=np.float64)
    return (phi / size_a) / (phi / size_a + (1.0 - phi) / size_b)


def solids_acceptance(phi, size_a: float, size_b: float):
    """The share of uniformly drawn centres to keep so that the bed's solid measure (area or
    volume) per unit area is the same at every composition phi: the number density of a bed of
    local fraction phi is proportional to phi / size_a + (1 - phi) / size_b (a bed of small
    grains holds more of them), here normalised by its largest value."""
    phi = np.asarray(phi, dtype=np.float64)
    return (phi / size_a + (1.0 - phi) / size_b) / max(1.0 / size_a, 1.0 / size_b)


def sample_drum(phi_alpha: Callable[[np.ndarray], np.ndarray], *, fill: float = 0.5, drum_radius: float = 40.0,
                surface_angle: float = 25.0, n_grains: int = 3000, n_snapshots: int = 10,
                radii: Tuple[float, float] = (0.5, 1.0), types: Tuple[int, int] = (1, 2), fraction: str = "number",
                layer_depth: float = 8.0, layer_phi: float = 0.5, core_phi: Optional[float] = None,
                omega: float = 0.01, surface_speed: Optional[float] = None, velocity_noise: float = 0.1,
                rotation: str = "ccw", centre: Tuple[float, float] = (0.0, 0.0), s_shape: float = 0.0,
                dimension: int = 2, axial_length: float = 10.0, velocities: bool = True,
                seed=None) -> Snapshots:
    """Snapshots of a drum whose bed holds the profile ``phi_alpha(x)`` (see the module docstring).

    Parameters
    ----------
    phi_alpha : callable
        Bed fraction of alpha (in the measure ``fraction``) against x in [0, 1].
    fill, drum_radius, surface_angle :
        The geometry (surface angle in degrees, rising in the direction the bed turns to).
    n_grains : int
        Grain centres drawn per snapshot before those sticking out of the surface are dropped.
    radii : (r_alpha, r_beta)
    types : (type_alpha, type_beta)
    fraction : "number", "area" or "volume"
    layer_depth : float
        Flowing-layer thickness at mid-chord.
    layer_phi, core_phi : float
        Per-grain alpha probability in the flowing layer; bed fraction in the dead core
        (default ``phi_alpha(0)``).
    omega, surface_speed, velocity_noise :
        Drum angular speed; the layer's surface speed (default 2 omega R); the velocity
        noise's standard deviation in units of omega R.
    rotation : "ccw" or "cw"
    s_shape : float
        Bends the surface's ends (beyond 50 % of the half-chord) towards the horizontal by
        ``s_shape L (|s|/L - 0.5)^2``: an S-shaped surface.
    dimension : 2 or 3
        3: grains get z uniform in [0, axial_length) (drum axis along z).
    velocities : bool
        Include velocity columns.
    seed : int or numpy Generator

    Returns
    -------
    Snapshots
    """
    rng = np.random.default_rng(seed)
    drum = _Drum.of(phi_alpha, fill, drum_radius, surface_angle, radii, fraction, layer_depth, omega,
                    surface_speed, core_phi, s_shape)
    frames = []
    for k in range(n_snapshots):
        h, u = _centres(drum, n_grains, rng)
        g = _grains(drum, h, u, layer_phi, rng)
        vh, vu = _velocities(drum, g, velocity_noise, rng)
        h = g["h"]
        if rotation == "cw":
            h, vh = -h, -vh
        cols = {"x": h + centre[0], "y": g["u"] + centre[1], "type": np.where(g["is_a"], types[0], types[1]),
                "radius": g["rad"], "id": np.arange(h.size)}
        if velocities:
            cols.update(vx=vh, vy=vu)
        if dimension == 3:
            cols["z"] = axial_length * rng.random(h.size)
            if velocities:
                cols["vz"] = 0.01 * omega * drum.R * rng.standard_normal(h.size)
        frames.append(Snapshot.checked(k, **cols, k=k))
    return Snapshots(frames, source=f"sample_drum(fill={fill}, angle={surface_angle}, seed={seed})")


@dataclass(frozen=True)
class _Drum:
    """The sampled drum's geometry and profile (ccw frame, centre at the origin)."""

    phi_alpha: Callable[[np.ndarray], np.ndarray]
    R: float
    d: float        # surface line's distance below the centre
    L: float        # half-chord
    th: float       # surface angle (rad)
    radii: Tuple[float, float]
    size: Tuple[float, float]  # the weight of one grain of each species in the measure
    layer_depth: float
    omega: float
    U: float        # the layer's surface speed
    core: float     # bed fraction in the dead core
    s_shape: float

    @classmethod
    def of(cls, phi_alpha, fill, drum_radius, surface_angle, radii, fraction, layer_depth, omega, surface_speed,
           core_phi, s_shape) -> "_Drum":
        R = float(drum_radius)
        d = fill_to_offset(fill, R)
        size = {"number": (1.0, 1.0), "area": (radii[0] ** 2, radii[1] ** 2),
                "volume": (radii[0] ** 3, radii[1] ** 3)}[fraction]
        U = 2.0 * omega * R if surface_speed is None else surface_speed
        core = float(phi_alpha(np.array([0.0]))[0]) if core_phi is None else core_phi
        return cls(phi_alpha, R, d, math.sqrt(R * R - d * d), math.radians(surface_angle), tuple(radii), size,
                   layer_depth, omega, U, core, s_shape)

    def along(self, h, u):
        """(s along the surface line, depth below it, the S-shape's bend at s)."""
        th = self.th
        s = h * math.cos(th) + u * math.sin(th)
        depth = -(-h * math.sin(th) + u * math.cos(th)) - self.d
        bend = self.s_shape * self.L * np.sign(s) * np.clip(np.abs(s) / self.L - 0.5, 0, None) ** 2
        return s, depth, bend


def _centres(drum: _Drum, n_grains: int, rng):
    """n_grains centres uniform in the disc r < R - r_min, below the (S-shaped) surface (rejection);
    :func:`_grains` drops those nearer the wall than their own radius."""
    m = 0
    hs, us = [], []
    while m < n_grains:
        rr = (drum.R - min(drum.radii)) * np.sqrt(rng.random(2 * n_grains))
        aa = 2 * np.pi * rng.random(2 * n_grains)
        h, u = rr * np.cos(aa), rr * np.sin(aa)
        _, depth, bend = drum.along(h, u)
        ok = depth + bend > 0  # the S-shaped surface lies 'bend' above/below the line
        hs.append(h[ok])
        us.append(u[ok])
        m += int(ok.sum())
    return np.concatenate(hs)[:n_grains], np.concatenate(us)[:n_grains]


def _grains(drum: _Drum, h, u, layer_phi: float, rng) -> dict:
    """Each grain's species (bed: from the profile at its streamline's x; layer: layer_phi) and
    radius; the grains sticking out of the surface or into the wall dropped."""
    s, depth, bend = drum.along(h, u)
    d, L = drum.d, drum.L
    delta = drum.layer_depth * np.sqrt(np.clip(1 - (s / L) ** 2, 0, None))
    r = np.hypot(h, u)
    in_bed = depth > delta
    x = np.sqrt(np.clip((r / L) ** 2 - (d / L) ** 2, 0, None))
    phi_alpha = drum.phi_alpha
    phi_here = (np.where(r < abs(d), drum.core, phi_alpha(np.clip(x, 0, 1))) if d < 0
                else phi_alpha(np.clip(x, 0, 1)))
    p_bed = alpha_probability(phi_here, *drum.size)
    p = np.where(in_bed, p_bed, layer_phi)
    is_a = rng.random(h.size) < p
    rad = np.where(is_a, drum.radii[0], drum.radii[1])
    keep = (depth + bend > rad) & (r <= drum.R - rad)  # no grain sticks out of the surface or into the wall
    sa, sb = drum.size
    if sa != sb:  # the bed's solids uniform: thin the centres to the number density its composition has
        keep &= ~in_bed | (rng.random(h.size) < solids_acceptance(phi_here, sa, sb))
    return {k: v[keep] for k, v in (("h", h), ("u", u), ("s", s), ("depth", depth), ("delta", delta), ("r", r),
                                    ("in_bed", in_bed), ("is_a", is_a), ("rad", rad))}


def _velocities(drum: _Drum, g: dict, velocity_noise: float, rng):
    """Bed: solid-body rotation (ccw); layer: downslope at U (1 - depth / delta); plus noise."""
    omega, R, th = drum.omega, drum.R, drum.th
    h, u, in_bed, depth, delta = g["h"], g["u"], g["in_bed"], g["depth"], g["delta"]
    vh = -omega * u
    vu = omega * h
    flow = np.where(in_bed, 0.0, drum.U * (1 - depth / np.where(delta > 0, delta, 1.0)))
    vh = np.where(in_bed, vh, -flow * math.cos(th))
    vu = np.where(in_bed, vu, -flow * math.sin(th))
    vh = vh + velocity_noise * omega * R * rng.standard_normal(h.size)
    vu = vu + velocity_noise * omega * R * rng.standard_normal(h.size)
    return vh, vu


def model_profile(mixture, Phi: float, fill: float, points: int = 4001) -> Callable[[np.ndarray], np.ndarray]:
    """The model's bed profile phi_alpha(x) of ``drumseg.solve`` (the truth of a synthetic drum),
    as a callable on x in [0, 1]: solved once on ``points`` nodes dense towards x = 1 (where
    the profile is steepest) and interpolated linearly (error ~1e-7 for the scenes' profiles)."""
    from .. import Drum, solve

    t = np.linspace(0.0, 1.0, points)
    x = 1.0 - (1.0 - t) ** 2  # nodes crowd at the wall
    x = x[x < 1.0]
    sol = solve(mixture, float(Phi), Drum(float(fill)), x=x)
    if sol.status < 0:
        raise ValueError(f"the model fails at Phi={Phi}, fill={fill}: {sol.message}")
    phi = np.asarray(sol.phi_alpha, dtype=np.float64)
    # x = 1 is the limit of the profile: extrapolated from the last two nodes
    xs = np.r_[x, 1.0]
    ps = np.r_[phi, phi[-1] + (phi[-1] - phi[-2]) * (1.0 - x[-1]) / (x[-1] - x[-2])]
    return lambda v: np.interp(np.asarray(v, dtype=np.float64), xs, ps)


def ar1_noise(rng: np.random.Generator, n: int, sd: float, rho: float) -> np.ndarray:
    """n values of stationary AR(1) noise (standard deviation sd, correlation rho from one value to the next):
    the snapshot-to-snapshot noise of a DEM's index series, for testing the clock's errors."""
    e = np.empty(n)
    e[0] = rng.normal(0, sd)
    for k in range(1, n):
        e[k] = rho * e[k - 1] + rng.normal(0, sd * math.sqrt(1 - rho ** 2))
    return e
