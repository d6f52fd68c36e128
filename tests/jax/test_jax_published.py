"""The published code's noise options in JAX against the numpy processes (issue 11)."""

import dataclasses
import math
from collections.abc import Callable

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from perlin_rl.jax import U64, make_jax_noise
from perlin_rl.jax.block import SeededState
from perlin_rl.jax.perlin import MAX_EXACT_STEP, line_position, line_values
from perlin_rl.jax.registry import _CLASSES
from perlin_rl.noise import make_noise
from perlin_rl.noise.colored import colorednoise_variance
from perlin_rl.noise.lines import line_values as numpy_line_values
from perlin_rl.noise.registry import noise_params

PUBLISHED_PERLIN = {
    "field": "perlin-noise",
    "normalize": "constant",
    "restart": "never",
    "lines": "shared",
}


@pytest.mark.parametrize("kind", sorted(_CLASSES))
def test_every_kind_takes_numpys_parameters(kind: str) -> None:
    names = [f.name for f in dataclasses.fields(_CLASSES[kind]) if f.name != "n_dims"]
    # Pink and HalfBeta fix beta as a class default; numpy's do not take it at all.
    fixed = {"beta"} if kind in ("pink", "halfbeta") else set()
    assert set(names) - fixed == set(noise_params(kind))


@pytest.mark.parametrize("k_speed", [0.33, 0.05, 1 / 3, 2.7])
def test_line_position_is_the_float64_one_up_to_2_20(k_speed: float) -> None:
    steps = np.arange(0, MAX_EXACT_STEP, 37)
    column, fraction = line_position(jnp.asarray(steps, jnp.int32), k_speed)
    np.testing.assert_allclose(
        np.asarray(column) + np.asarray(fraction), steps * k_speed, rtol=0, atol=2e-7
    )
    assert np.all((np.asarray(fraction) >= 0) & (np.asarray(fraction) < 1))


@pytest.mark.parametrize("field", ["paper", "perlin-noise"])
def test_raw_lines_of_both_fields_match_numpy_far_out(field: str) -> None:
    # A counter that never restarts runs far: starts up to 600,000 steps.
    rng = np.random.default_rng(1)
    seeds = rng.integers(0, 2**64, size=4, dtype=np.uint64)
    start = rng.integers(0, 600_000, size=4)
    expected = numpy_line_values(seeds, start, 300, 0.33, math.pi % 1, 3, field)
    steps = start[None, :] + np.arange(300)[:, None]
    lane_seeds = U64.from_numpy(np.broadcast_to(seeds, steps.shape).copy())
    values = jax.jit(line_values, static_argnums=(2, 3, 4, 5))
    got = values(lane_seeds, jnp.asarray(steps, jnp.int32), 0.33, math.pi % 1, 3, field)
    np.testing.assert_allclose(np.asarray(got), expected, rtol=0, atol=3e-6)


@pytest.mark.parametrize(
    ("kind", "params"),
    [
        ("perlin", PUBLISHED_PERLIN),
        ("perlin", {"field": "perlin-noise", "restart": "never"}),
        ("perlin", {"normalize": "constant", "restart": "never", "lines": "shared"}),
        ("harmonic_perlin", {**PUBLISHED_PERLIN, "k_speed": 0.1}),
        ("dirty_perlin", PUBLISHED_PERLIN),
    ],
)
def test_published_perlin_is_numpys_and_ignores_episode_ends(
    kind: str, params: dict, twins: Callable[[str, dict], tuple]
) -> None:
    n_envs = 3
    proc, sample, reset, state = twins(kind, params)
    for t in range(300):
        eps, state = sample(state)
        # The constant normaliser multiplies by 20 / pi: float32 rounding of values up to 20.
        np.testing.assert_allclose(np.asarray(eps), proc.sample(), rtol=0, atol=2e-5)
        if t % 60 == 11:
            done = jnp.asarray([True, False, t % 120 == 11])
            after = reset(state, done)
            assert np.array_equal(after.seeds.to_numpy(), state.seeds.to_numpy())
            assert np.array_equal(np.asarray(after.steps), np.asarray(state.steps))
            state = after
            proc.reset(np.flatnonzero(np.asarray(done)))
    assert np.array_equal(np.asarray(state.steps), np.full(n_envs, 300))


def test_shared_lines_are_further_lines_of_env_0s_field() -> None:
    noise = make_jax_noise("perlin", 2, **PUBLISHED_PERLIN)
    wide = make_jax_noise("perlin", 6, **{**PUBLISHED_PERLIN, "lines": "per_env"})
    state = noise.init(jax.random.key(4), 3)
    one = SeededState(state.key, U64(state.seeds.hi[:1], state.seeds.lo[:1]), state.steps[:1])
    eps, _ = jax.jit(noise.sample)(state)
    six, _ = jax.jit(wide.sample)(one)
    np.testing.assert_array_equal(np.asarray(eps).reshape(1, 6), np.asarray(six))


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"lines": "shared"}, "lines='shared' needs restart='never'.*choose one of: never"),
        ({"field": "perlin"}, "unknown field 'perlin'; choose one of: paper, perlin-noise"),
        ({"normalize": "const"}, "unknown normalize 'const'; choose one of: poly, quantile"),
        ({"restart": "no"}, "unknown restart 'no'; choose one of: episode, never"),
        ({"lines": "all"}, "unknown lines 'all'; choose one of: per_env, shared"),
    ],
)
def test_bad_perlin_options_get_numpys_errors(change: dict, message: str) -> None:
    for build in (
        lambda: make_noise("perlin", (2, 2), **change),
        lambda: make_jax_noise("perlin", 2, **change),
    ):
        with pytest.raises(ValueError, match=message):
            build()


def test_bad_colored_options_get_numpys_errors() -> None:
    for change, message in [
        ({"variance": "package"}, "unknown variance 'package'; choose one of: unit, colorednoise"),
        ({"restart": "always"}, "unknown restart 'always'; choose one of: episode, never"),
    ]:
        with pytest.raises(ValueError, match=message):
            make_noise("pink", (2, 2), **change)
        with pytest.raises(ValueError, match=message):
            make_jax_noise("pink", 2, **change)


PUBLISHED_COLORED = {"seq_len": 1024, "restart": "never", "variance": "colorednoise"}


def _jax_colored(kind: str, n_envs: int, steps: int, params: dict) -> np.ndarray:
    noise = make_jax_noise(kind, 2, **params)

    def step(state: object, t: jax.Array) -> tuple[object, jax.Array]:
        eps, state = noise.sample(state)
        # Episode ends every 100 steps: with restart "never" they change nothing.
        return noise.reset(state, jnp.full(n_envs, t % 100 == 99)), eps

    _, eps = jax.jit(lambda s: jax.lax.scan(step, s, jnp.arange(steps)))(
        noise.init(jax.random.key(0), n_envs)
    )
    return np.asarray(eps)


def _numpy_colored(kind: str, n_envs: int, steps: int, params: dict) -> np.ndarray:
    proc = make_noise(kind, (n_envs, 2), seed=0, **params)
    out = []
    for t in range(steps):
        out.append(proc.sample().copy())
        if t % 100 == 99:
            proc.reset()
    return np.stack(out)


def _per_sequence(x: np.ndarray) -> dict[str, np.ndarray]:
    # One statistic per (env, dimension) sequence of one period (independent across sequences).
    seqs = x.reshape(x.shape[0], -1).T
    spectrum = np.abs(np.fft.rfft(seqs, axis=1)) ** 2 / seqs.shape[1]
    bands = [(1, 4), (4, 16), (16, 64), (64, 256), (256, 513)]
    return {
        "mean_square": np.mean(seqs**2, axis=1),
        "lag1": np.mean(seqs[:, 1:] * seqs[:, :-1], axis=1),
        **{f"band{lo}": spectrum[:, lo:hi].mean(axis=1) for lo, hi in bands},
    }


@pytest.mark.parametrize(("kind", "beta"), [("pink", 1.0), ("halfbeta", 0.5)])
def test_published_colored_cycles_one_sequence_with_numpys_law(kind: str, beta: float) -> None:
    n_envs, seq_len = 200, PUBLISHED_COLORED["seq_len"]
    ours = _jax_colored(kind, n_envs, 2 * seq_len, PUBLISHED_COLORED)
    # Drawn once and cycled: the second period repeats the first, resets notwithstanding.
    np.testing.assert_array_equal(ours[seq_len:], ours[:seq_len])
    theirs = _numpy_colored(kind, n_envs, seq_len, PUBLISHED_COLORED)
    ours_stats, theirs_stats = _per_sequence(ours[:seq_len]), _per_sequence(theirs)
    m = 2 * n_envs  # independent sequences on each side
    for name, ours_values in ours_stats.items():
        theirs_values = theirs_stats[name]
        # Two-sample z test at 4.5 sigma, the sigma from the sequences' own spread.
        sigma = math.sqrt((ours_values.var(ddof=1) + theirs_values.var(ddof=1)) / m)
        assert abs(ours_values.mean() - theirs_values.mean()) < 4.5 * sigma, name
    # The package's own variance, not 1: E[x^2] = colorednoise_variance (1.06 for pink).
    spread = ours_stats["mean_square"].std(ddof=1) / math.sqrt(m)
    assert (
        abs(ours_stats["mean_square"].mean() - colorednoise_variance(beta, seq_len)) < 4.5 * spread
    )


def test_the_default_restart_still_renews_at_episode_ends() -> None:
    params = {"seq_len": 64}
    noise = make_jax_noise("pink", 1, **params)
    sample = jax.jit(noise.sample)
    state = jax.jit(noise.init, static_argnums=1)(jax.random.key(2), 2)
    _, state = sample(state)
    before = np.asarray(state.sequences)
    state = jax.jit(noise.reset)(state, jnp.asarray([True, False]))
    _, state = sample(state)
    after = np.asarray(state.sequences)
    assert not np.array_equal(after[0], before[0]) and np.array_equal(after[1], before[1])
    assert np.asarray(state.steps).tolist() == [1, 2]
