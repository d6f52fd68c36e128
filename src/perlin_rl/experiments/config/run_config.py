"""The config of one training run: an env, a noise arm, a seed and the settings.

A run is one (env, noise, seed) with its settings; YAML files and `--set` are read in
`parsing`.
"""

from __future__ import annotations

import importlib
import re
from collections.abc import Mapping
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from perlin_rl.experiments.config.documents import jsonable, merge
from perlin_rl.experiments.config.ppo_arguments import policy_classes
from perlin_rl.experiments.config.settings import RunSettings

_NAME_PATTERN = re.compile(r"^[A-Za-z0-9_.+-]+$")
# The seeds every engine takes as distinct: numpy's, SB3's and gymnasium's range; JAX's key
# keeps the low 32 bits only without x64, so a larger seed would repeat a smaller one's run.
MAX_SEED = 2**32 - 1


def check_run_seed(seed: int) -> int:
    """Check that a run's seed is one every engine accepts as distinct: 0..2**32 - 1.

    :param seed: the seed
    :return: it
    :raises ValueError: naming the seed and the range
    """
    if not 0 <= seed <= MAX_SEED:
        raise ValueError(
            f"seed {seed} is out of range; seeds must be in 0..{MAX_SEED} (2**32 - 1, what "
            "numpy, SB3, gymnasium and JAX's keys all take)"
        )
    return seed


def check_env(env_id: str) -> None:
    """Check that an env id names a suite's env, a gymnasium id or a `module:EnvId`.

    A `module:EnvId` (gymnasium's form, which `make_env` accepts) imports the module, which
    registers the env, and then needs EnvId in gymnasium's registry.

    :param env_id: `"<suite>/<task>"`, a gymnasium id or `"module:EnvId"`
    :raises ValueError: naming the id, the nearest known ids and the suites
    """
    import gymnasium

    from perlin_rl.envs import SUITES
    from perlin_rl.envs.suites import did_you_mean, resolve

    suite, _ = resolve(env_id)
    if suite is not None or env_id in gymnasium.registry:
        return
    module, sep, name = env_id.rpartition(":")
    if sep:
        try:
            importlib.import_module(module)
        except ImportError as error:
            raise ValueError(
                f"unknown env {env_id!r}: cannot import {module!r} ({error})"
            ) from None
        if name in gymnasium.registry:
            return
    known = [env for envs in SUITES.values() for env in envs] + list(gymnasium.registry)
    hint = did_you_mean(name if sep else env_id, known)
    raise ValueError(
        f"unknown env {env_id!r}{hint}; use a gymnasium id, 'module:EnvId', or an env of a "
        f"suite (see docs/envs.md), choose one of the suites: {', '.join(SUITES)}"
    )


class NoiseSpec(BaseModel):
    """One noise arm of a comparison: a label, a noise kind and its parameters.

    A sweep may hold several arms of the same kind (a `k_speed` sensitivity study); the
    label tells them apart in the store and the report. A plain string `"perlin"` is the arm
    `NoiseSpec(name="perlin", kind="perlin")`.

    :param name: the label of the arm (letters, digits, `_ . + -`)
    :param kind: an exploration of `perlin_rl.noise.EXPLORATIONS` (a noise kind or "gsde")
    :param noise_kwargs: parameters of the noise process, e.g. `{"k_speed": 0.1}`
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str
    kind: str
    noise_kwargs: dict[str, Any] = Field(default_factory=dict)

    @model_validator(mode="before")
    @classmethod
    def _from_string(cls, value: Any) -> Any:
        if isinstance(value, str):
            return {"name": value, "kind": value}
        if isinstance(value, Mapping) and "name" not in value and "kind" in value:
            return {**value, "name": value["kind"]}
        return value

    @field_validator("name")
    @classmethod
    def _check_name(cls, name: str) -> str:
        if not _NAME_PATTERN.match(name):
            raise ValueError(f"noise name {name!r} may hold only letters, digits and _ . + -")
        return name

    @field_validator("kind")
    @classmethod
    def _check_kind(cls, kind: str) -> str:
        from perlin_rl.noise import check_exploration

        check_exploration(kind)
        return kind

    @model_validator(mode="after")
    def _check_noise_kwargs(self) -> NoiseSpec:
        from perlin_rl.noise import check_exploration

        check_exploration(self.kind, self.noise_kwargs)
        return self


class RunConfig(RunSettings):
    """The full config of one training run: an env, a noise arm, a seed and the settings.

    :param env: a gymnasium env id known to `perlin_rl.envs`
    :param noise: the noise arm
    :param seed: the seed of the model, the noise and the envs (0..2**32 - 1)
    """

    env: str
    noise: NoiseSpec
    seed: int

    @field_validator("seed")
    @classmethod
    def _check_seed(cls, seed: int) -> int:
        return check_run_seed(seed)

    @field_validator("env")
    @classmethod
    def _check_env(cls, env: str) -> str:
        check_env(env)
        return env

    @model_validator(mode="after")
    def _check_env_kwargs(self) -> RunConfig:
        from perlin_rl.envs.factory import check_env_kwargs

        check_env_kwargs(self.env, self.env_kwargs)
        return self

    @model_validator(mode="after")
    def _check_policy_for_noise(self) -> RunConfig:
        from perlin_rl.sb3.policies import check_policy_kwargs

        check_policy_kwargs(self.noise.kind, self.algo_kwargs.get("policy_kwargs") or {})
        return self

    @property
    def suite(self) -> str:
        """The suite the env belongs to."""
        from perlin_rl.envs import suite_of

        return suite_of(self.env)

    @property
    def run_id(self) -> str:
        """The key of the run in the store: `env:noise:seed`."""
        return f"{self.env}:{self.noise.name}:{self.seed}"

    def resolved_algo_kwargs(self) -> dict[str, Any]:
        """Return the PPO arguments of the run: the suite preset under `algo_kwargs`.

        :return: a new dict; `policy_kwargs` of the preset and the config are merged key-wise,
            class names ("relu") replaced by the classes
        """
        from perlin_rl.envs import preset

        base = preset(self.suite, noise=self.noise.kind, n_envs=self.n_envs, samples=self.samples)
        merged = merge(base, self.algo_kwargs)
        if "policy_kwargs" in merged:
            merged["policy_kwargs"] = policy_classes(merged["policy_kwargs"])
        return merged

    def resolved_noise_kwargs(self) -> dict[str, Any]:
        """Return the noise parameters of the run: the suite table's under the arm's own.

        :return: a new dict (e.g. Perlin's `k_speed`, gSDE's `sde_sample_freq`)
        """
        from perlin_rl.envs import noise_kwargs

        return merge(noise_kwargs(self.suite, noise=self.noise.kind), self.noise.noise_kwargs)

    def resolved(self) -> dict[str, Any]:
        """Return the JSON form of everything that determines the run, presets included.

        :return: the config fields, the resolved PPO arguments (classes as dotted names) and
            the resolved noise parameters
        """
        return {
            "config": self.model_dump(mode="json"),
            "suite": self.suite,
            "ppo": jsonable(self.resolved_algo_kwargs()),
            "noise_kwargs": jsonable(self.resolved_noise_kwargs()),
        }
