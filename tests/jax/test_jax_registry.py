"""make_jax_noise and the JAX noises refuse what the numpy core refuses, in its wording."""

import jax
import pytest

from perlin_rl.jax import JAX_NOISE_KINDS, make_jax_noise
from perlin_rl.jax.ppo.trainer import train_many


@pytest.mark.parametrize("n_dims", [-2, 0, 2.5, True])
def test_make_jax_noise_refuses_a_bad_n_dims(n_dims: object) -> None:
    with pytest.raises(ValueError, match=rf"^n_dims must be an integer >= 1, got {n_dims!r}$"):
        make_jax_noise("perlin", n_dims=n_dims)


@pytest.mark.parametrize("kind", JAX_NOISE_KINDS)
def test_every_kind_refuses_a_bad_n_envs_at_init(kind: str) -> None:
    noise = make_jax_noise(kind, 2)
    with pytest.raises(ValueError, match=r"^n_envs must be an integer >= 1, got -3$"):
        noise.init(jax.random.key(0), -3)


def test_a_good_n_envs_still_inits() -> None:
    noise = make_jax_noise("perlin", 2)
    assert noise.sample(noise.init(jax.random.key(0), 3))[0].shape == (3, 2)


@pytest.mark.parametrize(
    ("seeds", "timesteps", "message"),
    [
        ([], 2048, r"^seeds must be a non-empty sequence of integers >= 0, got \[\]$"),
        ([-1], 2048, r"^seed must be an integer >= 0, got -1$"),
        ([0], 0, r"^timesteps must be an integer >= 1, got 0$"),
    ],
)
def test_train_many_refuses_bad_seeds_and_budgets_before_compiling(
    seeds: list[int], timesteps: int, message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        train_many("MountainCarContinuous-v0", ["white"], seeds=seeds, timesteps=timesteps)


def test_each_env_names_the_physics_that_steps_it() -> None:
    from importlib.metadata import version

    from perlin_rl.jax.envs import physics_of

    mujoco = f"MuJoCo {version('mujoco')}"
    assert physics_of("mazes/MazeStatic-v1") == f"{mujoco} on the host, with its contacts"
    assert physics_of("mazes/MazeStatic-v1", contacts=False).startswith("JAX, MuJoCo's step")
    assert (
        physics_of("mujocomaze/PointUMaze-v1", contacts=False)
        == f"{mujoco} on the host, contacts off"
    )
    assert physics_of("dmc/cheetah-run").startswith(f"envpool {version('envpool')}'s C++ port")
    assert physics_of("dmc/finger-turn_hard") == (
        f"dm_control {version('dm-control')} on {mujoco}, in host processes"
    )
    with pytest.raises(ValueError, match="no JAX version of env 'Pendulum-v1'"):
        physics_of("Pendulum-v1")
