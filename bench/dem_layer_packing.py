"""The shared DEM drum's solid fraction and composition in the flowing layer and in the bed (docs/fit.md 6).

The thick model weights the layer and the bed alike in its inventory (the same solid fraction); the
DEM's layer is dilated. This measures by how much, over the steady snapshots (140-300): grains whose
centres lie in the layer (depth below the measured surface under layer_depth sqrt(1 - x^2/L^2)) or in
the bed (below it, 3 grain radii off the wall), their summed disk area over the region's area (Monte
Carlo), and their alpha area fraction. Surface angle, offset, layer depth and L from the measured profile.

    python3 bench/dem_layer_packing.py PROFILE.nc [DUMP.gz]
"""

import gzip
import sys

import numpy as np
import xarray as xr


def snapshots(path):
    with gzip.open(path, "rt") as f:
        lines = f.read().split("\n")
    i, out = 0, []
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            n = int(lines[i + 3])
            out.append(np.array([row.split() for row in lines[i + 9:i + 9 + n]], float))
            i += 9 + n
        else:
            i += 1
    return out


def main():
    prof = xr.open_dataset(sys.argv[1])
    dump = sys.argv[2] if len(sys.argv) > 2 else "../shared/data/dem/dump.drum.gz"
    R, L, d0 = float(prof.attrs["drum_radius"]), float(prof.attrs["L"]), float(prof.attrs["layer_depth"])
    th, off = np.deg2rad(float(prof.attrs["surface_angle"])), -float(prof.attrs["surface_offset"])
    c, s = np.cos(th), np.sin(th)

    def regions(x, y):
        xp, depth = c * x + s * y, off - (-s * x + c * y)
        edge = d0 * np.sqrt(np.clip(1 - xp ** 2 / L ** 2, 0, 1))
        return (depth > 0) & (depth < edge), (depth > edge) & (np.hypot(x, y) < R - 3)

    rows = []
    for a in snapshots(dump)[int(prof.attrs["steady_from"]):]:
        lay, bed = regions(a[:, 3], a[:, 4])
        area, alpha = np.pi * a[:, 2] ** 2, a[:, 1] == 1
        rows.append((area[lay].sum(), area[bed].sum(), area[lay & alpha].sum() / area[lay].sum(),
                     area[bed & alpha].sum() / area[bed].sum()))
    rows = np.array(rows).mean(axis=0)
    p = np.random.default_rng(1).uniform(-R, R, (400000, 2))
    p = p[np.hypot(p[:, 0], p[:, 1]) < R]
    lay, bed = regions(p[:, 0], p[:, 1])
    A = np.pi * R * R
    print(f"solid fraction: layer {rows[0] / (lay.mean() * A):.3f}, bed {rows[1] / (bed.mean() * A):.3f}; "
          f"alpha area fraction: layer {rows[2]:.3f}, bed {rows[3]:.3f}")


if __name__ == "__main__":
    main()
