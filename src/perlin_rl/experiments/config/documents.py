"""A config as a JSON document: merging defaults, a JSON-safe form, and its stable hash.

The hash names a store's sweep and each of its runs; resuming a sweep checks them (`plan`).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from typing import Any


def merge(base: Mapping[str, Any], update: Mapping[str, Any]) -> dict[str, Any]:
    """Merge `update` over `base`, recursing into mappings present in both.

    :param base: the defaults
    :param update: the values that win
    :return: a new dict
    """
    merged = dict(base)
    for key, value in update.items():
        if isinstance(value, Mapping) and isinstance(merged.get(key), Mapping):
            merged[key] = merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def jsonable(value: Any) -> Any:
    """Return a JSON-safe form of a config value; classes and functions become dotted names.

    :param value: a config value (mappings, sequences, scalars, classes, callables)
    :return: the value with only dicts, lists, strings, numbers, booleans and None
    """
    if isinstance(value, Mapping):
        return {str(key): jsonable(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(item) for item in value]
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if hasattr(value, "item") and callable(value.item):
        return value.item()
    if hasattr(value, "__qualname__"):
        return f"{value.__module__}.{value.__qualname__}"
    return repr(value)


def config_hash(document: Any) -> str:
    """Return a stable hash of a JSON-safe document (key order does not matter).

    :param document: dicts, lists and scalars
    :return: the first 16 hex digits of the SHA-256 of its canonical JSON
    """
    text = json.dumps(document, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]
