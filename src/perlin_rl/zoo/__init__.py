"""Appendix C's PPO presets as RL Zoo hyperparameters, one module per noise of the paper.

``python -m rl_zoo3.train --algo ppo --env ENV --conf-file perlin_rl.zoo.perlin`` (or ``.white``,
``.gsde``, ``.pink``, ``.halfbeta``); see docs/sb3.md.
"""

from __future__ import annotations

from typing import Any

from perlin_rl.envs import SUITE_SPECS, noise_kwargs, normalization, preset, table

ZOO_SUITES = ("mountaincar", "mazes", "mujocomaze", "dmc")
"""The suites whose envs are gymnasium ids the Zoo can make. PyBullet's and Meta-World's are
built by our compatibility layers, not by ``gymnasium.make``, and Meta-World's clip schedule is
a callable, which the Zoo's schedule parser rejects (it takes numbers and ``"lin_<x>"``)."""

N_TIMESTEPS = 1_000_000
"""The Zoo's ``n_timesteps`` of every entry: the paper states no budget; override it with ``-n``."""

NOISY_POLICY = "perlin_rl.sb3.NoisyActorCriticPolicy"
"""The policy of every noise but gSDE, by the dotted name the Zoo imports."""

NOISE_RESETS = "perlin_rl.sb3.AttachNoiseResets"
"""The ``callback`` of every noisy entry: the Zoo builds the model itself, so this callback makes
the one call (``attach_noise_resets``) that restarts each env's noise at its episode end."""

FLATTEN = "gymnasium.wrappers.FlattenObservation"
"""The ``env_wrapper`` of every entry: Dict observations (mazes, DMC) flat for the MLP policy, as
``make_env`` flattens them; on a Box observation space it changes nothing."""


def zoo_entry(suite: str, noise: str = "perlin", n_timesteps: int = N_TIMESTEPS) -> dict[str, Any]:
    """Return one env's RL Zoo hyperparameters: the suite's appendix C table for a noise.

    The PPO arguments come from :func:`perlin_rl.envs.preset`, the noise's own parameters from
    :func:`perlin_rl.envs.noise_kwargs` and the VecNormalize settings from
    :func:`perlin_rl.envs.normalization`, so the numbers have one home. gSDE is SB3's own
    (``MlpPolicy`` with ``use_sde=True``); every other noise is ``NoisyActorCriticPolicy``.

    :param suite: a suite name, ``"base"`` or a table name, as :func:`perlin_rl.envs.preset`
        takes
    :param noise: a noise of :data:`perlin_rl.envs.PAPER_NOISES` or any kind of
        ``perlin_rl.noise.NOISE_KINDS``
    :param n_timesteps: the Zoo's training budget
    :return: a dict of the Zoo's keys (``policy``, ``n_envs``, ``n_timesteps``, ``normalize``,
        ``env_wrapper``) and PPO's keyword arguments
    """
    algo_kwargs = preset(suite, noise=noise)
    own = noise_kwargs(suite, noise=noise)
    if noise == "gsde":
        policy = "MlpPolicy"
        algo_kwargs.update(use_sde=True, **own)
    else:
        policy = NOISY_POLICY
        algo_kwargs["callback"] = NOISE_RESETS
        algo_kwargs["policy_kwargs"] = {
            **algo_kwargs["policy_kwargs"],
            "noise": noise,
            "noise_kwargs": own or None,
        }
    return {
        "policy": policy,
        "n_envs": table(suite).n_envs,
        "n_timesteps": n_timesteps,
        "normalize": normalization(suite),
        "env_wrapper": FLATTEN,
        **algo_kwargs,
    }


def zoo_hyperparams(noise: str = "perlin", n_timesteps: int = N_TIMESTEPS) -> dict[str, Any]:
    """Return the Zoo's ``hyperparams`` dict for a noise: every env of :data:`ZOO_SUITES`.

    Keys are gymnasium ids (``"MountainCarContinuous-v0"``, ``"PerlinRL/MazeStatic-v0"``,
    ``"dm_control/cheetah-run-v0"``, ...) and ``"default"``, the base table, which the Zoo uses
    for any other env. To train another kind, write a module of your own holding
    ``hyperparams = zoo_hyperparams("harmonic_perlin")`` and pass its name to ``--conf-file``.

    :param noise: as :func:`zoo_entry` takes
    :param n_timesteps: the Zoo's training budget of every entry
    :return: the dict, one entry per env id
    """
    entries = {
        spec.gym_id(task): zoo_entry(name, noise, n_timesteps)
        for name in ZOO_SUITES
        for spec in (SUITE_SPECS[name],)
        for task in spec.tasks
    }
    return {**entries, "default": zoo_entry("base", noise, n_timesteps)}


__all__ = ["FLATTEN", "NOISY_POLICY", "N_TIMESTEPS", "ZOO_SUITES", "zoo_entry", "zoo_hyperparams"]
