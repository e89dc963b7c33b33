"""How many Gauss-Legendre nodes a radial bin needs (docs/fit.md): the largest error of the bin's
bed-area mean of phi_alpha with n nodes against 64 nodes, over 6 bins of x in (0.05, 0.95) at half
fill, and the error of the bin centre's value instead of the mean.

    python3 bench/fit_nodes.py
"""

from __future__ import annotations

import numpy as np

from drumseg.fitting.data import Block, FitData
from drumseg.fitting.model import layout, predict_many
from drumseg.registry import SCENES

NODES = (1, 2, 3, 4, 6, 8, 12, 16)
CASES = (("surface", {"s": 3.0}), ("surface", {"s": 20.0}), ("surface", {"s": 100.0}), ("percolation", {"p": 3.0}),
         ("percolation", {"p": 15.0}), ("size", {"theta": -0.3, "gamma_c": 0.5}))


def main():
    edges = np.linspace(0.05, 0.95, 7)
    lo, hi = edges[:-1], edges[1:]
    fd = FitData((Block(0, "phi_alpha", np.zeros(6), np.ones(6), (lo + hi) / 2, lo, hi),), ({"Phi": 0.5, "fill": 0.5},))
    centre = FitData((Block(0, "phi_alpha", np.zeros(6), np.ones(6), (lo + hi) / 2),), ({"Phi": 0.5, "fill": 0.5},))
    print("| scene | centre value | " + " | ".join(f"{n} nodes" for n in NODES) + " |")
    print("|---|---|" + "---|" * len(NODES))
    for scene, params in CASES:
        sc = SCENES[scene]
        full = {k: float(v) for k, v in sc.check(params, point=False).items()}
        ref = predict_many(sc, fd, [full], layout(fd, 64)).values[0]
        c = predict_many(sc, centre, [full], layout(centre)).values[0]
        errs = [np.max(np.abs(predict_many(sc, fd, [full], layout(fd, n)).values[0] - ref)) for n in NODES]
        name = f"{scene} " + ", ".join(f"{k}={v:g}" for k, v in params.items())
        print(f"| {name} | {np.max(np.abs(c - ref)):.1e} | " + " | ".join(f"{e:.1e}" for e in errs) + " |")


if __name__ == "__main__":
    main()
