"""MountainCarContinuous-v0 in JAX: gymnax's port with gymnasium's left-wall rule restored.

gymnax 1.1 zeroes a negative velocity at the goal (a no-op, since the goal terminates) instead
of at the left wall as gymnasium does, so a car that hits the wall kept rolling into it.
"""

from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp
from gymnax.environments.classic_control.continuous_mountain_car import (
    ContinuousMountainCar,
    EnvParams,
    EnvState,
)


class MountainCarContinuous(ContinuousMountainCar):
    """Gymnasium's MountainCarContinuous-v0 (999-step limit) on gymnax's interface.

    Observation (position, velocity); action a force in [-1, 1] (clipped); reward
    -0.1 a^2 per step (of the unclipped action, as gymnasium) and +100 on reaching
    position >= 0.45 with velocity >= 0, which terminates; truncation after 999 steps.
    """

    def step_env(
        self, key: jax.Array, state: EnvState, action: jax.Array, params: EnvParams
    ) -> tuple[jax.Array, EnvState, jax.Array, jax.Array, dict[str, Any]]:
        """Advance one step as gymnasium's `step` does (float32 state).

        :param key: unused (the dynamics are deterministic)
        :param state: the car's state
        :param action: array (1,)
        :param params: the env's parameters
        :return: (obs, state, reward, terminated, info)
        """
        action = jnp.reshape(action, ())
        force = jnp.clip(action, params.min_action, params.max_action)
        velocity = (
            state.velocity + force * params.power - jnp.cos(3 * state.position) * params.gravity
        )
        velocity = jnp.clip(velocity, -params.max_speed, params.max_speed)
        position = jnp.clip(state.position + velocity, params.min_position, params.max_position)
        velocity = jnp.where((position == params.min_position) & (velocity < 0), 0.0, velocity)
        terminated = (position >= params.goal_position) & (velocity >= params.goal_velocity)
        reward = -0.1 * action**2 + 100.0 * terminated
        state = EnvState(position=position, velocity=velocity, time=state.time + 1)
        return self.get_obs(state), state, reward, terminated, {"is_success": terminated}
