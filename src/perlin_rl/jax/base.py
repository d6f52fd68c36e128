"""The protocol of every JAX noise: three pure functions over an explicit state.

`init` makes the state of n envs, `sample` returns one step of noise and the next state,
`reset` restarts the envs whose done flag is set and `set_progress` follows the training's
progress (a k_speed schedule); all of them jit, vmap and scan.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import jax
import jax.numpy as jnp

from perlin_rl.noise.base import check_int_at_least

LANES_AXIS = "lanes"
"""The axis name under which `perlin_rl.jax.ppo.train_many` vmaps its lanes."""
DEVICES_AXIS = "devices"
"""The axis name under which `perlin_rl.jax.ppo.train_many` maps its lanes' shards over the
local devices (`jax.shard_map`)."""


def device_index() -> jax.Array:
    """Return the index of the device that runs this part of the program, 0 off the devices axis.

    A host callback takes it to find its device's own host state (e.g. a pool of envs), so
    each device's callbacks step its own state without waiting for the other devices.
    """
    try:
        return jax.lax.axis_index(DEVICES_AXIS)
    except NameError:  # not under train_many's shard_map
        return jnp.zeros((), jnp.int32)


def any_across_lanes(flag: jax.Array) -> jax.Array:
    """Return whether `flag` is set anywhere, over every lane when the lanes axis is bound.

    Under `jax.vmap(..., axis_name=LANES_AXIS)` the answer is one for all lanes, so a
    `lax.cond` on it stays a branch, taken or not, where a per-lane predicate makes XLA run
    both branches and select.

    :param flag: bool array
    """
    local = jnp.any(flag)
    try:
        return jax.lax.psum(local.astype(jnp.int32), LANES_AXIS) > 0
    except NameError:  # not under the lanes vmap
        return local


def check_n_envs(n_envs: object) -> int:
    """Return `n_envs` as an int if it is an integer >= 1, else raise ValueError.

    :param n_envs: the candidate number of envs of `JaxNoise.init`
    :return: the number as an int
    """
    return check_int_at_least(n_envs, "n_envs", 1)


@dataclass(frozen=True)
class JaxNoise:
    """A noise of `n_dims` action dimensions; frozen and hashable, so jit can close over it.

    :param n_dims: the number of action dimensions
    """

    kind: ClassVar[str]
    n_dims: int

    def __post_init__(self) -> None:
        check_int_at_least(self.n_dims, "n_dims", 1)

    def init(self, key: jax.Array, n_envs: int) -> Any:
        """Return the state of `n_envs` envs at the start of their first episode.

        :param key: a PRNG key
        :param n_envs: the number of envs
        """
        raise NotImplementedError

    def sample(self, state: Any) -> tuple[jax.Array, Any]:
        """Return the noise of the current step of every env, float32 (n_envs, n_dims).

        :param state: the state
        :return: the noise and the state of the next step
        """
        raise NotImplementedError

    def reset(self, state: Any, done: jax.Array) -> Any:
        """Restart the envs whose episode ended; the others are untouched.

        :param state: the state
        :param done: bool (n_envs,)
        """
        raise NotImplementedError

    def set_progress(self, state: Any, progress_remaining: jax.Array) -> Any:
        """Return the state after the training's progress changed (SB3's progress_remaining).

        A noise with a schedule (a Perlin kind's k_speed) takes its new speed; every other
        noise returns the state as it is.

        :param state: the state
        :param progress_remaining: a float32 scalar, 1 at the start of training, 0 at its end
        """
        return state
