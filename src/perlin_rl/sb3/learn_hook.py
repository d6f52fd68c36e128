"""Makes SB3 ``learn`` reset and log perlin-rl noise by itself, with no callback to remember.

Installed once, on import of ``perlin_rl.sb3``; models without perlin-rl noise are not touched.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, ConvertCallback
from stable_baselines3.common.type_aliases import MaybeCallback

from perlin_rl.sb3.action_noise import ProcessActionNoise
from perlin_rl.sb3.callbacks import CollectionWindowCallback, NoiseStreamCallback
from perlin_rl.sb3.streams import NoiseStreams

# Set by make_model on gSDE models so that they log the same smoothness as the noise kinds.
LOG_SMOOTHNESS_ATTR = "_perlin_rl_log_smoothness"

# Taken from the hook itself if this module is imported again after installing it.
_ORIGINAL_SETUP_LEARN: Callable[..., tuple[int, BaseCallback]] = getattr(
    BaseAlgorithm._setup_learn, "__wrapped__", BaseAlgorithm._setup_learn
)


def noise_streams_of(model: BaseAlgorithm) -> NoiseStreams | None:
    """Return the noise streams of the model's policy, None if it is not a noisy policy.

    :param model: the algorithm
    """
    streams = getattr(getattr(model, "policy", None), "noise_streams", None)
    return streams if isinstance(streams, NoiseStreams) else None


def _check_action_noise(model: BaseAlgorithm) -> None:
    noise = model.action_noise
    if isinstance(noise, ProcessActionNoise) and noise.n_envs != model.env.num_envs:
        raise ValueError(
            f"the action noise has {noise.n_envs} env streams but the training env has "
            f"{model.env.num_envs} envs; build its process with shape "
            f"({model.env.num_envs}, action_dim)"
        )


def _with_noise_callbacks(
    callback: MaybeCallback, streams: NoiseStreams | None
) -> list[BaseCallback]:
    """Return ``[NoiseStreamCallback, *user callbacks, CollectionWindowCallback]``."""
    if callback is None:
        user: list[BaseCallback] = []
    elif isinstance(callback, list):
        user = list(callback)
    elif isinstance(callback, BaseCallback):
        user = [callback]
    else:
        user = [ConvertCallback(callback)]
    window = [] if streams is None else [CollectionWindowCallback(streams)]
    return [NoiseStreamCallback(streams), *user, *window]


def _setup_learn(
    self: BaseAlgorithm,
    total_timesteps: int,
    callback: MaybeCallback = None,
    reset_num_timesteps: bool = True,
    tb_log_name: str = "run",
    progress_bar: bool = False,
) -> tuple[int, BaseCallback]:
    """SB3's ``_setup_learn``, plus the noise callbacks for models that use perlin-rl noise.

    Binds the policy's training streams to the VecEnv (one per env) and restarts all of them
    when ``learn`` resets the env, since every episode then starts anew.
    """
    streams = noise_streams_of(self)
    uses_noise = (
        streams is not None
        or isinstance(self.action_noise, ProcessActionNoise)
        or getattr(self, LOG_SMOOTHNESS_ATTR, False)
    )
    if not uses_noise or self.env is None:
        return _ORIGINAL_SETUP_LEARN(
            self, total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar
        )
    _check_action_noise(self)
    fresh = streams is not None and streams.bind(self.env.num_envs)
    if streams is not None:
        streams.collecting = False
    last_obs = self._last_obs
    result = _ORIGINAL_SETUP_LEARN(
        self,
        total_timesteps,
        _with_noise_callbacks(callback, streams),
        reset_num_timesteps,
        tb_log_name,
        progress_bar,
    )
    if streams is not None and not fresh and self._last_obs is not last_obs:
        streams.reset_training()
    return result


def install_learn_hook() -> None:
    """Wrap ``BaseAlgorithm._setup_learn`` once; calling it again changes nothing."""
    if hasattr(BaseAlgorithm._setup_learn, "__wrapped__"):
        return
    hooked: Any = _setup_learn
    hooked.__wrapped__ = _ORIGINAL_SETUP_LEARN
    BaseAlgorithm._setup_learn = hooked
