"""Independent references: the model solved from the paper's equations (and MODEL.md's reduction
of them) with mpmath, NumPy and SciPy only.

Nothing here calls drumseg's solver, closure or geometry, so the tests (tests/python) and the
benchmark (:mod:`drumseg.benchmark`, bench/) compare drumseg against values that cannot share its
bugs. One module a concern:

* :mod:`.coordinates`: t = -ln(1 - x^2) and q(t);
* :mod:`.geometry`: the fill geometry (beta, areas, loading weight), from the segment area;
* :mod:`.pred8`: the surface scene's closed form in mpmath (one solver) and float64, its bed
  integrals, index and shooting;
* :mod:`.closure`: the general closure (bracketed root) and its mpmath continuation check;
* :mod:`.percolation`: the percolation scene, in t and as a quadrature in logit(u);
* :mod:`.ode`: any mixture at any fill by SciPy DOP853 in t (the benchmark's ODE reference).

Import from the modules (``from drumseg.references.pred8 import mp_surface_u``).
"""
