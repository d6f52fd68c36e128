"""What the framework drop-ins' per-env noise streams share: bookkeeping, checks, state header.

Also the training's progress that k_speed schedules follow (`ProgressTarget`). Framework-free,
so that ``perlin_rl.sb3`` and ``perlin_rl.sbx`` use one copy without importing each other; each
keeps its own way of carrying the arrays (tensors, base64 JSON).
"""

from __future__ import annotations

import json
import weakref
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

from perlin_rl.noise.base import NoiseProcess, check_progress
from perlin_rl.noise.registry import check_exploration, make_noise
from perlin_rl.noise.schedules import KSpeedSchedule, training_progress

STATE_FORMAT = 1
# The entries of a process's state_dict that are not arrays: they travel in the JSON header.
HEADER_KEYS = ("kind", "shape", "params", "rng")


class ProgressTarget:
    """What a framework's progress callback tells the training's progress: its processes.

    A k_speed schedule needs the progress at each rollout's start, which only ``learn``'s
    callbacks see; a training draw from a process that follows the progress while no
    callback is attached raises a ValueError naming the callback (`progress_callback`), as a
    missing restart source does, rather than exploring at the first speed for ever.
    """

    progress_callback = "NoiseProgressCallback"
    progress = 1.0
    # Weak, so a callback of a finished `learn` never keeps counting as attached.
    _progress_source: weakref.ref[Any] | None = None

    def progress_processes(self) -> list[NoiseProcess]:
        """Return the processes the progress goes to."""
        raise NotImplementedError

    def __getstate__(self) -> dict[str, Any]:
        # A weak reference does not pickle, and a callback of another process means nothing.
        state = self.__dict__.copy()
        state.pop("_progress_source", None)
        return state

    def set_progress(self, progress_remaining: float) -> None:
        """Tell every process how much of training is left (SB3's progress_remaining, 1 -> 0).

        :param progress_remaining: a number in [0, 1]
        """
        self.progress = check_progress(progress_remaining)
        for process in self.progress_processes():
            process.set_progress(self.progress)

    def attach_progress(self, source: Any) -> None:
        """Take `source` (the framework's progress callback, during ``learn``) as the source.

        :param source: the callback
        """
        self._progress_source = weakref.ref(source)

    def detach_progress(self, source: Any) -> None:
        """Forget `source` as the progress source (its ``learn`` ended).

        :param source: the callback
        """
        if self._progress_source is not None and self._progress_source() is source:
            self._progress_source = None

    def check_progress_source(self, process: NoiseProcess) -> None:
        """Refuse a training draw from a process with a schedule while no source is attached.

        :param process: the training process about to be sampled
        :raises ValueError: naming the callback that tells the progress
        """
        if process.follows_progress and (
            self._progress_source is None or self._progress_source() is None
        ):
            raise ValueError(
                f"the noise's k_speed {process.params['k_speed']!r:.60} is a schedule over "
                f"training, which needs the training's progress: pass "
                f"callback={self.progress_callback}() to learn (with your other callbacks "
                "in a list)"
            )


def progress_targets(*candidates: Any) -> list[ProgressTarget]:
    """Return those of `candidates` that follow the training's progress (streams, action noise).

    :param candidates: a model's noise holders, None or foreign objects allowed
    """
    return [candidate for candidate in candidates if isinstance(candidate, ProgressTarget)]


class ProgressFollowing:
    """The body of a framework's ``NoiseProgressCallback``: hands its noise the progress.

    Mixed in before SB3's ``BaseCallback`` (by the SB3 and sbx drop-ins alike, whose ``learn``
    is SB3's); it reads only what that base gives a callback: ``self.model`` (its
    ``num_timesteps``, ``policy.noise_streams``, ``action_noise``) and ``learn``'s locals.
    At each rollout's start it computes SB3's ``1 - num_timesteps / total_timesteps`` and
    hands it to the model's noise holders that follow a schedule.
    """

    model: Any
    locals: dict[str, Any]

    def __init__(self) -> None:
        super().__init__()
        self._total = 1
        self._targets: list[ProgressTarget] = []

    def _on_training_start(self) -> None:
        self._total = int(self.locals["total_timesteps"])
        streams = getattr(self.model.policy, "noise_streams", None)
        self._targets = progress_targets(streams, self.model.action_noise)
        for target in self._targets:
            target.attach_progress(self)

    def _on_rollout_start(self) -> None:
        progress = training_progress(self.model.num_timesteps, self._total)
        for target in self._targets:
            target.set_progress(progress)

    def _on_step(self) -> bool:
        return True

    def _on_training_end(self) -> None:
        for target in self._targets:
            target.detach_progress(self)


class PerEnvStreams(ProgressTarget):
    """The bookkeeping of a policy's noise: one training stream per env, evaluation apart.

    The training process has shape ``(n_envs, action_dim)``, one row per env of the training
    env, created by ``bind`` (or given as ``noise``). Every sampling call outside collection
    takes its eps from ``eval_process``: a separate process of the same kind per batch size,
    created on first use and seeded from ``seed`` and the batch size, so that evaluation
    explores like training but never moves the training streams. Each framework's streams
    (``perlin_rl.sb3.streams``, ``perlin_rl.sbx.streams``) add when a call is collection, and
    how the state is saved.

    :param noise: a kind of ``perlin_rl.noise.NOISE_KINDS``, or a process of shape
        ``(n_envs, action_dim)`` to use as the training stream
    :param noise_kwargs: keyword arguments of the kind (e.g. ``k_speed`` for perlin); must be
        empty when ``noise`` is a process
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
        self._eval: dict[int, NoiseProcess] = {}
        self.training: NoiseProcess | None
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
            # Checked here so a bad kwarg fails at model creation, not at the first rollout.
            check_exploration(noise, noise_kwargs, noise_only=True)
            self.kind, self.params = noise, dict(noise_kwargs or {})
            self.training = None
        else:
            raise ValueError(
                f"noise must be a kind name or a NoiseProcess, got {type(noise).__name__}"
            )
        self.user_process = self.training is not None

    def _make(self, shape: tuple[int, ...], seed: int) -> NoiseProcess:
        process = make_noise(self.kind, shape, seed=seed, **self.params)
        process.set_progress(self.progress)
        return process

    def progress_processes(self) -> list[NoiseProcess]:
        """Return the training process (once bound) and every evaluation process."""
        training = [] if self.training is None else [self.training]
        return training + list(self._eval.values())

    @property
    def n_envs(self) -> int | None:
        """Number of training streams, None before they are bound to a training env."""
        return None if self.training is None else self.training.shape[0]

    def bind(self, n_envs: int) -> bool:
        """Make sure there is one training stream per env of the training env.

        :param n_envs: number of envs of the training env
        :return: True if the training process was created by this call
        :raises ValueError: if a process given as ``noise`` has another number of envs
        """
        if self.training is not None and self.training.shape[0] == n_envs:
            return False
        if self.user_process:
            raise ValueError(
                f"the noise process has {self.n_envs} env streams but the training env has "
                f"{n_envs} envs; build it with shape ({n_envs}, {self.action_dim})"
            )
        self.training = self._make((n_envs, self.action_dim), self.seed)
        return True

    def reset_training(self, indices: Iterable[int] | None = None) -> None:
        """Restart the training streams of the envs named (all if None), at their episode ends.

        :param indices: env indices of the training env, or None for every env
        """
        if self.training is not None:
            self.training.reset(indices)

    def eval_process(self, batch_size: int) -> NoiseProcess:
        """Return the evaluation process of ``batch_size`` rows, created on first use.

        :param batch_size: number of observations of the calls it serves
        """
        process = self._eval.get(batch_size)
        if process is None:
            seed = int(np.random.SeedSequence([self.seed, batch_size]).generate_state(1)[0])
            process = self._make((batch_size, self.action_dim), seed)
            self._eval[batch_size] = process
        return process

    def load_progress(self, training: dict[str, Any] | None) -> None:
        """Take the progress of a loaded training state (a schedule's), for new eval processes.

        :param training: the training process's state dict, or None
        """
        saved = None if training is None else training.get("progress")
        self.progress = 1.0 if saved is None else check_progress(float(saved[0]))

    def __repr__(self) -> str:
        params = ", ".join(f"{name}={value!r}" for name, value in self.params.items())
        sep = ", " if params else ""
        return f"NoiseStreams(kind={self.kind!r}{sep}{params}, n_envs={self.n_envs})"


def jsonable(value: Any) -> Any:
    """``json.dumps``'s ``default``: numpy scalars as numbers, k_speed schedules as saved forms.

    A callable schedule is written ``"callable"``: code is no data. Anything else is refused.

    :param value: what ``json`` cannot write itself
    :raises TypeError: for anything else
    """
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, KSpeedSchedule):
        return value.saved_form
    raise TypeError(f"{type(value).__name__} is not JSON-able")


def as_json(value: Any) -> Any:
    """Return ``value`` as it reads back from JSON (tuples as lists, numpy scalars as numbers).

    :param value: plain data, numpy scalars allowed
    """
    return json.loads(json.dumps(value, default=jsonable))


def check_header_seed(header: Any, bad: Callable[[str], ValueError]) -> int:
    """Check a saved state's header (format and seed) and return its seed.

    :param header: the decoded JSON header
    :param bad: builds the error of the caller's wording from a reason
    :raises ValueError: from ``bad``
    """
    if not isinstance(header, dict) or header.get("format") != STATE_FORMAT:
        raise bad(f"expected format {STATE_FORMAT}, got {header!r:.80}")
    seed = header.get("seed")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise bad(f"the seed must be an int >= 0, got {seed!r:.80}")
    return seed


def check_training_header(
    training: Any,
    kind: str,
    params: dict[str, Any],
    action_dim: int,
    bad: Callable[[str], ValueError],
) -> dict[str, Any]:
    """Check a saved training process's header against streams of ``kind`` and ``params``.

    :param training: the header's ``training`` entry
    :param kind: the streams' kind
    :param params: the streams' parameters (as given; defaults are filled in here)
    :param action_dim: size of the action space
    :param bad: builds the error of the caller's wording from a reason
    :return: the header's entries, ``shape`` a tuple and ``params`` the process's own (equal to
        the saved ones, with the Python types JSON loses), for ``load_state_dict`` once the
        arrays are added
    :raises ValueError: from ``bad``
    """
    if not isinstance(training, dict) or sorted(training) != sorted(HEADER_KEYS):
        raise bad(f"the training process must hold exactly {', '.join(HEADER_KEYS)}")
    # The streams' process, with every parameter (defaults included) as its state names them.
    full = make_noise(kind, (1, action_dim), seed=0, **params).params
    if training["kind"] != kind or training["params"] != as_json(full):
        raise bad(
            f"it is of noise {training['kind']!r:.40} with {training['params']!r:.120}; this "
            f"policy's noise is {kind!r} with {as_json(full)!r}"
        )
    shape = training["shape"]
    if (
        not isinstance(shape, list)
        or len(shape) != 2
        or not all(isinstance(n, int) and not isinstance(n, bool) for n in shape)
        or shape[0] < 1
        or shape[1] != action_dim
    ):
        raise bad(f"the shape must be [n_envs >= 1, {action_dim}], got {shape!r:.80}")
    try:
        np.random.default_rng().bit_generator.state = training["rng"]
    except (TypeError, ValueError, KeyError):
        raise bad("its random generator state is not a PCG64 state") from None
    return {**training, "shape": tuple(shape), "params": full}


def expected_arrays(
    kind: str, params: dict[str, Any], action_dim: int, n_envs: int
) -> dict[str, tuple[tuple[int, ...], np.dtype]]:
    """Return each state array's shape and dtype for ``n_envs`` envs, from processes of 1 and 2.

    Tiny processes, so a claimed ``n_envs`` costs nothing before the arrays are checked.

    :param kind: the streams' kind
    :param params: the streams' parameters
    :param action_dim: size of the action space
    :param n_envs: number of envs the saved state claims
    """
    one, two = (make_noise(kind, (n, action_dim), seed=0, **params).state_dict() for n in (1, 2))
    expected = {}
    for name, value in one.items():
        if name in HEADER_KEYS:
            continue
        shape = tuple(
            n_envs if a != b else a for a, b in zip(value.shape, two[name].shape, strict=True)
        )
        expected[name] = (shape, value.dtype)
    return expected
