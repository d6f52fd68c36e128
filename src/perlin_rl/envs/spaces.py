"""Checks of an env's spaces that every framework drop-in makes before it builds a noisy policy."""

from __future__ import annotations

from gymnasium import spaces


def check_box_action_space(action_space: spaces.Space) -> None:
    """Raise ValueError unless ``action_space`` is a continuous Box.

    :param action_space: the action space of the env
    """
    if not isinstance(action_space, spaces.Box):
        raise ValueError(
            f"exploration noise needs a continuous Box action space, got {action_space}; "
            "Discrete, MultiDiscrete, MultiBinary and Dict action spaces have no Gaussian to "
            "perturb"
        )
