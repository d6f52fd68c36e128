"""The noise behind an sbx policy: one training stream per env, apart from evaluation's streams.

Their state travels as JSON (arrays as base64 of their bytes) and is checked when it is loaded.
"""

from __future__ import annotations

import base64
import json
from collections.abc import Iterable
from typing import Any

import numpy as np

from perlin_rl.noise import NoiseProcess, check_exploration, make_noise

STATE_FORMAT = 1
_HEADER_KEYS = ("kind", "shape", "params", "rng")


def _bad(reason: str) -> ValueError:
    return ValueError(f"the sbx policy's noise state is invalid: {reason}")


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not JSON-able")


def _as_json(value: Any) -> Any:
    return json.loads(json.dumps(value, default=_jsonable))


class NoiseStreams:
    """The exploration noise of an sbx policy, one independent stream per env of the training env.

    ``training_eps`` steps the training process (shape ``(n_envs, action_dim)``); every other
    stochastic call (a ``predict`` outside collection, an evaluation env) takes ``eval_eps``
    from a separate process of the same kind per batch size, seeded from ``seed`` and the batch
    size, so evaluation never moves the training streams. ``NoiseResetVecEnv`` restarts the
    training stream of each env at its episode end. Pickling (sbx saves its policy in the
    model's zip with cloudpickle) keeps only plain data: a JSON string, rebuilt and checked by
    ``load_state_json``; no noise object is pickled.

    :param noise: a kind of ``perlin_rl.noise.NOISE_KINDS``, or a process of shape
        ``(n_envs, action_dim)`` to use as the training stream
    :param noise_kwargs: keyword arguments of the kind; empty when ``noise`` is a process
    :param action_dim: size of the action space
    :param seed: seed of the training stream; the evaluation streams derive theirs from it
    """

    def __init__(
        self,
        noise: str | NoiseProcess,
        noise_kwargs: dict[str, Any] | None,
        action_dim: int,
        seed: int,
    ) -> None:
        self.action_dim = action_dim
        self.seed = int(seed)
        self.training: NoiseProcess | None = None
        # The observation the training VecEnv returned last (set by NoiseResetVecEnv): a
        # `predict` on exactly this array is the off-policy algorithm's own collection call.
        self.training_obs: Any = None
        self._eval: dict[int, NoiseProcess] = {}
        self.user_process = isinstance(noise, NoiseProcess)
        if isinstance(noise, NoiseProcess):
            if noise_kwargs:
                raise ValueError(
                    f"noise_kwargs {sorted(noise_kwargs)} cannot be used with a NoiseProcess "
                    "instance: its parameters are fixed; pass a kind name to set them"
                )
            if len(noise.shape) != 2 or noise.shape[1] != action_dim:
                raise ValueError(
                    f"the noise process has shape {noise.shape}; it must be (n_envs, "
                    f"{action_dim}) for this action space"
                )
            self.kind, self.params = noise.kind, dict(noise.params)
            self.training = noise
        elif isinstance(noise, str):
            check_exploration(noise, noise_kwargs, noise_only=True)
            self.kind, self.params = noise, dict(noise_kwargs or {})
        else:
            raise ValueError(
                f"noise must be a kind name or a NoiseProcess, got {type(noise).__name__}"
            )

    def _make(self, shape: tuple[int, int], seed: int) -> NoiseProcess:
        return make_noise(self.kind, shape, seed=seed, **self.params)

    @property
    def n_envs(self) -> int | None:
        """Number of training streams, None before they are bound to an env."""
        return None if self.training is None else self.training.shape[0]

    def bind(self, n_envs: int) -> None:
        """Make sure there is one training stream per env of the training VecEnv.

        :param n_envs: number of envs of the training VecEnv
        """
        if self.training is not None and self.training.shape[0] == n_envs:
            return
        if self.user_process:
            raise ValueError(
                f"the noise process has {self.n_envs} env streams but the training env has "
                f"{n_envs} envs; build it with shape ({n_envs}, {self.action_dim})"
            )
        self.training = self._make((n_envs, self.action_dim), self.seed)

    def training_eps(self) -> np.ndarray:
        """Return the next step of every training stream, float32 ``(n_envs, action_dim)``."""
        if self.training is None:
            raise ValueError("the noise streams are not bound to a training env yet")
        return self.training.sample()

    def eval_eps(self, batch_size: int) -> np.ndarray:
        """Return eps for a stochastic call outside collection, from its own process.

        :param batch_size: number of observations of the call
        :return: float32 ``(batch_size, action_dim)``
        """
        process = self._eval.get(batch_size)
        if process is None:
            seed = int(np.random.SeedSequence([self.seed, batch_size]).generate_state(1)[0])
            process = self._make((batch_size, self.action_dim), seed)
            self._eval[batch_size] = process
        return process.sample()

    def reset_training(self, indices: Iterable[int] | None = None) -> None:
        """Restart the training streams of the envs named (all if None), at their episode ends.

        :param indices: env indices of the training VecEnv, or None for every env
        """
        if self.training is not None:
            self.training.reset(indices)

    def state_json(self) -> str:
        """Return the seed and the training stream's state as one JSON string.

        :return: JSON of the format, seed, kind, shape, params, RNG state and arrays
        """
        header: dict[str, Any] = {"format": STATE_FORMAT, "seed": self.seed, "training": None}
        if self.training is not None:
            state = self.training.state_dict()
            header["training"] = {key: state[key] for key in _HEADER_KEYS}
            header["arrays"] = {
                name: {
                    "dtype": value.dtype.str,
                    "shape": list(value.shape),
                    "base64": base64.b64encode(np.ascontiguousarray(value).tobytes()).decode(),
                }
                for name, value in state.items()
                if name not in _HEADER_KEYS
            }
        return json.dumps(header, default=_jsonable)

    def load_state_json(self, text: str) -> None:
        """Continue from a ``state_json`` of streams of the same kind and parameters.

        :param text: the JSON string
        :raises ValueError: if it is not what streams of this kind and parameters write
        """
        try:
            header = json.loads(text)
        except (TypeError, json.JSONDecodeError):
            raise _bad("it is not JSON") from None
        if not isinstance(header, dict) or header.get("format") != STATE_FORMAT:
            raise _bad(f"expected format {STATE_FORMAT}, got {header!r:.80}")
        seed = header.get("seed")
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise _bad(f"the seed must be an int >= 0, got {seed!r:.80}")
        self.seed = seed
        self._eval.clear()
        training = header.get("training")
        if training is None:
            self.training = None
            return
        state = self._decode_training(training, header.get("arrays"))
        process = self._make(state["shape"], seed)
        process.load_state_dict(state)
        self.training = process

    def _decode_training(self, training: Any, arrays: Any) -> dict[str, Any]:
        if not isinstance(training, dict) or sorted(training) != sorted(_HEADER_KEYS):
            raise _bad(f"the training process must hold exactly {', '.join(_HEADER_KEYS)}")
        params = self._make((1, self.action_dim), 0).params
        if training["kind"] != self.kind or training["params"] != _as_json(params):
            raise _bad(
                f"it is of noise {training['kind']!r:.40} with {training['params']!r:.120}; "
                f"this policy's noise is {self.kind!r} with {_as_json(params)!r}"
            )
        shape = training["shape"]
        if (
            not isinstance(shape, list)
            or len(shape) != 2
            or not all(isinstance(n, int) and not isinstance(n, bool) for n in shape)
            or shape[0] < 1
            or shape[1] != self.action_dim
        ):
            raise _bad(f"the shape must be [n_envs >= 1, {self.action_dim}], got {shape!r:.80}")
        try:
            np.random.default_rng().bit_generator.state = training["rng"]
        except (TypeError, ValueError, KeyError):
            raise _bad("its random generator state is not a PCG64 state") from None
        expected = self._expected_arrays(shape[0])
        if not isinstance(arrays, dict) or sorted(arrays) != sorted(expected):
            got = sorted(arrays) if isinstance(arrays, dict) else arrays
            raise _bad(f"expected arrays {sorted(expected)}, got {got!r:.80}")
        state: dict[str, Any] = {**training, "shape": tuple(shape), "params": params}
        for name, (want_shape, want_dtype) in expected.items():
            entry = arrays[name]
            try:
                raw = base64.b64decode(entry["base64"], validate=True)
                ok = entry["dtype"] == want_dtype.str and tuple(entry["shape"]) == want_shape
            except (TypeError, KeyError, ValueError):
                raise _bad(f"array {name!r} is not dtype, shape and base64") from None
            if not ok or len(raw) != int(np.prod(want_shape)) * want_dtype.itemsize:
                raise _bad(f"array {name!r} must be {want_dtype} of shape {want_shape}")
            state[name] = np.frombuffer(raw, dtype=want_dtype).reshape(want_shape).copy()
        return state

    def _expected_arrays(self, n_envs: int) -> dict[str, tuple[tuple[int, ...], np.dtype]]:
        """Each array's shape and dtype for ``n_envs`` envs, read off processes of 1 and 2 envs."""
        one, two = (self._make((n, self.action_dim), 0).state_dict() for n in (1, 2))
        return {
            name: (
                tuple(
                    n_envs if a != b else a for a, b in zip(v.shape, two[name].shape, strict=True)
                ),
                v.dtype,
            )
            for name, v in one.items()
            if name not in _HEADER_KEYS
        }

    def __getstate__(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "params_json": json.dumps(self.params, default=_jsonable),
            "action_dim": self.action_dim,
            "state_json": self.state_json(),
        }

    def __setstate__(self, data: dict[str, Any]) -> None:
        self.__init__(  # type: ignore[misc]
            str(data["kind"]), json.loads(data["params_json"]), int(data["action_dim"]), 0
        )
        self.load_state_json(data["state_json"])

    def __repr__(self) -> str:
        params = ", ".join(f"{name}={value!r}" for name, value in self.params.items())
        sep = ", " if params else ""
        return f"NoiseStreams(kind={self.kind!r}{sep}{params}, n_envs={self.n_envs})"
