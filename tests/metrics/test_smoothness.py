"""mean_squared_jerk: one difference for accelerations, two for velocities, dt scaling."""

import numpy as np
import pytest

from perlin_rl.metrics import mean_squared_jerk
from perlin_rl.noise import make_noise


def test_white_noise_msj_is_two_as_accelerations_and_six_as_velocities():
    # 100000 x 4 unit normals. First differences: Var(j^2) = 8 plus neighbour covariance 2,
    # sd of the mean sqrt(12 / 4e5) = 0.0055; second differences ~ N(0, 6): E = 6, the
    # sd of the mean is below sqrt(2 * 36 * 3 / 4e5) = 0.023. Bounds are ~5 sd.
    x = np.random.default_rng(0).standard_normal((100_000, 4))
    assert mean_squared_jerk(x) == pytest.approx(2.0, abs=0.03)
    assert mean_squared_jerk(x, actions_are="velocity") == pytest.approx(6.0, abs=0.12)


def test_exact_values_and_dt_scaling():
    ramp = np.arange(10.0)[:, None] * np.array([1.0, -2.0])
    assert mean_squared_jerk(ramp) == pytest.approx(2.5)  # jerks 1 and -2
    assert mean_squared_jerk(ramp, actions_are="velocity") == 0.0
    parabola = np.arange(6.0) ** 2
    assert mean_squared_jerk(parabola, actions_are="velocity") == pytest.approx(4.0)
    assert mean_squared_jerk(parabola, dt=0.5, actions_are="velocity") == pytest.approx(64.0)
    assert mean_squared_jerk(ramp, dt=0.5) == pytest.approx(10.0)
    assert mean_squared_jerk(np.ones((5, 2, 3))) == 0.0


def test_perlin_is_smoother_than_white():
    perlin = make_noise("perlin", (4, 2), seed=0, k_speed=0.1)
    white = make_noise("white", (4, 2), seed=0)
    msj = [mean_squared_jerk(np.stack([p.sample() for _ in range(500)])) for p in (perlin, white)]
    assert msj[0] < 0.2 * msj[1]


def test_bad_input():
    with pytest.raises(ValueError, match="unknown actions_are 'speed'"):
        mean_squared_jerk(np.zeros(5), actions_are="speed")
    with pytest.raises(ValueError, match="at least 3 steps"):
        mean_squared_jerk(np.zeros((2, 3)), actions_are="velocity")
    with pytest.raises(ValueError, match="at least 2 steps"):
        mean_squared_jerk(np.float64(1.0))
    for bad in (0.0, -1.0, np.nan):
        with pytest.raises(ValueError, match="dt must be"):
            mean_squared_jerk(np.zeros(5), dt=bad)
