"""k_speed, the Perlin process's step along its lines: a number or a schedule over training.

A schedule is a function of SB3's ``progress_remaining`` (1 at the start of training, 0 at its
end); its string form ``lin_<start>_<end>`` travels in YAML, the CLI and saved states.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from numbers import Real
from typing import Any

from perlin_rl.noise.base import check_positive, check_progress

# The paper's k_speed (appendix C): about three steps per lattice cell.
DEFAULT_K_SPEED = 0.33
LINEAR_PREFIX = "lin"
CALLABLE_FORM = "callable"
"""What a saved state's JSON holds for a callable k_speed: the callable itself is no data."""
K_SPEED_FORMS = (
    f"a number > 0 that is not an integer (e.g. {DEFAULT_K_SPEED})",
    f"'{LINEAR_PREFIX}_<start>_<end>' (e.g. 'lin_0.05_0.33': 0.05 at the start, 0.33 at the end)",
    "a callable of progress_remaining (1 -> 0)",
)
KSpeedLike = float | str | Callable[[Any], Any]
"""What a `k_speed` parameter takes: a number, ``"lin_<start>_<end>"``, or a callable schedule."""
# The distance along a sampling line, in lattice cells, at which the line's autocorrelation
# falls to 1/e: 0.4101 (sd 0.0003 over 4 seeds of 128 lines x 200 cells, paper field, with
# either shipped normaliser), measured by bench/kspeed_table.py.
CORRELATION_LENGTH = 0.41


def check_k_speed(k_speed: object, name: str = "k_speed") -> float:
    """Return `k_speed` as a float if it is finite, > 0 and not an integer, else raise.

    An integer step lands every sample on a lattice column, where the marginal law differs
    (std 0.54 after the normaliser) and consecutive samples are independent.

    :param k_speed: the candidate step length along the sampling lines
    :param name: the parameter name used in the error message
    :return: the step length
    """
    speed = check_positive(k_speed, name)
    if speed.is_integer():
        raise ValueError(
            f"{name} must not be an integer, got {k_speed!r}: every step would land on a "
            f"lattice column; use a value such as {DEFAULT_K_SPEED}"
        )
    return speed


def training_progress(num_timesteps: int, total_timesteps: int) -> float:
    """Return SB3's ``progress_remaining`` after `num_timesteps` of `total_timesteps`, in [0, 1].

    SB3's formula, ``1 - num_timesteps / total_timesteps``, held at 0 past the end (a trainer
    that rounds up to whole rollouts runs a little longer than asked).

    :param num_timesteps: environment steps so far, summed over the parallel envs
    :param total_timesteps: the steps the training is asked for
    """
    return max(0.0, 1.0 - float(num_timesteps) / float(total_timesteps))


class KSpeedSchedule(ABC):
    """k_speed as a function of ``progress_remaining``: 1 at the start of training, 0 at its end.

    A process with a schedule takes its speed from it whenever it is told the progress
    (``set_progress``; the SB3 and sbx drop-ins do it at each rollout's start, the JAX trainer
    too); the line position is the running sum of the speeds, so a new speed never makes the
    noise jump.
    """

    @abstractmethod
    def __call__(self, progress_remaining: Any) -> Any:
        """Return the speed at `progress_remaining` by plain arithmetic (numpy or traced JAX).

        :param progress_remaining: a float, or a traced float32 scalar in a JAX noise
        """

    @property
    @abstractmethod
    def saved_form(self) -> str:
        """What a process's ``params`` and a saved state's JSON hold for this schedule."""

    def value(self, progress_remaining: float, name: str = "k_speed") -> float:
        """Return the checked speed at `progress_remaining` (finite, > 0, not an integer).

        :param progress_remaining: a number in [0, 1]
        :param name: the parameter name used in the error message
        """
        raw = self(check_progress(progress_remaining))
        # A JAX-traceable callable returns a 0-d array even for a float progress.
        number = float(raw) if getattr(raw, "shape", None) == () else raw
        return check_k_speed(number, f"{name} at progress_remaining {progress_remaining:g}")

    def check(self, scale: float = 1.0, name: str = "k_speed") -> None:
        """Refuse a schedule whose speed times `scale` leaves (0, inf) or hits an integer.

        :param scale: a factor of the speed (a harmonic octave's 2^i)
        :param name: the parameter name used in the error message
        """
        for progress in (1.0, 0.0):
            check_k_speed(self.value(progress, name) * scale, f"{name} at progress {progress:g}")


@dataclass(frozen=True)
class LinearKSpeed(KSpeedSchedule):
    """k_speed going linearly from `start` (progress_remaining 1) to `end` (progress_remaining 0).

    Its string form is ``lin_<start>_<end>``; every speed between the ends is checked, so no
    integer may lie between them.

    :param start: the speed at the start of training
    :param end: the speed at its end
    """

    start: float
    end: float

    def __call__(self, progress_remaining: Any) -> Any:
        """Return ``start + (end - start) * (1 - progress_remaining)``.

        :param progress_remaining: a float, or a traced float32 scalar in a JAX noise
        """
        return self.start + (self.end - self.start) * (1 - progress_remaining)

    @property
    def saved_form(self) -> str:
        """``lin_<start>_<end>``, which `as_k_speed` parses back to this schedule."""
        return f"{LINEAR_PREFIX}_{self.start!r}_{self.end!r}"

    def check(self, scale: float = 1.0, name: str = "k_speed") -> None:
        """Refuse ends that are not speeds and an integer between them (times `scale`).

        :param scale: a factor of the speed (a harmonic octave's 2^i)
        :param name: the parameter name used in the error message
        """
        low, high = sorted((self.start * scale, self.end * scale))
        for end, where in ((self.start, "start"), (self.end, "end")):
            check_k_speed(end * scale, f"{name} at its {where} ({self.saved_form!r})")
        if math.floor(low) != math.floor(high):
            raise ValueError(
                f"{name} {self.saved_form!r} passes the integer {math.floor(high)} on its way, "
                "where every step would land on a lattice column; keep both ends between the "
                "same two integers"
            )


@dataclass(frozen=True)
class CallableKSpeed(KSpeedSchedule):
    """A k_speed schedule given as a callable of ``progress_remaining``.

    It is checked at progress 1 and 0 when the process is built, and at every value it
    takes. In a JAX noise it is called inside jit with a traced float32 progress, so it must
    be JAX-traceable (plain arithmetic and ``jnp`` functions; no ``float()``, no Python
    branches on the progress). It is not data: a saved state's JSON records it as
    ``"callable"``, and the callable itself must be given again where the model is rebuilt.

    :param fn: progress_remaining (1 -> 0) -> speed
    """

    fn: Callable[[Any], Any]

    def __call__(self, progress_remaining: Any) -> Any:
        """Return ``fn(progress_remaining)``.

        :param progress_remaining: a float, or a traced float32 scalar in a JAX noise
        """
        return self.fn(progress_remaining)

    @property
    def saved_form(self) -> str:
        """``"callable"``: the function is not saved."""
        return CALLABLE_FORM


def parse_k_speed(text: str, name: str = "k_speed") -> LinearKSpeed:
    """Parse the string form ``lin_<start>_<end>`` of a schedule, or raise a one-line ValueError.

    :param text: the string
    :param name: the parameter name used in the error message
    """
    parts = text.split("_")
    ends = []
    if len(parts) == 3 and parts[0] == LINEAR_PREFIX:
        for part in parts[1:]:
            try:
                ends.append(float(part))
            except ValueError:
                break
    if len(ends) != 2 or not all(math.isfinite(end) for end in ends):
        hint = (
            "; a callable k_speed is not saved, pass the callable itself again"
            if text == CALLABLE_FORM
            else ""
        )
        raise ValueError(f"{name} must be one of: {', '.join(K_SPEED_FORMS)}; got {text!r}{hint}")
    return LinearKSpeed(ends[0], ends[1])


def as_k_speed(k_speed: object, name: str = "k_speed") -> float | KSpeedSchedule:
    """Return `k_speed` as a checked float or schedule: the one reading of every layer.

    A number is checked by `check_k_speed`; a string must be ``lin_<start>_<end>``; any other
    callable becomes a `CallableKSpeed`. A linear schedule whose ends are equal is that
    number, so it gives the constant speed's values bit for bit in every layer.

    :param k_speed: a number, a string form, a `KSpeedSchedule` or a callable
    :param name: the parameter name used in the error message
    :raises ValueError: naming the bad value and the allowed forms
    """
    if isinstance(k_speed, Real) and not isinstance(k_speed, bool):
        return check_k_speed(k_speed, name)
    if isinstance(k_speed, str):
        k_speed = parse_k_speed(k_speed, name)
    elif not isinstance(k_speed, KSpeedSchedule):
        if isinstance(k_speed, bool) or not callable(k_speed):
            raise ValueError(
                f"{name} must be one of: {', '.join(K_SPEED_FORMS)}; got {k_speed!r:.80}"
            )
        k_speed = CallableKSpeed(k_speed)
    if isinstance(k_speed, LinearKSpeed) and k_speed.start == k_speed.end:
        return check_k_speed(k_speed.start, name)
    k_speed.check(1.0, name)
    return k_speed


def check_scaled_k_speed(k_speed: float | KSpeedSchedule, scale: float, name: str) -> None:
    """Refuse a (checked) k_speed whose speeds times `scale` hit an integer (harmonic octaves).

    :param k_speed: a float or schedule from `as_k_speed`
    :param scale: the factor, e.g. 2^i for octave i
    :param name: the name used in the error message, e.g. "k_speed * 2^1 (octave 1)"
    """
    if isinstance(k_speed, KSpeedSchedule):
        k_speed.check(scale, name)
    else:
        check_k_speed(k_speed * scale, name)


def saved_k_speed(k_speed: float | KSpeedSchedule) -> float | str | KSpeedSchedule:
    """Return what a process's ``params`` hold: the number, the string form, or the callable.

    :param k_speed: a float or schedule from `as_k_speed`
    """
    if isinstance(k_speed, LinearKSpeed):
        return k_speed.saved_form
    return k_speed


def k_speed_for(correlation_steps: float) -> float:
    """Return the k_speed whose Perlin noise has a correlation time of `correlation_steps` steps.

    The correlation time is the lag, in steps, at which the autocorrelation of the process (one
    env and dimension, constant k_speed, the paper's field) first falls to 1/e, interpolated
    linearly between the integer lags around it (the first integer lag below 1/e is its
    ceiling). Along a line the noise is a function of the position t * k_speed, so its
    autocorrelation at lag L is the line's at distance L * k_speed, which falls to 1/e at
    `CORRELATION_LENGTH` (0.41) cells whichever shipped normaliser: hence k_speed =
    0.41 / correlation_steps. Measured on the process (docs/noise.md's table,
    `bench/kspeed_table.py`), the speed this gives for a measured correlation time is the
    process's own within 1 % from 2 steps up, 2 % at 1.27 steps (k_speed 0.33) and 11 % at
    0.74 (0.5): there a step crosses most of a cell and the interpolation between lags no
    longer follows the line.

    :param correlation_steps: the wanted correlation time in steps (> 0.41, so that the speed
        stays below one cell per step)
    :return: the k_speed, e.g. 0.041 for 10 steps, 0.0041 for 100
    """
    steps = check_positive(correlation_steps, "correlation_steps")
    if steps <= CORRELATION_LENGTH:
        raise ValueError(
            f"correlation_steps must be above {CORRELATION_LENGTH} (below, one step crosses a "
            f"whole lattice cell: the noise is about white), got {correlation_steps!r}"
        )
    return check_k_speed(CORRELATION_LENGTH / steps, "the k_speed of that correlation time")
