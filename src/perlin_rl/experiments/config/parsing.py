"""Reading configs: YAML files, `--set key=value` overrides, and one-line validation errors.

The models themselves live in `run_config`; this module turns user input into them.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from perlin_rl.experiments.config.documents import merge
from perlin_rl.experiments.config.ppo_arguments import ppo_arguments
from perlin_rl.experiments.config.run_config import NoiseSpec
from perlin_rl.experiments.config.settings import RunSettings
from perlin_rl.experiments.config.sweep_config import SweepConfig

ModelT = TypeVar("ModelT", bound=RunSettings)


class _UniqueKeyLoader(yaml.SafeLoader):
    # PyYAML keeps the last of two equal keys; in a config that hides one of two values.
    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        first: dict[Any, int] = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            line = key_node.start_mark.line + 1
            try:
                if key in first:
                    raise yaml.constructor.ConstructorError(
                        problem=f"duplicate key {key!r} on line {line} (first on line "
                        f"{first[key]})",
                        problem_mark=key_node.start_mark,
                    )
                first[key] = line
            except TypeError:
                continue  # an unhashable key, which the base class refuses in its own words
        return super().construct_mapping(node, deep)


def _load(text: str) -> Any:
    return yaml.load(text, Loader=_UniqueKeyLoader)


def apply_assignments(raw: Mapping[str, Any], assignments: Sequence[str]) -> dict[str, Any]:
    """Apply `--set key=value` overrides to a raw config, in order.

    Dotted keys nest (`algo_kwargs.n_steps=64`); a number indexes a list given before it, in
    the file or by a flag (`noises.0.noise_kwargs.k_speed=0.1` sets the first noise arm's
    k_speed; an arm given as a plain kind, `perlin`, becomes `{kind: perlin}` first). Values are
    YAML (`64` is an int, `[64, 64]` a list, `true` a bool, anything else a string).

    :param raw: the config so far (not changed)
    :param assignments: the `key=value` strings
    :return: a new config mapping with the values set
    """
    result = copy.deepcopy(dict(raw))
    for assignment in assignments:
        key, sep, text = assignment.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ValueError(f"--set expects key=value, got {assignment!r}")
        try:
            value = _load(text) if text.strip() else ""
        except yaml.YAMLError as error:
            first_line = str(error).splitlines()[0]
            raise ValueError(f"--set {key}: cannot parse value {text!r} ({first_line})") from None
        *parents, leaf = key.split(".")
        node: Any = result
        for depth, part in enumerate(parents):
            node = _child(node, part, key, parents[:depth])
        _put(node, leaf, value, key)
    return result


def _index(node: list[Any], part: str, key: str) -> int:
    if not part.isdigit() or int(part) >= len(node):
        raise ValueError(
            f"--set {key}: {part!r} is not an index of a list of {len(node)} items; choose one "
            f"of: {', '.join(map(str, range(len(node))))}"
        )
    return int(part)


def _child(node: Any, part: str, key: str, path: list[str]) -> Any:
    if isinstance(node, list):
        position = _index(node, part, key)
        if path == ["noises"] and isinstance(node[position], str):
            node[position] = {"kind": node[position]}
        child = node[position]
    else:
        child = node.setdefault(part, {})
    if not isinstance(child, dict | list):
        raise ValueError(f"--set {key}: {part!r} is set to a value and a mapping")
    return child


def _put(node: Any, leaf: str, value: Any, key: str) -> None:
    if isinstance(node, list):
        node[_index(node, leaf, key)] = value
    else:
        node[leaf] = value


def load_yaml(path: str | Path) -> dict[str, Any]:
    """Read a config mapping from a YAML file.

    :param path: the file
    :return: its top-level mapping (empty for an empty file)
    """
    path = Path(path)
    try:
        document = _load(path.read_text()) or {}
    except OSError as error:
        raise ValueError(f"cannot read config {str(path)!r}: {error.strerror}") from None
    except yaml.YAMLError as error:
        first = str(error).splitlines()[0]
        raise ValueError(f"config {str(path)!r} is not valid YAML: {first}") from None
    if not isinstance(document, dict):
        raise ValueError(f"config {str(path)!r} must hold a mapping, got {type(document).__name__}")
    return document


def build_sweep_config(
    file: str | Path | None = None,
    values: Mapping[str, Any] | None = None,
    assignments: Sequence[str] = (),
) -> SweepConfig:
    """Build a sweep config from a YAML file, then command-line values, then `--set`.

    :param file: a YAML file of SweepConfig fields, or None
    :param values: fields given by command-line flags (None values are ignored)
    :param assignments: `key=value` overrides, applied last
    :return: the validated config
    """
    raw = load_yaml(file) if file is not None else {}
    raw = merge(raw, {key: value for key, value in (values or {}).items() if value is not None})
    return validate(SweepConfig, apply_assignments(raw, assignments))


def validate(model: type[ModelT], raw: Mapping[str, Any]) -> ModelT:
    """Validate a raw mapping into a config model, with one-line errors.

    :param model: SweepConfig or RunConfig
    :param raw: the fields
    :return: the model
    :raises ValueError: naming the bad key and the allowed ones, or the bad value
    """
    try:
        return model.model_validate(dict(raw))
    except ValidationError as error:
        raise ValueError(_describe(model, error)) from None


def _describe(model: type[BaseModel], error: ValidationError) -> str:
    first = error.errors()[0]
    loc = ".".join(str(part) for part in first["loc"])
    if first["type"] == "extra_forbidden":
        allowed = _fields_at(model, first["loc"][:-1])
        hint = ""
        if len(first["loc"]) == 1 and first["loc"][0] in ppo_arguments():
            hint = f" (PPO arguments go under algo_kwargs, e.g. algo_kwargs.{loc})"
        return f"unknown config key {loc!r}; choose one of: {', '.join(allowed)}{hint}"
    message = first["msg"].removeprefix("Value error, ")
    if first["type"] == "missing":
        return f"missing config key {loc!r}"
    if first["type"] == "value_error":
        return message if not loc else f"{loc}: {message}"
    return f"bad value {first.get('input')!r} for config key {loc!r}: {message}"


def _fields_at(model: type[BaseModel], loc: Sequence[str | int]) -> list[str]:
    # Only the noise arms nest a model; any other location is a top-level field.
    if loc and loc[0] == "noises":
        return list(NoiseSpec.model_fields)
    return list(model.model_fields)
