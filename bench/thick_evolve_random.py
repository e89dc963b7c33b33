"""The thick transient at random points: does every success settle on the steady state, and where does it fail?

Eight points (seed 11): fill in (0.2, 0.8), Phi in (0.1, 0.9), eps in (0.05, 0.3), Lambda in (0.1, 10) and
Pe in (1, 30) logarithmic; 40 revolutions from the uniform start at the default grid and rtol. Prints per
point: success, max |phi at the end - the steady phi of the same grid|, the inventory error, the message.

    python3 bench/thick_evolve_random.py
"""

import numpy as np

import drumseg


def main():
    rng = np.random.default_rng(11)
    for _ in range(8):
        fill, Phi, eps = rng.uniform(0.2, 0.8), rng.uniform(0.1, 0.9), rng.uniform(0.05, 0.3)
        lam, pe = 10 ** rng.uniform(-1, 1), 10 ** rng.uniform(0, 1.5)
        ev = drumseg.evolve(drumseg.Mixture.thick(eps=eps, Lambda=lam, Pe=pe), Phi, drumseg.Drum(fill), 40.0,
                            n_out=41)
        ok = bool(ev.attrs["success"])
        d = np.nanmax(np.abs(ev["phi_alpha"].values[-1] - ev["phi_steady"].values)) if ok else np.nan
        print(f"fill {fill:.2f} Phi {Phi:.2f} eps {eps:.2f} Lambda {lam:.3g} Pe {pe:.3g}: success {ok}, "
              f"|end - steady| {d:.1e}, inventory {ev.attrs['inventory_error']:.1e}; {ev.attrs['message'][:70]}")


if __name__ == "__main__":
    main()
