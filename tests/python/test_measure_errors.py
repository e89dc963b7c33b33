"""Bad data and bad arguments to drumseg.measure: a ValueError that names the problem, never a NaN."""

import numpy as np
import pytest

from drumseg.measurement import Snapshot, Snapshots, measure, sample_drum

R = 40.0


@pytest.fixture(scope="module")
def snaps():
    return sample_drum(lambda x: 0.8 - 0.6 * np.asarray(x), n_grains=1500, n_snapshots=3, seed=1)


def _with(snaps, **change):
    """The same snapshots with some columns replaced (a function of the frame)."""
    frames = []
    for f in snaps:
        cols = dict(timestep=f.timestep, type=f.type, x=f.x, y=f.y, radius=f.radius, vx=f.vx, vy=f.vy, id=f.id)
        for k, fn in change.items():
            cols[k] = fn(f)
        frames.append(Snapshot.checked(**cols))
    return Snapshots(frames)


def test_no_grains_in_the_bed(snaps):
    with pytest.raises(ValueError, match="no grains in the bed"):
        measure(snaps, R, layer="depth", layer_depth=200.0)


def test_one_species_only(snaps):
    with pytest.raises(ValueError, match=r"only one species \(type 1\)"):
        measure(_with(snaps, type=lambda f: np.ones(len(f), int)), R)


def test_three_species(snaps):
    with pytest.raises(ValueError, match="exactly two"):
        measure(_with(snaps, type=lambda f: np.arange(len(f)) % 3), R)


def test_centre_outside_the_grains(snaps):
    with pytest.raises(ValueError, match="centre .* outside the grains"):
        measure(snaps, R, centre=(100.0, 0.0))


def test_grains_outside_the_drum(snaps):
    with pytest.raises(ValueError, match="outside the drum"):
        measure(snaps, 20.0)
    with pytest.raises(ValueError, match="outside the drum"):
        measure(snaps, R, centre=(8.0, 0.0))


def test_inconsistent_columns_between_snapshots(snaps):
    f0, f1 = snaps[0], snaps[1]
    no_v = Snapshot.checked(f1.timestep, type=f1.type, x=f1.x, y=f1.y, radius=f1.radius)
    with pytest.raises(ValueError, match="inconsistent columns: snapshot 1"):
        Snapshots([f0, no_v])
    with pytest.raises(ValueError, match="inconsistent columns"):
        Snapshot.checked(0, type=[1, 2], x=[0.0, 1.0], y=[0.0])


def test_missing_velocities_for_the_velocity_criterion(snaps):
    still = _with(snaps, vx=lambda f: None, vy=lambda f: None)
    with pytest.raises(ValueError, match="layer='velocity' needs velocity columns"):
        measure(still, R)
    ds = measure(still, R, layer="depth", layer_depth=8.0, blocks=3)  # the documented way out
    assert np.all(np.isfinite(ds.phi_alpha))


def test_layer_arguments(snaps):
    with pytest.raises(ValueError, match="layer='depth' needs layer_depth"):
        measure(snaps, R, layer="depth")
    with pytest.raises(ValueError, match="layer_depth is for layer='depth'"):
        measure(snaps, R, layer_depth=5.0)
    with pytest.raises(ValueError, match="layer_depth must be a finite number > 0"):
        measure(snaps, R, layer="depth", layer_depth=-1.0)
    with pytest.raises(ValueError, match="layer must be one of"):
        measure(snaps, R, layer="colour")
    with pytest.raises(ValueError, match=r"layer_threshold must be in \[0, 1\)"):
        measure(snaps, R, layer_threshold=1.5)


def test_wrong_sense_of_rotation(snaps):
    with pytest.raises(ValueError, match="rotation='cw'"):
        measure(snaps, R, rotation="cw")
    still = _with(snaps, vx=lambda f: None, vy=lambda f: None)
    with pytest.raises(ValueError, match="slopes the wrong way"):
        measure(still, R, rotation="cw", layer="depth", layer_depth=8.0)
    with pytest.raises(ValueError, match="rotation must be one of"):
        measure(snaps, R, rotation="clockwise")


def test_fraction_choices(snaps):
    with pytest.raises(ValueError, match="for 2-D data"):
        measure(snaps, R, fraction="volume")
    with pytest.raises(ValueError, match="fraction must be one of"):
        measure(snaps, R, fraction="mass")
    no_r = _with(snaps, radius=lambda f: None)
    with pytest.raises(ValueError, match="needs grain radii"):
        measure(no_r, R, fraction="area")
    with pytest.raises(ValueError, match="alpha= is needed"):
        measure(no_r, R)
    three = sample_drum(lambda x: 0.5 + 0 * np.asarray(x), n_grains=1500, n_snapshots=2, dimension=3, seed=2)
    with pytest.raises(ValueError, match="for 3-D data"):
        measure(three, R, fraction="area")


def test_alpha_must_be_a_species(snaps):
    with pytest.raises(ValueError, match=r"alpha must be one of the species in the data \[1, 2\]"):
        measure(snaps, R, alpha=7)


def test_snapshot_counts(snaps):
    with pytest.raises(ValueError, match=r"steady_from must be an integer in \[0, 2\]"):
        measure(snaps, R, steady_from=3)
    with pytest.raises(ValueError, match=">= 2 steady snapshots"):
        measure(snaps, R, steady_from=2)
    with pytest.raises(ValueError, match="blocks must be an integer >= 2"):
        measure(snaps, R, blocks=1)


def test_drum_and_bins_arguments(snaps):
    for bad in (0.0, -1.0, float("nan"), "big"):
        with pytest.raises(ValueError, match="drum_radius must be a finite number > 0"):
            measure(snaps, bad)
    with pytest.raises(ValueError, match="centre must be a pair"):
        measure(snaps, R, centre=3.0)
    with pytest.raises(ValueError, match="bins must be >= 1"):
        measure(snaps, R, bins=0)
    with pytest.raises(ValueError, match="increasing"):
        measure(snaps, R, bins=[10.0, 5.0, 20.0])
    with pytest.raises(ValueError, match=r"bin edges must lie in \[0, drum_radius"):
        measure(snaps, R, bins=[10.0, 50.0])
    with pytest.raises(ValueError, match="slab needs 3-D data"):
        measure(snaps, R, slab=(0.0, 1.0))
    with pytest.raises(ValueError, match=r"surface_span must be in \(0, 1\]"):
        measure(snaps, R, surface_span=0.0)
    with pytest.raises(ValueError, match="snapshots must be a drumseg.measurement.Snapshots"):
        measure(np.zeros((3, 4)), R)


def test_empty_slab():
    three = sample_drum(lambda x: 0.5 + 0 * np.asarray(x), n_grains=1500, n_snapshots=2, dimension=3, seed=2)
    with pytest.raises(ValueError, match="no grains in the slab"):
        measure(three, R, slab=(50.0, 60.0))


def test_drum_at_rest_in_the_steady_window(snaps):
    rest = _with(snaps, vx=lambda f: np.zeros(len(f)), vy=lambda f: np.zeros(len(f)))
    with pytest.raises(ValueError, match="do not turn"):
        measure(rest, R)
