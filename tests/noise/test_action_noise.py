"""The body of the drop-ins' action noises: sigma's checks and the scaled steps."""

from __future__ import annotations

import numpy as np
import pytest

from perlin_rl.noise import make_noise
from perlin_rl.noise.action_noise import ScaledProcessSteps, check_action_sigma


class _Steps(ScaledProcessSteps):
    def __init__(self, sigma: float) -> None:
        self.process = make_noise("perlin", (2, 3), seed=0)
        self.sigma = check_action_sigma(self.process, sigma)


def test_steps_are_sigma_times_the_process_and_resets_reach_it():
    steps, reference = _Steps(0.5), make_noise("perlin", (2, 3), seed=0)
    assert steps.n_envs == 2
    np.testing.assert_allclose(steps(), 0.5 * reference.sample())
    steps.reset([1])
    reference.reset([1])
    np.testing.assert_allclose(steps(), 0.5 * reference.sample())


@pytest.mark.parametrize(
    ("sigma", "message"),
    [(-1.0, r"finite and > 0"), ([0.1, 0.2], r"one value per action dimension \(3\)")],
)
def test_a_bad_sigma_is_named(sigma, message):
    with pytest.raises(ValueError, match=message):
        check_action_sigma(make_noise("white", (2, 3), seed=0), sigma)
