"""White noise: i.i.d. N(0, 1), a mean squared jerk of 2."""

import numpy as np

from perlin_rl.metrics import mean_squared_jerk
from perlin_rl.noise import make_noise


def test_white_is_iid_standard_normal_with_msj_two():
    proc = make_noise("white", (10, 10), seed=0)
    x = np.stack([proc.sample() for _ in range(2000)])
    # 200000 values: sd of the mean 0.0022, of the std 0.0016.
    assert abs(x.mean()) < 0.011
    assert abs(x.std() - 1) < 0.008
    # Jerk a_t - a_{t-1} ~ N(0, 2): Var(j^2) = 8, neighbours share a term (cov 2), so the
    # mean of 199900 squares has sd sqrt(12 / 199900) = 0.0077; 0.04 is 5 sd.
    assert abs(mean_squared_jerk(x) - 2) < 0.04
    assert proc.params == {}
