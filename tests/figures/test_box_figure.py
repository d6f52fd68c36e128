import numpy as np
import pytest

from perlin_rl.figures.box_figure import BOX_NOISES, box_trajectories, write_box_figure


def test_trajectories_start_together_stay_in_the_box_and_repeat():
    paths = box_trajectories(steps=300, seed=2)
    assert tuple(paths) == BOX_NOISES
    for path in paths.values():
        assert path.shape == (301, 2)
        np.testing.assert_array_equal(path[0], [0.0, 0.0])
        assert np.all(np.abs(path) <= 1.0)
        assert np.abs(np.diff(path, axis=0)).max() <= 0.02 + 1e-12
    again = box_trajectories(steps=300, seed=2)
    for kind in BOX_NOISES:
        np.testing.assert_array_equal(paths[kind], again[kind])
    assert not np.array_equal(paths["white"], box_trajectories(("white",), 300, seed=3)["white"])


def test_figure_and_coverage(tmp_path):
    out = tmp_path / "figs" / "box.png"
    covered = write_box_figure(out, steps=1000, seed=0)
    assert out.stat().st_size > 10_000
    assert set(covered) == set(BOX_NOISES)
    assert all(0.0 < c <= 1.0 for c in covered.values())
    # Over seeds 0-9 white covered 6-12% of the 20x20 grid, pink 14-31%, and Perlin at
    # k_speed 0.05 22-32%: the ordering at seed 0 is far from chance.
    assert covered["white"] < covered["pink"]
    slow = write_box_figure(tmp_path / "slow.png", steps=1000, seed=0, k_speed=0.05)
    assert slow["perlin"] > slow["white"]


def test_too_short():
    with pytest.raises(ValueError, match="steps=1"):
        box_trajectories(steps=1)
