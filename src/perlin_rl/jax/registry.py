"""Build JAX noises by the kind names of `perlin_rl.noise`, and switch between them per lane.

`make_jax_noise` accepts the kinds and parameters of `make_noise`; `NoiseSwitch` lets one
vmapped program run several kinds side by side. gSDE is no noise process: the many-seed PPO
has it as a program of its own (`perlin_rl.jax.ppo.gsde`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp

from perlin_rl.jax.base import JaxNoise
from perlin_rl.jax.colored import ColoredNoise, HalfBetaNoise, PinkNoise
from perlin_rl.jax.compositions import DirtyPerlinNoise, HarmonicPerlinNoise
from perlin_rl.jax.ou import OUNoise
from perlin_rl.jax.perlin_process import PerlinNoise
from perlin_rl.jax.white import WhiteNoise
from perlin_rl.noise.kinds import NOISE_KINDS, NUMPY_ONLY
from perlin_rl.noise.registry import GSDE, check_param_names

_BY_KIND: dict[str, type[JaxNoise]] = {
    cls.kind: cls
    for cls in (
        WhiteNoise,
        PerlinNoise,
        HarmonicPerlinNoise,
        DirtyPerlinNoise,
        PinkNoise,
        HalfBetaNoise,
        ColoredNoise,
        OUNoise,
    )
}

# The kinds table (`noise/kinds.py`) decides the names and their order; numpy-only kinds aside.
_CLASSES: dict[str, type[JaxNoise]] = {
    kind: _BY_KIND[kind] for kind in NOISE_KINDS if kind not in NUMPY_ONLY
}
JAX_NOISE_KINDS: tuple[str, ...] = tuple(_CLASSES)
"""The noise kinds of `make_jax_noise`: those of the kinds table that are not numpy-only."""
JAX_EXPLORATIONS: tuple[str, ...] = (*JAX_NOISE_KINDS, GSDE)
"""Every exploration the many-seed PPO trains: the noise kinds, then gSDE."""


def make_jax_noise(kind: str, n_dims: int, **kwargs: Any) -> JaxNoise:
    """Build the JAX noise `kind` with the parameters `make_noise(kind, ...)` accepts.

    :param kind: one of JAX_NOISE_KINDS
    :param n_dims: the number of action dimensions
    :param kwargs: the parameters of that kind (see `perlin_rl.noise.noise_params(kind)`)
    :return: the noise
    """
    check_param_names(kind, kwargs, JAX_NOISE_KINDS)
    return _CLASSES[kind](n_dims, **kwargs)


class SwitchState(NamedTuple):
    """The state of every branch, and the branch that this lane uses.

    :ivar index: int32 scalar, the branch
    :ivar branches: the states of all branches
    """

    index: jax.Array
    branches: tuple[Any, ...]


@dataclass(frozen=True)
class NoiseSwitch:
    """Several noises behind one state, chosen by a (traced) index: vmap it over noises.

    Every branch advances each step and the index selects the output, so a lane costs the sum
    of the branches; that is small beside the policy's networks.

    :param noises: the branches, of one `n_dims`
    """

    noises: tuple[JaxNoise, ...]

    def __post_init__(self) -> None:
        dims = {noise.n_dims for noise in self.noises}
        if len(dims) != 1:
            raise ValueError(f"the noises of a switch need one n_dims, got {sorted(dims)}")

    @property
    def n_dims(self) -> int:
        """The number of action dimensions of every branch."""
        return self.noises[0].n_dims

    def init(self, key: jax.Array, n_envs: int, index: jax.Array) -> SwitchState:
        """Return the state of every branch, using branch `index`.

        Every branch starts from `key` itself: a lane's noise is a function of its key and its
        own branch alone, not of the other branches (their number or order), so a (noise,
        seed) lane draws the same noise in any sweep, whatever noises run beside it.

        :param key: a PRNG key
        :param n_envs: the number of envs
        :param index: int32 scalar, the branch used
        """
        states = tuple(n.init(key, n_envs) for n in self.noises)
        return SwitchState(jnp.asarray(index, jnp.int32), states)

    def sample(self, state: SwitchState) -> tuple[jax.Array, SwitchState]:
        """Advance every branch and return the chosen one's noise (n_envs, n_dims).

        :param state: the state
        """
        pairs = [n.sample(s) for n, s in zip(self.noises, state.branches, strict=True)]
        eps = jnp.stack([p[0] for p in pairs])[state.index]
        return eps, SwitchState(state.index, tuple(p[1] for p in pairs))

    def set_progress(self, state: SwitchState, progress_remaining: jax.Array) -> SwitchState:
        """Tell every branch the training's progress (a k_speed schedule follows it).

        :param state: the state
        :param progress_remaining: a float32 scalar, 1 at the start of training, 0 at its end
        """
        branches = tuple(
            n.set_progress(s, progress_remaining)
            for n, s in zip(self.noises, state.branches, strict=True)
        )
        return SwitchState(state.index, branches)

    def reset(self, state: SwitchState, done: jax.Array) -> SwitchState:
        """Restart the ended episodes in every branch.

        :param state: the state
        :param done: bool (n_envs,)
        """
        branches = tuple(n.reset(s, done) for n, s in zip(self.noises, state.branches, strict=True))
        return SwitchState(state.index, branches)
