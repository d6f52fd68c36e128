"""The one check of a named option against the values it allows, in the project's one wording.

Every "unknown X 'v'; choose one of: a, b" error of the package comes from here.
"""

from __future__ import annotations

from collections.abc import Iterable


def choice_error(option: str, value: object, allowed: Iterable[object]) -> ValueError:
    """Return the error for a value that is not one of the allowed ones.

    :param option: what the value is, e.g. ``"restart"``
    :param value: the bad value
    :param allowed: the values allowed, in the order to list them
    :return: ``ValueError("unknown <option> <value!r>; choose one of: <allowed>")``
    """
    names = ", ".join(str(item) for item in allowed)
    return ValueError(f"unknown {option} {value!r}; choose one of: {names}")


def check_choice(option: str, value: object, allowed: Iterable[str]) -> str:
    """Return ``value`` if it is one of the allowed names, else raise :func:`choice_error`.

    :param option: what the value is, e.g. ``"restart"``
    :param value: the candidate
    :param allowed: the names allowed
    :return: the value, as a str
    :raises ValueError: naming the value and the allowed names
    """
    allowed = tuple(allowed)
    if not isinstance(value, str) or value not in allowed:
        raise choice_error(option, value, allowed)
    return value
