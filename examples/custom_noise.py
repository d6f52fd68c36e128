"""Your own noise process plugged into PPO: a sample-and-hold noise that keeps each draw k steps.

Any subclass of `perlin_rl.noise.NoiseProcess` works where a kind name does. Its samples should
be marginally N(0, 1), since the policy scales them by its std.
Run: python examples/custom_noise.py [--timesteps 50000]
"""

from __future__ import annotations

import argparse
from collections.abc import Iterable
from typing import Any

# perlin_rl.sb3 first: it imports the old gym (pybullet's) quietly; SB3 would print its banner.
from perlin_rl.noise import NoiseProcess
from perlin_rl.sb3 import make_model

# isort: split
import numpy as np
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy


class HeldNoise(NoiseProcess):
    """N(0, 1) draws, each held for `hold` steps: marginally N(0, 1), piecewise constant.

    :param shape: (n_envs, action_dim)
    :param seed: seed of the numpy Generator
    :param hold: steps each draw is kept; 1 is white noise
    """

    kind = "held"

    def __init__(self, shape: tuple[int, ...], seed: int | None = None, hold: int = 8) -> None:
        super().__init__(shape, seed)
        self.hold = hold
        self._value = self._rng.standard_normal(self.shape, dtype=np.float32)
        self._age = np.zeros(self.n_envs, dtype=np.int64)  # steps since each env's last draw

    @property
    def params(self) -> dict[str, Any]:
        """The keyword arguments of the process."""
        return {"hold": self.hold}

    def sample(self) -> np.ndarray:
        """Return the held values, drawing anew for the envs whose hold ran out."""
        renew = self._age >= self.hold
        if renew.any():
            shape = (int(renew.sum()), *self.shape[1:])
            self._value[renew] = self._rng.standard_normal(shape, dtype=np.float32)
            self._age[renew] = 0
        self._age += 1
        return self._value.copy()

    def reset(self, indices: Iterable[int] | None = None) -> None:
        """Start new episodes: the envs named draw a fresh value at their next sample."""
        self._age[self._env_indices(indices)] = self.hold

    def _get_state(self) -> dict[str, Any]:
        return {"value": self._value.copy(), "age": self._age.copy()}

    def _set_state(self, state: dict[str, Any]) -> None:
        self._value, self._age = state["value"].copy(), state["age"].copy()


def main() -> None:
    """Train PPO exploring with HeldNoise and print its mean evaluation return."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=int, default=50_000)
    args = parser.parse_args()

    env = make_vec_env("Pendulum-v1", n_envs=4, seed=0)
    action_dim = env.action_space.shape[0]
    noise = HeldNoise((env.num_envs, action_dim), seed=0, hold=8)  # one stream per env
    model = make_model("PPO", env, noise=noise, seed=0, n_steps=256, batch_size=64)
    model.learn(args.timesteps)  # HeldNoise.reset is called at each env's episode end
    mean, std = evaluate_policy(model, env, n_eval_episodes=4)
    print(f"PPO with HeldNoise(hold=8): return {mean:.1f} +- {std:.1f}")


if __name__ == "__main__":
    main()
