import gymnasium as gym
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from perlin_rl.jax.envs import make_jax_env


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_steps_match_gymnasium_on_random_actions(seed: int) -> None:
    env, params = make_jax_env("MountainCarContinuous-v0")
    reference = gym.make("MountainCarContinuous-v0")
    obs, _ = reference.reset(seed=seed)
    _, state = env.reset(jax.random.key(seed), params)
    state = state.replace(position=jnp.float32(obs[0]), velocity=jnp.float32(obs[1]))
    step = jax.jit(env.step)
    rng = np.random.default_rng(seed)
    # Bang-bang phases swing the car into the left wall and up to the goal; random actions
    # (some out of bounds, which both clip) fill the rest.
    walls = 0
    for t in range(999):
        if t < 400:
            action = np.array([1.3 if np.sin(t / (14 + 3 * seed)) > 0 else -1.3], np.float32)
        else:
            action = rng.uniform(-1.5, 1.5, size=1).astype(np.float32)
        obs, reward, terminated, truncated, _ = reference.step(action)
        _, state, got_reward, got_term, got_trunc, info = step(
            jax.random.key(t), state, jnp.asarray(action), params
        )
        # On an episode end gymnax returns the reset observation and the final one in info.
        np.testing.assert_allclose(np.asarray(info["final_observation"]), obs, rtol=0, atol=1e-5)
        assert float(got_reward) == pytest.approx(reward, abs=1e-4)
        assert bool(got_term) == terminated and bool(got_trunc) == truncated
        assert bool(info["is_success"]) == terminated
        walls += obs[0] <= -1.2
        if terminated or truncated:
            break
    assert walls > 0 or terminated


def test_unknown_env_is_rejected() -> None:
    with pytest.raises(ValueError, match="choose one of: MountainCarContinuous-v0"):
        make_jax_env("Pendulum-v1")
