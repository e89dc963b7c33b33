"""Speed against accuracy: work-precision of drumseg's methods against the plain SciPy way.

``drumseg bench [--quick] [--json FILE]`` (or :func:`run`) measures, per case (a registry scene
at one point, :mod:`.cases`), method and requested ``rtol``:

* ``error``: the largest absolute error of the outputs a user asks for -- u_alpha at a set of
  x on both halves of the surface, the segregation ``index`` and, for fill != 1/2, ``u0`` --
  against an **independent reference** (:mod:`drumseg.references`, which shares no code with
  the paths it checks; cached by :mod:`.refcache`):

  - surface scene: pred8 solved in mpmath at 30 digits (20 in ``--quick``), the index by
    ``mpmath.quad`` in y = logit(u), u0 by ``mpmath.findroot`` on the loading condition;
  - every other scene: ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-13) on
    du/dt = u - phi(u, x(t)) with the references' own closure (the bracketed root of final3 +
    final4, MODEL.md section 2), the index by ``scipy.integrate.quad``, u0 by ``brentq``.

* ``seconds_per_point``: median over repeats of ``drumseg._core.solve_batch`` on a batch of
  identical points, one worker thread, divided by the batch size (:mod:`.timing`).
* ``baseline_seconds_per_point``: the plain SciPy way (:mod:`.baseline`) timed in the same run
  at the same rtol, so ratios are measured side by side.
* ``nfev``: right-hand-side evaluations per point as the core counts them.

Records of the baseline itself carry ``method = "scipy-RK45"`` etc. What method="auto" takes is
asked of the core. Modules: :mod:`.cases`, :mod:`.refcache`, :mod:`.baseline`, :mod:`.errors`,
:mod:`.timing`, :mod:`.diagnostics`, :mod:`.command` (the run), :mod:`.report` (tables),
:mod:`.plots`; the command line is :mod:`drumseg.cli.bench`.
"""

from .baseline import scipy_baseline_solve
from .cases import ALL_CASES, CASES, METHODS, RTOLS_FULL, RTOLS_QUICK, STIFF_CASES, TARGET_ERROR, Case
from .command import core_auto_method, run
from .diagnostics import stiffness, wall_fixed_point
from .errors import baseline_errors, drumseg_errors
from .plots import plot_work_precision
from .refcache import reference
from .report import auto_choice, auto_table, format_table, markdown_report, summarize
from .timing import MAP_METHOD, time_baseline, time_drumseg, time_map_table

__all__ = ["Case", "CASES", "STIFF_CASES", "ALL_CASES", "METHODS", "RTOLS_FULL", "RTOLS_QUICK", "TARGET_ERROR",
           "reference", "drumseg_errors", "baseline_errors", "scipy_baseline_solve",
           "time_drumseg", "time_baseline", "time_map_table", "MAP_METHOD", "run", "core_auto_method",
           "summarize", "auto_choice", "auto_table", "stiffness", "wall_fixed_point", "plot_work_precision",
           "format_table", "markdown_report"]
