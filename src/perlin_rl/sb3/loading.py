"""``load_model``: load an SB3 model zip from someone else without unpickling anything.

``PPO.load`` runs the cloudpickle payloads of the zip's ``data``; this rebuilds them from plain
values or refuses them, then lets SB3 load the weights with ``weights_only=True``.
"""

from __future__ import annotations

import ast
import io
import json
import math
import re
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.type_aliases import GymEnv

from perlin_rl.noise.choices import check_choice
from perlin_rl.sb3.factory import ALGOS, ON_POLICY
from perlin_rl.sb3.policies import NoisyActorCriticPolicy, NoisySACPolicy

_SERIALIZED = ":serialized:"
_SCHEDULES = ("lr_schedule", "learning_rate", "clip_range", "clip_range_vf")
_BUFFERS = ("rollout_buffer_class", "replay_buffer_class")
_SB3_BUFFERS = "stable_baselines3.common.buffers"
# Where a collection left off, which the next `learn` rebuilds when they are None (as SB3's
# load does for `_last_obs` when given an env).
_TRAINING_STATE = (
    "_last_obs",
    "_last_episode_starts",
    "_last_original_obs",
    "ep_info_buffer",
    "ep_success_buffer",
)
_CONSTANT = re.compile(r"^ConstantSchedule\(val=([^()]+)\)$")


class UntrustedEntryError(ValueError):
    """An entry of a model zip's data that `load_model` would have to unpickle.

    :param path: the zip
    :param entry: the key of the entry in the zip's ``data``
    :param reason: why it cannot be rebuilt from plain values
    """

    def __init__(self, path: str, entry: str, reason: str) -> None:
        super().__init__(
            f"{path}: entry {entry!r} of the model's data is a pickle that load_model does not "
            f"run ({reason}); pass a value for it in custom_objects, or use the algorithm's own "
            "load only for a file you trust"
        )
        self.entry = entry


def load_model(
    path: str | Path,
    env: GymEnv | None = None,
    algo: str = "PPO",
    device: str = "auto",
    custom_objects: dict[str, Any] | None = None,
) -> BaseAlgorithm:
    """Load a model saved by ``model.save`` (``make_model``'s or plain SB3's) without running code.

    The zip's ``data`` is read as JSON; its pickled entries are never decoded. They are rebuilt
    from their plain text: the policy class from the algorithm and ``policy_kwargs`` (a noisy
    policy when they name a noise, else SB3's MlpPolicy; its module is checked), constant
    schedules as numbers, Box and Discrete spaces from their bounds (or taken from ``env``),
    SB3's own buffer classes as the default; where the last collection left off (last
    observations, episode buffers) starts afresh at the next ``learn``. Any other pickled
    entry (a schedule that is not constant, ``policy_kwargs`` holding classes or a callable
    ``k_speed``, TD3's action noise, an off-policy ``train_freq``, which SB3 saves with no
    plain value) is refused,
    naming it, unless ``custom_objects`` gives it. ``policy_kwargs`` holding classes is
    rebuilt when they are torch optimizers or activations or SB3's feature extractors, and
    its other values are Python literals. SB3 then loads the weights and the noise state with
    ``torch.load(weights_only=True)``.

    :param path: the model zip
    :param env: the env to run it on (its spaces are checked against the saved ones), or None
    :param algo: the algorithm that saved it, one of ``perlin_rl.sb3.ALGOS``
    :param device: the torch device
    :param custom_objects: values that replace entries of the data, as in SB3's ``load``
    :return: the model
    :raises UntrustedEntryError: naming an entry that only unpickling could rebuild
    :raises ValueError: if the file is not a model zip
    """
    check_choice("algo", algo, ALGOS)
    path = str(path)
    try:
        content = Path(path).read_bytes()
        with zipfile.ZipFile(io.BytesIO(content)) as archive:
            data = json.loads(archive.read("data"))
    except (OSError, zipfile.BadZipFile, KeyError, json.JSONDecodeError) as error:
        raise ValueError(f"{path} is not a readable SB3 model zip ({error})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path} is not an SB3 model zip: its data is not a JSON object")
    given = dict(custom_objects or {})
    # What custom_objects gives stands for the data's entry wherever another one reads it.
    known = {**data, **given}
    rebuilt = {
        key: _rebuild(path, key, value, known, algo, env)
        for key, value in data.items()
        if key not in given and isinstance(value, dict) and _SERIALIZED in value
    }
    return ALGOS[algo].load(
        io.BytesIO(content), env=env, device=device, custom_objects={**rebuilt, **given}
    )


def _rebuild(
    path: str, key: str, value: dict[str, Any], data: dict[str, Any], algo: str, env: GymEnv | None
) -> Any:
    if key == "policy_kwargs":
        return _policy_kwargs(path, value)
    if key == "train_freq":
        raise UntrustedEntryError(
            path,
            key,
            "SB3 saves no plain value of it: give the one it was trained with, e.g. "
            "custom_objects={'train_freq': (1, 'step')}",
        )
    if key == "policy_class":
        return _policy_class(path, value, data, algo)
    if key in ("observation_space", "action_space"):
        if env is not None:
            return _checked_env_space(path, key, value, getattr(env, key))
        return _space(path, key, value)
    if key in _SCHEDULES:
        return _schedule(path, key, value, data)
    if key in _TRAINING_STATE:
        return None
    if key in _BUFFERS:
        if value.get("__module__") != _SB3_BUFFERS:
            raise UntrustedEntryError(path, key, f"a buffer of {value.get('__module__')!r}")
        return None  # SB3 then builds its default buffer for the spaces
    raise UntrustedEntryError(path, key, f"a {_type_of(value)}, not rebuilt from plain values")


def _type_of(value: dict[str, Any]) -> str:
    text = str(value.get(":type:", "object"))
    found = re.match(r"^<class '([\w.]+)'>$", text)
    return found.group(1) if found else text[:60]


# The modules a class in policy_kwargs may come from: torch's optimizers and activations,
# SB3's feature extractors.
_CLASS_HOMES = ("torch.nn.modules.activation", "stable_baselines3.common.torch_layers")
_CLASS_TEXT = re.compile(r"^<class '([\w.]+)\.(\w+)'>$")


def _policy_kwargs(path: str, value: dict[str, Any]) -> dict[str, Any]:
    # SB3 writes each value's str() beside the pickle: literals, and classes as <class '...'>.
    import importlib

    import torch as th
    from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

    rebuilt: dict[str, Any] = {}
    for name, text in value.items():
        if name.startswith(":"):
            continue
        found = _CLASS_TEXT.match(str(text))
        if found is not None:
            module, cls_name = found.groups()
            if module not in _CLASS_HOMES and not module.startswith("torch.optim."):
                raise UntrustedEntryError(path, "policy_kwargs", f"{name} is a class of {module}")
            try:
                cls = getattr(importlib.import_module(module), cls_name, None)
            except ImportError:
                cls = None
            bases = (th.optim.Optimizer, th.nn.Module, BaseFeaturesExtractor)
            if not (isinstance(cls, type) and issubclass(cls, bases)):
                raise UntrustedEntryError(path, "policy_kwargs", f"{name} is not a torch class")
            rebuilt[name] = cls
            continue
        try:
            rebuilt[name] = ast.literal_eval(str(text))
        except (ValueError, SyntaxError):
            if name == "noise_kwargs":
                raise UntrustedEntryError(
                    path,
                    "policy_kwargs",
                    f"noise_kwargs {str(text)[:80]!r} holds a value that is no literal, such as "
                    "a callable k_speed (code, not data): give policy_kwargs with it again",
                ) from None
            rebuilt[name] = str(text)  # SB3 writes strings without quotes
    return rebuilt


def _policy_class(path: str, value: dict[str, Any], data: dict[str, Any], algo: str) -> type:
    policy_kwargs = data.get("policy_kwargs")
    if isinstance(policy_kwargs, dict) and _SERIALIZED in policy_kwargs:
        policy_kwargs = _policy_kwargs(path, policy_kwargs)
    noisy = isinstance(policy_kwargs, dict) and "noise" in policy_kwargs
    if noisy:
        cls = NoisyActorCriticPolicy if algo in ON_POLICY else NoisySACPolicy
        if algo not in (*ON_POLICY, "SAC"):
            raise UntrustedEntryError(path, "policy_class", f"{algo} has no noisy policy")
    else:
        cls = ALGOS[algo].policy_aliases["MlpPolicy"]
    if value.get("__module__") != cls.__module__:
        raise UntrustedEntryError(
            path, "policy_class", f"a class of {value.get('__module__')!r}, not {cls.__module__}"
        )
    return cls


def _numbers(text: Any, size: int, path: str, key: str) -> np.ndarray:
    tokens = str(text).replace("[", " ").replace("]", " ").split()
    try:
        values = np.array([float(token) for token in tokens])
    except ValueError:
        raise UntrustedEntryError(
            path, key, f"its bounds {str(text)[:40]!r} are abridged"
        ) from None
    if values.size == 1:
        values = np.full(size, values[0])
    if values.size != size:
        raise UntrustedEntryError(path, key, "its bounds do not match its shape; pass env=")
    return values


def _shape(value: dict[str, Any]) -> list[int]:
    shape = value["_shape"]
    shape = json.loads(shape) if isinstance(shape, str) else shape
    if not isinstance(shape, list) or not all(isinstance(n, int) for n in shape):
        raise ValueError(f"shape {shape!r:.40}")
    return shape


def _space(path: str, key: str, value: dict[str, Any]) -> spaces.Space:
    kind = _type_of(value)
    try:
        if kind == "gymnasium.spaces.discrete.Discrete":
            return spaces.Discrete(int(value["n"]), start=int(value.get("start", 0)))
        if kind == "gymnasium.spaces.box.Box":
            shape = tuple(_shape(value))
            dtype = np.dtype(value["dtype"])
            size = math.prod(shape)
            low = _numbers(value["low"], size, path, key).reshape(shape)
            high = _numbers(value["high"], size, path, key).reshape(shape)
            return spaces.Box(low.astype(dtype), high.astype(dtype), shape, dtype)
    except (KeyError, TypeError, ValueError, json.JSONDecodeError) as error:
        if isinstance(error, UntrustedEntryError):
            raise
        raise UntrustedEntryError(path, key, f"its plain fields are incomplete ({error})") from None
    raise UntrustedEntryError(path, key, f"a {kind}; pass env= to take the space from it")


def _checked_env_space(
    path: str, key: str, value: dict[str, Any], space: spaces.Space
) -> spaces.Space:
    # SB3 compares the env's spaces with the saved ones; these are the saved ones' plain fields.
    shape = _shape(value) if "_shape" in value else None
    if shape is not None and shape != list(space.shape or ()):
        raise ValueError(f"{path}: the env's {key} has shape {space.shape}, the model's {shape}")
    return space


def _schedule(path: str, key: str, value: dict[str, Any], data: dict[str, Any]) -> float:
    found = _CONSTANT.match(str(value.get("value_schedule", "")))
    if found is not None:
        try:
            return float(found.group(1))
        except ValueError:
            pass
    learning_rate = data.get("learning_rate")
    if key == "lr_schedule" and isinstance(learning_rate, int | float):
        return float(learning_rate)  # SB3 rebuilds lr_schedule from learning_rate anyway
    raise UntrustedEntryError(path, key, "a schedule that is not a constant")
