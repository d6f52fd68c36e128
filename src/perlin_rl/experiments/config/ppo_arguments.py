"""The PPO arguments a config may set, and the ranges SB3's PPO needs of them.

Checked when a config is validated, so a bad value is one line before any run starts.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from functools import cache
from typing import Any

from perlin_rl.noise.choices import choice_error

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


@cache
def _classes() -> dict[str, tuple[type, dict[str, type]]]:
    # The policy arguments SB3 takes as classes: the base they must subclass, and the names a
    # YAML config gives them by (the rl-zoo's names for activations).
    import torch as th
    from stable_baselines3.common import torch_layers

    activations = {
        "tanh": th.nn.Tanh,
        "relu": th.nn.ReLU,
        "elu": th.nn.ELU,
        "leaky_relu": th.nn.LeakyReLU,
        "gelu": th.nn.GELU,
        "silu": th.nn.SiLU,
        "selu": th.nn.SELU,
        "sigmoid": th.nn.Sigmoid,
    }
    optimizers = {
        "adam": th.optim.Adam,
        "adamw": th.optim.AdamW,
        "rmsprop": th.optim.RMSprop,
        "sgd": th.optim.SGD,
    }
    extractors = {
        "flatten": torch_layers.FlattenExtractor,
        "nature_cnn": torch_layers.NatureCNN,
        "combined": torch_layers.CombinedExtractor,
    }
    return {
        "activation_fn": (th.nn.Module, activations),
        "optimizer_class": (th.optim.Optimizer, optimizers),
        "features_extractor_class": (torch_layers.BaseFeaturesExtractor, extractors),
    }


_FLAGS = (
    "ortho_init",
    "full_std",
    "use_expln",
    "squash_output",
    "share_features_extractor",
    "normalize_images",
)


def _is_layers(value: Any) -> bool:
    return isinstance(value, list) and all(
        isinstance(n, int) and not isinstance(n, bool) and n > 0 for n in value
    )


def check_policy_values(policy_kwargs: Mapping[str, Any]) -> None:
    """Check the values of `algo_kwargs.policy_kwargs` against what SB3's policy takes.

    A class argument (`activation_fn`, `optimizer_class`, `features_extractor_class`) is
    given by name ("tanh", "relu", "adam", ...) or as the class itself.

    :param policy_kwargs: the config's policy arguments (names already checked)
    :raises ValueError: naming the argument, its value and what is allowed
    """
    for name, value in policy_kwargs.items():
        if name in _classes():
            base, names = _classes()[name]
            if isinstance(value, type) and issubclass(value, base):
                continue
            if not isinstance(value, str) or value not in names:
                raise choice_error(f"policy_kwargs.{name}", value, names)
        elif name in _FLAGS and not isinstance(value, bool):
            raise ValueError(f"policy_kwargs.{name} must be true or false, got {value!r}")
        elif name == "net_arch" and not (
            value is None
            or _is_layers(value)
            or (
                isinstance(value, Mapping)
                and set(value) <= {"pi", "vf"}
                and all(_is_layers(v) for v in value.values())
            )
        ):
            raise ValueError(
                "policy_kwargs.net_arch must be a list of layer sizes > 0 or a mapping of pi "
                f"and vf to such lists, got {value!r}"
            )
        elif name == "log_std_init" and (
            isinstance(value, bool) or not isinstance(value, int | float)
        ):
            raise ValueError(f"policy_kwargs.log_std_init must be a number, got {value!r}")
        elif name.endswith("_kwargs") and not (value is None or isinstance(value, Mapping)):
            raise ValueError(f"policy_kwargs.{name} must be a mapping, got {value!r}")


def policy_classes(policy_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """Return policy arguments with the class names of a config replaced by the classes.

    :param policy_kwargs: checked policy arguments
    :return: a new dict, e.g. `{"activation_fn": torch.nn.ReLU}` for `{"activation_fn": "relu"}`
    """
    return {
        name: _classes()[name][1][value] if name in _classes() and isinstance(value, str) else value
        for name, value in policy_kwargs.items()
    }
