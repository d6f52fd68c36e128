"""The PPO arguments a config may set, and the ranges SB3's PPO needs of them.

Checked when a config is validated, so a bad value is one line before any run starts.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from functools import cache
from typing import Any

# Arguments of PPO that the harness sets itself, so a config may not.
_RESERVED_PPO_ARGS = frozenset(
    {"self", "policy", "env", "seed", "tensorboard_log", "verbose", "_init_setup_model"}
    | {"use_sde", "sde_sample_freq"}
)
_RESERVED_POLICY_ARGS = frozenset(
    {"self", "observation_space", "action_space", "lr_schedule", "use_sde", "kwargs"}
    | {"noise", "noise_kwargs"}
)


def _positive(value: Any) -> bool:
    return value > 0


def _unit(value: Any) -> bool:
    return 0 <= value <= 1


def _non_negative(value: Any) -> bool:
    return value >= 0


# name -> (the test, what it says, whether a callable schedule is allowed, whether None is).
_RANGES: dict[str, tuple[Callable[[Any], bool], str, bool, bool]] = {
    "n_steps": (_positive, "an int > 0", False, False),
    "batch_size": (lambda v: v > 1, "an int > 1", False, False),
    "n_epochs": (_positive, "an int > 0", False, False),
    "learning_rate": (_positive, "a number > 0 or a schedule", True, False),
    "gamma": (_unit, "a number in [0, 1]", False, False),
    "gae_lambda": (_unit, "a number in [0, 1]", False, False),
    "clip_range": (_positive, "a number > 0 or a schedule", True, False),
    "clip_range_vf": (_positive, "None, a number > 0 or a schedule", True, True),
    "ent_coef": (_non_negative, "a number >= 0", False, False),
    "vf_coef": (_non_negative, "a number >= 0", False, False),
    "max_grad_norm": (_positive, "a number > 0", False, False),
    "target_kl": (_positive, "None or a number > 0", False, True),
}
_INTEGERS = ("n_steps", "batch_size", "n_epochs")


@cache
def ppo_arguments() -> tuple[str, ...]:
    """Return the PPO arguments a config may set in `algo_kwargs`.

    :return: the names of `stable_baselines3.PPO.__init__` minus those the harness sets
    """
    from stable_baselines3 import PPO

    return tuple(p for p in inspect.signature(PPO).parameters if p not in _RESERVED_PPO_ARGS)


@cache
def policy_arguments() -> tuple[str, ...]:
    """Return the policy arguments a config may set in `algo_kwargs.policy_kwargs`.

    :return: the names of `ActorCriticPolicy.__init__` and the noisy policy's own (`std`),
        minus those the harness sets
    """
    from stable_baselines3.common.policies import ActorCriticPolicy

    from perlin_rl.sb3.policies import noisy_policy_arguments

    names = [*inspect.signature(ActorCriticPolicy).parameters, *noisy_policy_arguments()]
    return tuple(p for p in names if p not in _RESERVED_POLICY_ARGS)


def check_ppo_ranges(algo_kwargs: Mapping[str, Any], n_envs: int) -> None:
    """Check the PPO arguments of a config against the ranges SB3's PPO asserts or needs.

    :param algo_kwargs: the config's PPO arguments (the preset's are valid)
    :param n_envs: the parallel envs (a rollout of n_steps * n_envs must hold 2 samples)
    :raises ValueError: naming the argument, its value and the allowed range
    """
    for name, value in algo_kwargs.items():
        if name not in _RANGES:
            continue
        test, allowed, schedule, optional = _RANGES[name]
        if (value is None and optional) or (callable(value) and schedule):
            continue
        is_number = isinstance(value, int | float) and not isinstance(value, bool)
        if name in _INTEGERS:
            is_number = isinstance(value, int) and not isinstance(value, bool)
        if not is_number or not test(value):
            raise ValueError(f"algo_kwargs.{name} must be {allowed}, got {value!r}")
    n_steps = algo_kwargs.get("n_steps")
    if isinstance(n_steps, int) and n_steps * n_envs < 2:
        raise ValueError(f"algo_kwargs.n_steps * n_envs must be > 1, got {n_steps} * {n_envs}")
