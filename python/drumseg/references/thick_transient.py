"""An independent SciPy solution of the thick-layer TRANSIENT (THICK_LAYER.md 3 and 5), for the tests.

It shares no code with drumseg's core. Its layer is :mod:`.thick`'s (the same first-order finite
volumes, grid and coefficients), made time-dependent; its bed is a set of delay lines whose delayed
input is read from the integrator's own history; its time stepping is SciPy's BDF. It is also the
"plain SciPy time-stepping" baseline of bench/thick_transient_scipy.py.

Discretisation (state y = [layer cells, bed band means]; orders in brackets):

* Layer [first order in x and eta]: cell_area dc/dt = -F(c; inflow), F the cell's balance (out - in)
  of :func:`.thick._residual_and_jacobian` (upwind volume fluxes from the stream function, the
  monotone percolation flux, centred diffusion). That function replaces the first cell's balance by
  the closing condition; since the balances sum to zero identically (its docstring), the first
  cell's balance is recovered as minus the sum of the others. The bottom faces of the columns at
  x < 0 take, instead of the mirror column's deposit now (the steady coupling), what their bed band
  releases now: the mirror column's deposit one transit time ago.
* Bed [first order in x, exact delay]: the circles fed by outflow column j (x > 0) form one band, of
  area A_j (thick_geometry's quadrature) and volume flux F_j = Q(x_a) - Q(x_b) through it. In
  solid-body rotation a band is a first-in first-out plug flow of transit time tau_j = A_j / F_j,
  the flux-weighted mean over the band of tau(r) = (angle of the circle in the bed) / omega (exact:
  dA = tau dpsi; THICK_LAYER.md 3). The state is the band's mean composition b_j, the mean of what
  was deposited over the last tau_j (THICK_LAYER.md 5), and A_j b_j' = F_j (dep_j(t) - dep_j(t - tau_j)).
  The bed before t = 0 holds the start (Phi, or phi0): dep_j(s < 0) = b_j(0). The dead core keeps Phi.
* Drift: b_j integrated by itself is a free integrator, and its numerical error never decays (a
  neutral mode: 1.6e-3 after 10 revolutions at rtol 1e-4, a steady state of another split of the
  inventory, for ever). In the continuum b_j is identically the window mean of the deposit
  history, so each band releases its drift delta_j = b_j - (window mean of its history) over one
  transit time: the release is dep_j(t - tau_j) + delta_j, delta_j updated after every accepted
  step. The continuum is unchanged (delta = 0 there), conservation too (below), and the drift
  now decays: the long-time state is the steady reference to ~1e-13.
* Time [BDF, orders 1-5, local error rtol]: scipy.integrate.BDF with atol = rtol (compositions of
  order one) and the analytic sparse Jacobian (the delayed inputs are known functions of t), stepped
  one step at a time. The delayed deposits dep_j(t - tau_j) come from the accepted steps' history by
  cubic Hermite interpolation (values and derivatives at the step ends: local error O(h^4)); the
  step is capped at min_j tau_j so that t - tau_j never lies inside the step being taken (the
  method of steps for delay equations). Outputs by BDF's dense output. SuperLU factorises in the
  unknowns' own order (along the columns), not COLAMD's, whose ordering costs more than the
  factorisation here.
* Conservation: with inventory weights w (cell areas, band areas), w . f(y, t) = 0 for every y and
  every delayed input (the delayed deposit leaves band j as it enters the mirror column), and
  w . J = 0, so every BDF step and its dense output keep the alpha inventory of layer, bed and core
  to rounding. This holds by construction; the delay's accuracy is the interpolation's.
* Speed: the right-hand side is a constant sparse matrix (its linear part, the Jacobian at c = 0)
  times y, plus the percolation flux's quadratic part S gammadot c_above c_below and the delayed
  inputs; the Jacobian is rebuilt only when BDF asks for one.

A state held long enough has dep_j(t - tau_j) = dep_j(t) = b_j and delta_j = 0, and the layer's
equations become :func:`.thick.thick_reference`'s: the long-time state is the steady reference on
the same grid. Rejected designs and the numbers that decided: docs/thick.md section 7.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.integrate import BDF
from scipy.sparse.linalg import splu

from .thick import Coefficients, _check_grid, _check_parameters, _coefficients, _residual_and_jacobian
from .thick_geometry import areas, geometry

__all__ = ["thick_transient_reference", "TransientProblem", "transient_problem", "DepositHistory"]


class DepositHistory:
    """The deposits dep_j(t) at the accepted steps' ends, with their time derivatives, and before
    t = 0 the start's band means: cubic Hermite in between (local error O(h^4)), constant before 0;
    point values and integrals (cumulative over the steps, exact for the cubics)."""

    def __init__(self, dep0: np.ndarray, ddep0: np.ndarray, before: np.ndarray):
        n = dep0.size
        self._bands = np.arange(n)
        self._t = np.empty(1024)
        self._v, self._d, self._c = (np.empty((1024, n)) for _ in range(3))
        self._n = 0
        self._before = before.copy()
        self.append(0.0, dep0, ddep0)

    def append(self, t: float, dep: np.ndarray, ddep: np.ndarray) -> None:
        n = self._n
        if n == self._t.size:  # double the storage
            self._t = np.resize(self._t, 2 * n)
            self._v, self._d, self._c = (np.resize(a, (2 * n, a.shape[1])) for a in (self._v, self._d, self._c))
        self._t[n], self._v[n], self._d[n] = t, dep, ddep
        if n == 0:
            self._c[0] = 0.0
        else:  # the cubic's integral over the step: h (v0 + v1)/2 + h^2 (d0 - d1)/12
            h = t - self._t[n - 1]
            self._c[n] = self._c[n - 1] + 0.5 * h * (self._v[n - 1] + dep) + h * h * (self._d[n - 1] - ddep) / 12.0
        self._n += 1

    @property
    def t_last(self) -> float:
        """The last accepted step's time: delayed values are read at or before it."""
        return float(self._t[self._n - 1])

    def _piece(self, s: np.ndarray):
        """Per band: its piece k (clipped to the stored steps), h, and u = (s - t_k)/h in [0, 1]."""
        t = self._t[: self._n]
        k = np.minimum(np.maximum(np.searchsorted(t, s, side="right") - 1, 0), self._n - 2)
        h = t[k + 1] - t[k]
        return k, h, np.minimum(np.maximum((s - t[k]) / h, 0.0), 1.0)

    def at(self, s: np.ndarray) -> np.ndarray:
        """dep_j(s_j), one time per band. Times after the last accepted step (only BDF's first-step
        estimate asks for them) get the last value."""
        if self._n == 1:
            return np.where(s < 0.0, self._before, self._v[0])
        j = self._bands
        k, h, u = self._piece(s)
        v0, v1 = self._v[k, j], self._v[k + 1, j]
        # Horner form of the Hermite cubic: v0 + u (h d0 + u (3 (v1 - v0) - h (2 d0 + d1) + u (...)))
        hd0, hd1, dv = h * self._d[k, j], h * self._d[k + 1, j], v1 - v0
        out = v0 + u * (hd0 + u * (3.0 * dv - 2.0 * hd0 - hd1 + u * (hd0 + hd1 - 2.0 * dv)))
        return np.where(s < 0.0, self._before, out)

    def integral(self, s: np.ndarray) -> np.ndarray:
        """The integral of dep_j from 0 to s_j (s_j <= the last accepted time; negative before 0)."""
        if self._n == 1:
            return np.minimum(s, 0.0) * self._before
        j = self._bands
        k, h, u = self._piece(s)
        u2, u3, u4 = u * u, u**3, u**4
        part = h * ((u - u3 + 0.5 * u4) * self._v[k, j] + (0.5 * u2 - 2 * u3 / 3 + 0.25 * u4) * h * self._d[k, j]
                    + (u3 - 0.5 * u4) * self._v[k + 1, j] + (0.25 * u4 - u3 / 3) * h * self._d[k + 1, j])
        return np.where(s < 0.0, s * self._before, self._c[k, j] + part)

    def window_mean(self, t: float, tau: np.ndarray) -> np.ndarray:
        """(1/tau_j) times the integral of dep_j over [t - tau_j, t]: what band j holds, by its history."""
        return (self.integral(np.full(tau.size, t)) - self.integral(t - tau)) / tau


@dataclass(frozen=True)
class TransientProblem:
    """The system y' = lin y + quadratic(y) + delayed(t) on one grid."""

    coef: Coefficients
    Phi: float
    flux: np.ndarray  # (nh,) volume flux through each band (deposited by column nh + j)
    tau: np.ndarray  # (nh,) band transit times A_j / F_j
    weights: np.ndarray  # inventory weight of each unknown: cell areas, then band areas
    lin: sp.csr_matrix  # the linear part of y' (the Jacobian at y = 0, delayed inputs left out)
    delayed: sp.csr_matrix  # (unknowns, nh): how the delayed deposits enter y'
    deposit: np.ndarray  # (nh,) flat index of the cell whose composition column nh + j deposits
    q_above: np.ndarray  # (faces,) the cell above each inner row face
    q_below: np.ndarray  # (faces,) the cell below it
    q_coef: np.ndarray  # (faces,) dx S gammadot of its column
    q_div: sp.csr_matrix  # (unknowns, faces): how a face's flux changes y'

    @property
    def n_cells(self) -> int:
        return self.coef.nx * self.coef.neta

    @property
    def nh(self) -> int:
        return self.coef.nx // 2

    def rhs(self, y, delayed_deposit):
        """y' given the deposits one transit time ago (one per band)."""
        return (self.lin @ y + self.q_div @ (self.q_coef * y[self.q_above] * y[self.q_below])
                + self.delayed @ delayed_deposit)

    def jacobian(self, t, y) -> sp.csc_matrix:
        """The analytic Jacobian of :meth:`rhs` in y, from :mod:`.thick`'s steady Jacobian at y's layer."""
        return _system_matrix(self.coef, y[: self.n_cells], self.Phi, self.flux)[0]

    def inventory(self, y) -> float:
        """alpha over layer, bed and dead core (at Phi), in L^2."""
        return float(self.weights @ y) + self.Phi * self.coef.core_area

    def bed_means(self, y) -> np.ndarray:
        """(nh,) each band's mean composition: the bed profile on its circles (THICK_LAYER.md 5)."""
        return y[self.n_cells:]


def _system_matrix(coef: Coefficients, c: np.ndarray, Phi: float, flux: np.ndarray):
    """d y'/d y at the layer field c, and the matrix taking the delayed deposits into y'.

    Layer rows: thick.py's steady Jacobian with row 0 restored as minus the sum of the others, the
    x < 0 bottom faces' dependence on the mirror deposit removed (their inflow is the delayed
    deposit), divided by -cell_area. Band rows: A_j b_j' = F_j (dep_j - delayed_j)."""
    nx, neta, nh = coef.nx, coef.neta, coef.nx // 2
    n_c = nx * neta
    _, J = _residual_and_jacobian(c, coef, Phi)
    rest = J.tocsr()[1:]
    # row 0: minus the column sums of the others, which vanish (to rounding, ~1e-16) outside the
    # first cell's stencil; kept only on it, or the dense row would fill SuperLU's factors
    first = -np.asarray(rest.sum(axis=0)).ravel()
    stencil = np.array([0, 1, neta, neta + 1])
    first = sp.csr_matrix((first[stencil], (np.zeros(4, dtype=int), stencil)), shape=(1, n_c))
    layer = sp.vstack([first, rest], format="csr")
    i = np.arange(nh)
    cell = i * neta + (neta - 1)  # bottom cells of the x < 0 columns
    mirror = (nx - 1 - i) * neta + (neta - 1)  # the deposit they take in the steady problem
    W = np.diff(coef.Q_faces)[:nh]  # upward volume flux through their bottom faces
    band = nx - 1 - i - nh  # the band that feeds column i: fed by its mirror
    layer = layer + sp.csr_matrix((W, (cell, mirror)), shape=(n_c, n_c))
    inv_area = 1.0 / coef.cell_area.ravel()
    deposit = (nh + i) * neta + (neta - 1)
    rate = flux / coef.bed_area
    bed = sp.csr_matrix((rate, (i, deposit)), shape=(nh, n_c))
    jac = sp.bmat([[sp.diags(-inv_area) @ layer, None], [bed, sp.csr_matrix((nh, nh))]], format="csc")
    delayed = sp.csr_matrix((np.r_[W * inv_area[cell], -rate], (np.r_[cell, n_c + i], np.r_[band, i])),
                            shape=(n_c + nh, nh))
    return jac, delayed, deposit


def transient_problem(eps: float, Lambda: float, Pe: float, Phi: float, fill: float, nx: int,
                      neta: int) -> TransientProblem:
    """Builds the system (after checking the parameters as thick_reference does)."""
    _check_parameters(Lambda, Pe, Phi)
    _check_grid(nx, neta)
    coef = _coefficients(geometry(eps, fill), Lambda, Pe, nx, neta)
    nh = nx // 2
    flux = -np.diff(coef.Q_faces)[nh:]  # deposition through the x > 0 bottom faces
    lin, delayed, deposit = _system_matrix(coef, np.zeros(nx * neta), Phi, flux)

    # the percolation flux across inner row faces, thick.py's -dx S gammadot c_above (1 - c_below)
    # upward, leaves dx S gammadot c_above c_below once its linear part is in lin; an upward flux
    # leaves the cell below and enters the one above
    idx = np.arange(nx * neta).reshape(nx, neta)
    above, below = idx[:, :-1].ravel(), idx[:, 1:].ravel()
    n_f = above.size
    area = coef.cell_area.ravel()
    q_div = sp.csr_matrix((np.r_[-1.0 / area[below], 1.0 / area[above]],
                           (np.r_[below, above], np.r_[np.arange(n_f), np.arange(n_f)])),
                          shape=(nx * neta + nh, n_f))
    return TransientProblem(coef, float(Phi), flux, coef.bed_area / flux, np.r_[area, coef.bed_area],
                            lin.tocsr(), delayed, deposit, above, below,
                            np.repeat(coef.dx * coef.seg, neta - 1), q_div)


def _initial_state(p: TransientProblem, phi0) -> np.ndarray:
    """Layer at Phi; bands at Phi or phi0 (their mean over the bed with the core at Phi must be Phi)."""
    y = np.full(p.n_cells + p.nh, p.Phi)
    if phi0 is None:
        return y
    phi0 = np.asarray(phi0, dtype=float)
    if phi0.shape != (p.nh,) or not np.all(np.isfinite(phi0)) or np.any(phi0 < 0) or np.any(phi0 > 1):
        raise ValueError(f"phi0 must hold {p.nh} bed compositions in [0, 1] (one per outflow column)")
    A = p.coef.bed_area
    mean = (float(A @ phi0) + p.Phi * p.coef.core_area) / (float(A.sum()) + p.coef.core_area)
    if abs(mean - p.Phi) > 1e-9:
        raise ValueError(f"phi0's bed mean (dead core at Phi) must be Phi = {p.Phi}, got {mean!r}")
    y[p.n_cells:] = phi0
    return y


def _intensity(area: np.ndarray, value: np.ndarray, rest: float, Phi: float) -> float:
    """MODEL.md 7's index sqrt(<(v - Phi)^2> / (Phi (1 - Phi))) over regions of given areas, plus an
    area `rest` at Phi (the dead core)."""
    return math.sqrt(float(area @ (value - Phi) ** 2) / ((float(area.sum()) + rest) * Phi * (1.0 - Phi)))


def _indices(p: TransientProblem, y: np.ndarray) -> tuple[float, float]:
    """The index over the bed and over the whole cross-section."""
    bed, layer = p.bed_means(y), y[: p.n_cells]
    A, core = p.coef.bed_area, p.coef.core_area
    return (_intensity(A, bed, core, p.Phi),
            _intensity(np.r_[A, p.coef.cell_area.ravel()], np.r_[bed, layer], core, p.Phi))


def _check_run(revolutions, rtol, n_out) -> None:
    for name, v in (("revolutions", revolutions), ("rtol", rtol)):
        if not math.isfinite(v):
            raise ValueError(f"{name} must be finite, got {v!r}")
    if not 0.0 < revolutions <= 1e5:
        raise ValueError(f"revolutions must be in (0, 1e5], got {revolutions!r}")
    if not 1e-12 <= rtol <= 0.1:
        raise ValueError(f"rtol must be in [1e-12, 0.1], got {rtol!r}")
    if int(n_out) != n_out or n_out < 2:
        raise ValueError(f"n_out must be an integer >= 2, got {n_out!r}")


def _integrate(p: TransientProblem, y0: np.ndarray, times: np.ndarray, rtol: float, max_steps: int):
    """BDF from y0 over times[-1], states at `times`, the inventory checked after every step."""
    drift = np.zeros(p.nh)  # each band's content minus its history's window mean, at the last step

    def fun(t, y):  # a band releases its drift over one transit time (see the module's docstring)
        return p.rhs(y, history.at(t - p.tau) + drift)

    history = DepositHistory(y0[p.deposit], p.rhs(y0, y0[p.n_cells:])[p.deposit], y0[p.n_cells:])
    solver = BDF(fun, 0.0, y0, times[-1], max_step=float(np.min(p.tau)), rtol=rtol, atol=rtol, jac=p.jacobian)
    factorizations = [0]

    def lu(A):  # SuperLU in the cells' own order (along columns: bandwidth ~ neta), not COLAMD's:
        factorizations[0] += 1  # the ordering costs more than the factorisation here (~3x, 48 x 16)
        return splu(A, permc_spec="NATURAL")

    solver.lu = lu
    out = np.full((times.size, y0.size), np.nan)
    out[0] = y0
    start, scale = p.inventory(y0), p.Phi * p.coef.total_area
    worst, steps, k, status, message = 0.0, 0, 1, 0, "reached the final time"
    while solver.status == "running":
        if steps >= max_steps:
            status, message = -2, f"more than max_steps = {max_steps} steps"
            break
        msg = solver.step()
        steps += 1
        if solver.status == "failed":
            status, message = -1, f"BDF failed at t = {solver.t:.6g}: {msg}"
            break
        worst = max(worst, abs(p.inventory(solver.y) - start) / scale)
        history.append(solver.t, solver.y[p.deposit], fun(solver.t, solver.y)[p.deposit])
        drift[:] = p.bed_means(solver.y) - history.window_mean(solver.t, p.tau)
        dense = None
        while k < times.size and times[k] <= solver.t:
            if dense is None:
                dense = solver.dense_output()
            out[k] = dense(times[k])
            worst = max(worst, abs(p.inventory(out[k]) - start) / scale)
            k += 1
    return out, k, status, message, worst, steps, dict(evaluations=solver.nfev, jacobians=solver.njev,
                                                        factorizations=factorizations[0])


def thick_transient_reference(eps: float, Lambda: float, Pe: float, Phi: float, fill: float, revolutions: float,
                              n_out: int = 101, nx: int = 48, neta: int = 16, rtol: float = 1e-4, phi0=None,
                              max_steps: int = 1000000) -> dict:
    """The transient from uniform c = Phi (or bed bands at phi0, the layer at Phi) over `revolutions`
    (t omega / 2 pi), outputs at n_out evenly spaced revolutions from 0.

    Keys (as the core's thick_evolve): status (0 success, -1 the stepper failed, -2 too many steps;
    outputs after a failure are NaN), success, message, revolution (n_out,), index and index_drum
    (n_out,), x (labels of the bands that have one, as thick_reference's), phi_alpha (n_out, len(x)),
    r_inner/phi_inner (fill > 1/2: bands without a label, by radius), inventory_error (max over
    steps and outputs of |inventory - start| / (Phi total)), steps, evaluations, jacobians,
    factorizations, tau (the bands' transit times), c (the last layer field, (nx, neta)), areas,
    nx, neta, range (min, max of every composition at the outputs: nothing clips them, and BDF
    is not bound-preserving; at a sorted front, Lambda 20, Pe 200, 48 x 16, rtol 1e-3, the bed
    means reach -1.8e-4 and 1.012 in the first revolution)."""
    _check_run(revolutions, rtol, n_out)
    p = transient_problem(eps, Lambda, Pe, Phi, fill, nx, neta)
    y0 = _initial_state(p, phi0)
    times = 2.0 * math.pi * np.linspace(0.0, revolutions, int(n_out))
    out, k, status, message, worst, steps, counts = _integrate(p, y0, times, rtol, max_steps)
    index, index_drum = np.full(times.size, np.nan), np.full(times.size, np.nan)
    for j in range(k):
        index[j], index_drum[j] = _indices(p, out[j])
    bed = out[:, p.n_cells:]
    g = geometry(eps, fill)
    x1 = p.coef.x_centres[p.nh:]
    lab2 = 1.0 - 2.0 * g.Q(x1)  # label^2 of each band's circle (its column's centre), as thick.py's
    inner = lab2 <= 0.0
    return {"status": status, "success": status == 0 and k == times.size, "message": message,
            "revolution": times / (2.0 * math.pi), "index": index, "index_drum": index_drum,
            "x": np.sqrt(lab2[~inner]), "phi_alpha": bed[:, ~inner],
            "r_inner": np.sqrt(g.R**2 - 2.0 * g.Q(x1[inner]))[::-1], "phi_inner": bed[:, inner][:, ::-1],
            "inventory_error": worst, "steps": steps, **counts, "tau": p.tau,
            "c": out[k - 1, : p.n_cells].reshape(nx, neta), "areas": areas(g), "nx": nx, "neta": neta,
            "range": (float(np.min(out[:k])), float(np.max(out[:k])))}
