"""The JAX v1 mazes against the MuJoCo env (`PerlinRL/MazeStatic-v1`, `MazeRandomGoal-v1`).

With contacts (the default) the JAX env steps MuJoCo's C physics on the host: whole episodes
equal the gymnasium env bit for bit in float64. With `contacts=False` the step is MuJoCo's
physics with no contact acting, in closed form (docs/jax.md): whole episodes are compared with
the gymnasium env whose MuJoCo contacts are switched off, and single steps from the real env's
state with the real env wherever its contacts did not act.
"""

from __future__ import annotations

import functools
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy import stats

import perlin_rl.envs  # noqa: F401  (registers the gymnasium ids)
from perlin_rl.envs.maze_layout import CORNERS, LAYOUT, START_CELL
from perlin_rl.envs.mujoco_maze.corners import CELL_SIZE
from perlin_rl.experiments.config.parsing import build_sweep_config
from perlin_rl.experiments.config.sweep_config import SweepConfig
from perlin_rl.experiments.engines.jax_engine import check_jax_sweep
from perlin_rl.jax.envs import JAX_ENV_IDS, make_jax_env
from perlin_rl.jax.ppo.evaluation import Evaluation
from perlin_rl.jax.ppo.trainer import train_many

MAZES = ("PerlinRL/MazeStatic-v1", "PerlinRL/MazeRandomGoal-v1")
# Whole episodes run in float64 (the env under jax.enable_x64): the same arithmetic as MuJoCo's
# but XLA's sin and cos, a few ulp from libm's (measured: 1.8e-14 at most over 8 seeds x 1000
# steps). In float32 (the trainer's), free-running episodes drift apart by rounding (about 3e-4
# after 500 steps) until a bounce decides otherwise (2 of 8 wall-seeking episodes), so float32 is
# compared one step at a time from the same state: within a few float32 ulp of the largest entry
# (velocities up to 10).
EPISODE_ATOL = 1e-10
STEP_ATOL = 1e-4


@functools.cache
def jitted(
    env_id: str, x64: bool = False, contacts: bool = False
) -> tuple[Any, Any, Callable, Callable]:
    """The JAX env, its params and its jitted step and reset, once per id, dtype and physics."""
    with jax.enable_x64(x64):
        env, params = make_jax_env(env_id, contacts=contacts)
    return env, params, jax.jit(env.step), jax.jit(env.reset)


@pytest.fixture
def x64() -> Any:
    """Float64 for the whole process: the host physics' callback runs on XLA's threads, which
    do not see `jax.enable_x64`'s thread-local context."""
    jax.config.update("jax_enable_x64", True)
    yield
    jax.config.update("jax_enable_x64", False)


def mujoco_env(env_id: str, contacts: bool) -> gym.Env:
    return gym.make(env_id, contacts=contacts)


def synced_state(
    env_id: str, reference: gym.Env, key: int, x64: bool = False, contacts: bool = False
) -> Any:
    """The JAX state of the MuJoCo env's state just after its reset (and its goal)."""
    _, params, _, reset = jitted(env_id, x64, contacts)
    _, state = reset(jax.random.key(key), params)
    ref = reference.unwrapped
    return state.replace(
        # Copies: a float64 array may be shared with MuJoCo's, which its next step overwrites.
        qpos=jnp.asarray(ref.data.qpos.copy(), dtype=float),
        qvel=jnp.asarray(ref.data.qvel.copy(), dtype=float),
        goal=jnp.asarray(ref.goals[0][:2].copy(), dtype=float),
        time=ref.t,
    )


def count_bounces(reference: gym.Env) -> list[int]:
    """Count the manual collision's bounces of a MuJoCo env (a counter in a list)."""
    collider = reference.unwrapped.collider
    resolve = collider.resolve
    count = [0]

    def counting(old: np.ndarray, new: np.ndarray, restitution: float) -> np.ndarray | None:
        out = resolve(old, new, restitution)
        count[0] += out is not None
        return out

    collider.resolve = counting
    return count


def wall_seeking_action(rng: np.random.Generator, t: int) -> np.ndarray:
    """Full-speed runs (into walls) alternating with random actions, some outside the box."""
    if (t // 40) % 2 == 0:
        return np.array([1.2, rng.uniform(-0.05, 0.05)], np.float32)
    return (rng.uniform(-1.3, 1.3, 2) * [1.0, 0.3]).astype(np.float32)


@pytest.mark.parametrize("env_id", MAZES)
@pytest.mark.parametrize("seed", [0, 4])
def test_whole_episodes_equal_mujoco_with_contacts_bit_for_bit(
    env_id: str, seed: int, x64: Any
) -> None:
    reference = mujoco_env(env_id, contacts=True)
    reference.reset(seed=seed)
    bounces = count_bounces(reference)
    rng = np.random.default_rng(seed)
    _, params, step, _ = jitted(env_id, x64=True, contacts=True)
    state = synced_state(env_id, reference, seed, x64=True, contacts=True)
    contacts = 0
    for t in range(1000):
        action = wall_seeking_action(rng, t)
        obs, reward, terminated, truncated, info = reference.step(action)
        contacts += reference.unwrapped.data.ncon > 0
        _, state, got_reward, got_term, got_trunc, got_info = step(
            jax.random.key(t), state, jnp.asarray(action), params
        )
        final = np.asarray(got_info["final_observation"])
        assert final.dtype == np.float64
        # MuJoCo's contact dynamics grow any last-bit difference into another path within
        # tens of steps (the floor's contact switches on the heading's last bits), so only
        # equality holds over a whole episode.
        np.testing.assert_array_equal(final, obs)
        assert float(got_reward) == reward
        assert (bool(got_term), bool(got_trunc)) == (terminated, truncated)
        assert bool(got_info["is_success"]) == info["is_success"]
        if terminated or truncated:
            break
    assert truncated and t == 999
    assert bounces[0] > 300 and contacts > 900


def test_episodes_go_on_through_resets_as_gymnasium_s(x64: Any) -> None:
    # A driven path to the goal terminates; the auto-reset state (its warm start forwarded at
    # the next step, as gymnasium's reset does) then runs on as the reference after its reset.
    env_id = MAZES[0]
    reference = mujoco_env(env_id, contacts=True)
    obs, info = reference.reset(seed=2)
    _, params, step, _ = jitted(env_id, x64=True, contacts=True)
    state = synced_state(env_id, reference, 2, x64=True, contacts=True)
    waypoints = path_to(info["goal"])
    for t in range(400):
        while len(waypoints) > 1 and np.hypot(*(waypoints[0] - obs[:2])) < 0.3:
            waypoints.pop(0)
        action = drive(obs, waypoints[0])
        obs, _, terminated, _, info = reference.step(action)
        _, state, got_reward, got_term, _, got_info = step(
            jax.random.key(t), state, jnp.asarray(action), params
        )
        np.testing.assert_array_equal(np.asarray(got_info["final_observation"]), obs)
        if terminated:
            break
    assert terminated and bool(got_term) and float(got_reward) == 1.0
    assert bool(state.settle) and int(state.time) == 0
    obs, _ = reference.reset(seed=3)
    ref = reference.unwrapped
    state = state.replace(
        qpos=jnp.asarray(ref.data.qpos.copy()), qvel=jnp.asarray(ref.data.qvel.copy())
    )
    rng = np.random.default_rng(3)
    for t in range(200):
        action = wall_seeking_action(rng, t)
        obs = reference.step(action)[0]
        _, state, *_, got_info = step(jax.random.key(t), state, jnp.asarray(action), params)
        np.testing.assert_array_equal(np.asarray(got_info["final_observation"]), obs)


@pytest.mark.parametrize("env_id", MAZES)
@pytest.mark.parametrize("seed", [0, 4])
def test_whole_episodes_equal_mujoco_without_contacts(env_id: str, seed: int) -> None:
    reference = mujoco_env(env_id, contacts=False)
    reference.reset(seed=seed)
    bounces = count_bounces(reference)
    rng = np.random.default_rng(seed)
    with jax.enable_x64(True):
        _, params, step, _ = jitted(env_id, x64=True)
        state = synced_state(env_id, reference, seed, x64=True)
        for t in range(1000):
            action = wall_seeking_action(rng, t)
            obs, reward, terminated, truncated, info = reference.step(action)
            _, state, got_reward, got_term, got_trunc, got_info = step(
                jax.random.key(t), state, jnp.asarray(action), params
            )
            final = np.asarray(got_info["final_observation"])
            assert final.dtype == np.float64
            np.testing.assert_allclose(final, obs, rtol=0, atol=EPISODE_ATOL)
            assert float(got_reward) == pytest.approx(reward, abs=1e-12)
            assert (bool(got_term), bool(got_trunc)) == (terminated, truncated)
            assert bool(got_info["is_success"]) == info["is_success"]
            if terminated or truncated:
                break
    assert truncated and t == 999
    assert bounces[0] > 300


@pytest.mark.parametrize("env_id", MAZES)
def test_single_steps_equal_real_mujoco_where_its_contacts_do_not_act(env_id: str) -> None:
    _, params, step, _ = jitted(env_id)
    real, free = mujoco_env(env_id, contacts=True), mujoco_env(env_id, contacts=False)
    real.reset(seed=5)
    free.reset(seed=5)
    free.unwrapped.goals = real.unwrapped.goals
    rng = np.random.default_rng(5)
    agree = 0
    for t in range(600):
        action = wall_seeking_action(rng, t)
        r, f = real.unwrapped, free.unwrapped
        f.set_state(r.data.qpos.copy(), r.data.qvel.copy())
        f.t = r.t
        state = synced_state(env_id, real, t)
        obs = real.step(action)[0]
        free_obs = free.step(action)[0]
        got = np.asarray(
            step(jax.random.key(t), state, jnp.asarray(action), params)[-1]["final_observation"]
        )
        # The JAX step is MuJoCo's without contacts from any state the real env reaches
        # (velocities up to the clip of 10, which only contacts produce) ...
        np.testing.assert_allclose(got, free_obs, rtol=0, atol=STEP_ATOL)
        if np.abs(obs - free_obs).max() <= 1e-12:
            # ... and so the real env's wherever its contacts did not act.
            np.testing.assert_allclose(got, obs, rtol=0, atol=STEP_ATOL)
            agree += 1
    assert agree > 100


@pytest.mark.parametrize("qvel", [(15.0, -12.0, 11.0), (-30.0, 4.0, -10.5)])
def test_velocities_are_clipped_before_the_physics_step(qvel: tuple[float, float, float]) -> None:
    _, params, step, _ = jitted(MAZES[0])
    reference = mujoco_env(MAZES[0], contacts=False)
    reference.reset(seed=0)
    reference.unwrapped.set_state(np.array([0.3, -0.2, 1.0]), np.array(qvel))
    state = synced_state(MAZES[0], reference, 0)
    action = np.array([0.5, 0.1], np.float32)
    obs = reference.step(action)[0]
    got = step(jax.random.key(0), state, jnp.asarray(action), params)[-1]["final_observation"]
    # The spin stays at the clip; the off-centre mass pulls the origin by at most
    # dt * spin^2 * |com| = 0.02 * 100 * 0.0426 within the step.
    assert abs(obs[5]) == 10.0 and np.abs(obs[3:5]).max() <= 10.0 + 0.09
    np.testing.assert_allclose(np.asarray(got), obs, rtol=0, atol=STEP_ATOL)


def path_to(corner: str) -> list[np.ndarray]:
    """The cell centres (world x, y) of a shortest path from the start to a corner."""
    (sr, sc), goal = START_CELL, CORNERS[corner]
    previous = {START_CELL: START_CELL}
    queue = deque([START_CELL])
    while queue:
        cell = queue.popleft()
        for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            nxt = (cell[0] + dr, cell[1] + dc)
            if LAYOUT[nxt[0]][nxt[1]] != "#" and nxt not in previous:
                previous[nxt] = cell
                queue.append(nxt)
    cells = [goal]
    while cells[-1] != START_CELL:
        cells.append(previous[cells[-1]])
    return [np.array([(c - sc) * CELL_SIZE, (sr - r) * CELL_SIZE]) for r, c in reversed(cells)]


def drive(obs: np.ndarray, waypoint: np.ndarray) -> np.ndarray:
    """Turn towards the waypoint, then move forward to it."""
    to = waypoint - obs[:2]
    turn = (np.arctan2(to[1], to[0]) - obs[2] + np.pi) % (2 * np.pi) - np.pi
    forward = min(1.0, float(np.hypot(*to))) if abs(turn) < 0.25 else 0.0
    return np.array([forward, np.clip(turn, -0.25, 0.25)], np.float32)


@pytest.mark.parametrize("env_id", MAZES)
def test_driving_to_the_goal_terminates_with_success(env_id: str) -> None:
    _, params, step, _ = jitted(env_id)
    reference = mujoco_env(env_id, contacts=False)
    obs, info = reference.reset(seed=1)
    waypoints = path_to(info["goal"])
    state = synced_state(env_id, reference, 1)
    for t in range(300):
        while len(waypoints) > 1 and np.hypot(*(waypoints[0] - obs[:2])) < 0.3:
            waypoints.pop(0)
        action = drive(obs, waypoints[0])
        obs, reward, terminated, _, info = reference.step(action)
        _, state, got_reward, got_term, _, got_info = step(
            jax.random.key(t), state, jnp.asarray(action), params
        )
        assert bool(got_term) == terminated
        if terminated:
            break
    assert terminated and info["is_success"] and bool(got_info["is_success"])
    assert float(got_reward) == reward == 1.0


def check_reset_law(qpos: np.ndarray, qvel: np.ndarray, goals: np.ndarray, random: bool) -> None:
    """MujocoMaze's reset: qpos uniform in +-0.1, qvel normal with sd 0.1, the goal corner."""
    n = len(qpos)
    # Means within 4 standard errors; standard deviations within 4 of theirs (sd / sqrt(2n)
    # for the normal, about sd * 0.9 / sqrt(n) for the uniform, whose kurtosis is 1.8).
    assert np.all(np.abs(qpos) <= 0.1) and np.all(np.abs(qpos).max(0) > 0.099)
    uniform_sd = 0.1 / np.sqrt(3)
    assert np.all(np.abs(qpos.mean(0)) < 4 * uniform_sd / np.sqrt(n))
    assert np.all(np.abs(qpos.std(0) - uniform_sd) < 4 * 0.9 * uniform_sd / np.sqrt(n))
    assert np.all(np.abs(qvel.mean(0)) < 4 * 0.1 / np.sqrt(n))
    assert np.all(np.abs(qvel.std(0) - 0.1) < 4 * 0.1 / np.sqrt(2 * n))
    corners, counts = np.unique(goals, axis=0, return_counts=True)
    if random:
        # Each of the three corners with probability 1/3: within 4 standard errors.
        assert len(corners) == 3
        assert np.all(np.abs(counts / n - 1 / 3) < 4 * np.sqrt(2 / 9 / n))
    else:
        np.testing.assert_array_equal(corners, [[6 * CELL_SIZE, 6 * CELL_SIZE]])


@pytest.mark.parametrize("env_id", MAZES)
def test_reset_follows_mujoco_mazes_reset_law(env_id: str) -> None:
    env, params, _, _ = jitted(env_id)
    random = env_id.endswith("RandomGoal-v1")
    keys = jax.random.split(jax.random.key(0), 4000)
    obs, state = jax.vmap(env.reset, in_axes=(0, None))(keys, params)
    goals = np.asarray(state.goal, np.float64)
    check_reset_law(np.asarray(state.qpos, np.float64), np.asarray(state.qvel), goals, random)
    if random:
        np.testing.assert_array_equal(np.asarray(obs[:, 7:]), goals)
    # The gymnasium env passes the same check, on the same corners.
    reference = mujoco_env(env_id, contacts=True)
    draws = []
    for seed in range(2000):
        ref_obs, _ = reference.reset(seed=seed)
        draws.append((ref_obs[:3], ref_obs[3:6], reference.unwrapped.goals[0][:2]))
    ref_qpos, ref_qvel, ref_goals = map(np.array, zip(*draws, strict=True))
    check_reset_law(ref_qpos, ref_qvel, ref_goals, random)
    assert {tuple(g) for g in goals} == {tuple(g) for g in ref_goals}
    assert obs.shape[1:] == reference.observation_space.shape
    box = env.action_space(params)
    np.testing.assert_array_equal(np.asarray(box.low), reference.action_space.low)
    np.testing.assert_array_equal(np.asarray(box.high), reference.action_space.high)
    space = env.observation_space(params)
    np.testing.assert_allclose(np.asarray(space.low), reference.observation_space.low, rtol=1e-6)
    np.testing.assert_allclose(np.asarray(space.high), reference.observation_space.high, rtol=1e-6)


@pytest.mark.parametrize("contacts", [True, False])
def test_jit_and_vmap_over_many_envs(contacts: bool) -> None:
    env, params, _, _ = jitted(MAZES[1], contacts=contacts)
    n = 64
    keys = jax.random.split(jax.random.key(3), n)
    _, state = jax.vmap(env.reset, in_axes=(0, None))(keys, params)

    @jax.jit
    def rollout(state: Any, key: jax.Array) -> tuple[Any, jax.Array]:
        def one(carry: Any, k: jax.Array) -> tuple[Any, jax.Array]:
            actions = jax.random.uniform(k, (n, 2), minval=-1.0, maxval=1.0)
            keys = jax.random.split(k, n)
            obs, carry, *_ = jax.vmap(env.step, in_axes=(0, 0, 0, None))(
                keys, carry, actions, params
            )
            return carry, obs

        return jax.lax.scan(one, state, jax.random.split(key, 50))

    state, obs = rollout(state, jax.random.key(4))
    assert obs.shape == (50, n, 9)
    assert np.isfinite(np.asarray(obs)).all()
    space = env.observation_space(params)
    xy = np.asarray(obs[..., :2])
    assert np.all(xy >= np.asarray(space.low[:2])) and np.all(xy <= np.asarray(space.high[:2]))
    assert np.all(np.asarray(state.time) == 50)


def test_unknown_id_is_rejected() -> None:
    assert set(MAZES) <= set(JAX_ENV_IDS)
    with pytest.raises(
        ValueError,
        match=r"'PerlinRL/MazeStatic-v0'.*PerlinRL/MazeStatic-v1, PerlinRL/MazeRandomGoal-v1",
    ):
        make_jax_env("PerlinRL/MazeStatic-v0")


def test_the_jax_engine_accepts_the_mazes() -> None:
    config = SweepConfig(envs=list(MAZES), noises=["perlin", "white"], seeds=2)
    check_jax_sweep(config)


@pytest.mark.parametrize(
    "name",
    [
        "jax_maze_v1_static_scale",
        "jax_maze_v1_random_goal_scale",
        "jax_maze_v1_static_scale_gsde",
        "jax_maze_v1_random_goal_scale_gsde",
        "fig7_maze_v1_static",
        "fig7_maze_v1_random_goal",
    ],
)
def test_the_committed_maze_configs_pass_the_engines_check(name: str) -> None:
    # Their envs are the suite's ids, "mazes/<task>", as the SB3 configs write them.
    config = build_sweep_config(Path(__file__).parents[2] / "experiments" / f"{name}.yaml")
    assert all(env.startswith("mazes/") for env in config.envs)
    check_jax_sweep(config)


def test_suite_ids_make_the_same_env() -> None:
    for gym_id in MAZES:
        task = gym_id.removeprefix("PerlinRL/")
        env, _ = make_jax_env(f"mazes/{task}")
        assert type(env) is type(make_jax_env(gym_id)[0])
        assert env.random_goal == make_jax_env(gym_id)[0].random_goal
    with pytest.raises(ValueError, match=r"unknown env 'mazes/Nope-v1'; suite 'mazes' holds"):
        make_jax_env("mazes/Nope-v1")


def clipped_normal_second_moment(c: float) -> float:
    """E[clip(Z, -c, c)^2] of a standard normal Z."""
    inside = 2 * stats.norm.cdf(c) - 1
    return inside - 2 * c * stats.norm.pdf(c) + c**2 * (1 - inside)


@pytest.mark.slow
def test_train_many_on_the_maze_is_finite_and_seeded() -> None:
    # Seeds 0 and 1, then the same seeds again in a second call of the compiled program (4
    # lanes a call): the second run starts from its lanes' keys alone (its host envs too).
    parts: list[list[tuple[int, int]]] = []

    def keep(lanes: list[tuple[int, int]], _: Evaluation) -> None:
        parts.append(lanes)

    twice = train_many(
        "PerlinRL/MazeStatic-v1",
        ["perlin", "white"],
        [0, 1, 0, 1],
        timesteps=2048,
        eval_every=2048,
        eval_episodes=2,
        n_envs=1,
        max_lanes=4,
        on_part=keep,
    )
    assert [sorted({s for _, s in lanes}) for lanes in parts] == [[0, 1], [2, 3]]
    for field in twice.evaluations:
        values = np.asarray(field)
        assert values.shape == (2, 4, 2)
        np.testing.assert_array_equal(values[:, 2:], values[:, :2])
    ev = Evaluation(*(np.asarray(field)[:, :2] for field in twice.evaluations))
    for field in (ev.return_mean, ev.stochastic_return_mean, ev.success_rate, ev.msj):
        assert np.isfinite(field).all()
    # Sparse reward: -0.0001 per step for up to 1000 steps (summed in float32), plus 1 on
    # reaching the goal.
    returns = ev.stochastic_return_mean
    assert np.all((returns >= -0.1 - 1e-5) & (returns <= 1.0))
    # The two seeds' noisy evaluation episodes go different ways.
    assert not np.array_equal(ev.msj[:, 0], ev.msj[:, 1])
    # The Point's actions are velocities: its jerk is the second difference of the executed
    # actions (as the SB3 harness takes it). Untrained (mean about 0, std 1), white noise
    # clipped to the box gives 6 Var(a) per dimension, 3 (v_forward + v_turn) over both;
    # the first difference would give a third of it. 2 episodes of about 1000 steps: within 15 %.
    expected = 3 * sum(clipped_normal_second_moment(c) for c in (1.0, 0.25))
    white_start = ev.msj[1, :, 0]
    np.testing.assert_allclose(white_start, expected, rtol=0.15)
