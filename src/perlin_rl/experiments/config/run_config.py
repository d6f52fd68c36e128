"""Validated configs of one training run and of a sweep, and the stable hash of a run.

A run is one (env, noise, seed) with its settings; YAML files and `--set` are read in
`parsing`.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import re
from collections.abc import Mapping
from typing import Any

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    field_validator,
    model_serializer,
    model_validator,
)

from perlin_rl.experiments.config.ppo_arguments import (
    check_policy_values,
    check_ppo_ranges,
    policy_arguments,
    policy_classes,
    ppo_arguments,
)
from perlin_rl.noise.choices import choice_error

_NAME_PATTERN = re.compile(r"^[A-Za-z0-9_.+-]+$")
# The seeds every engine takes as distinct: numpy's, SB3's and gymnasium's range; JAX's key
# keeps the low 32 bits only without x64, so a larger seed would repeat a smaller one's run.
MAX_SEED = 2**32 - 1
MAX_SEED_COUNT = 100_000
# 10^12 steps take over three months at 10^5 steps/s (the jax engine's rate on a big GPU): no
# run reaches more, and a budget beyond it is a typo (1e30), not a plan.
MAX_TIMESTEPS = 10**12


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


class RunSettings(BaseModel):
    """The settings shared by every run of a sweep.

    :param timesteps: environment steps of training, summed over the parallel envs
    :param n_envs: parallel training envs (the paper uses 4 everywhere, appendix C)
    :param eval_every: environment steps between two evaluations (also one at 0 and at the end)
    :param eval_episodes: episodes per evaluation, deterministic and stochastic each
    :param algo_kwargs: PPO arguments over the suite preset (`policy_kwargs` merged key-wise)
    :param normalize: VecNormalize of observations and rewards; None = the suite preset
    :param save_model: save the final model (and normalisation statistics) under DIR/models/
    :param samples: the reading of appendix C's "number samples (n_steps)": "total" (the
        rollout's total over the envs) or "per_env" (SB3's per-env n_steps), see
        `perlin_rl.envs.preset`
    :param env_kwargs: keyword arguments of `gymnasium.make` for every env of the run,
        training and evaluation (e.g. `{"contacts": false}` for the v1 mazes); left out of
        the config's JSON while empty, so stores made before it existed keep their hash
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    timesteps: int = Field(default=1_000_000, gt=0)
    n_envs: int = Field(default=4, gt=0)
    eval_every: int = Field(default=10_000, gt=0)
    eval_episodes: int = Field(default=10, gt=0)
    algo_kwargs: dict[str, Any] = Field(default_factory=dict)
    normalize: bool | None = None
    save_model: bool = False
    samples: str = "total"
    env_kwargs: dict[str, Any] = Field(default_factory=dict)

    @model_serializer(mode="wrap")
    def _drop_empty_env_kwargs(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        document = handler(self)
        if not document.get("env_kwargs"):
            document.pop("env_kwargs", None)
        return document

    @field_validator("timesteps", "eval_every", mode="before")
    @classmethod
    def _integral(cls, value: Any) -> Any:
        # 1e5 (a float on the command line, a string in YAML 1.1) is a whole number of steps.
        if isinstance(value, str):
            try:
                value = float(value.replace("_", ""))
            except ValueError:
                return value
        if isinstance(value, float) and value.is_integer():
            return int(value)
        return value

    @field_validator("timesteps", "eval_every")
    @classmethod
    def _reachable(cls, value: int) -> int:
        if value > MAX_TIMESTEPS:
            raise ValueError(
                f"{value:,} steps is beyond what a run can reach; give at most {MAX_TIMESTEPS:,} "
                "(10^12, over three months at 10^5 steps/s)"
            )
        return value

    @model_validator(mode="after")
    def _check_ppo_ranges(self) -> RunSettings:
        check_ppo_ranges(self.algo_kwargs, self.n_envs)
        return self

    @field_validator("algo_kwargs")
    @classmethod
    def _check_algo_kwargs(cls, algo_kwargs: dict[str, Any]) -> dict[str, Any]:
        for key in algo_kwargs:
            if key not in ppo_arguments():
                raise choice_error("PPO argument", key, ppo_arguments())
        policy_kwargs = algo_kwargs.get("policy_kwargs") or {}
        if not isinstance(policy_kwargs, Mapping):
            raise ValueError(f"policy_kwargs must be a mapping, got {policy_kwargs!r}")
        for key in policy_kwargs:
            if key not in policy_arguments():
                raise choice_error("policy argument", key, policy_arguments())
        check_policy_values(policy_kwargs)
        return algo_kwargs

    @field_validator("samples")
    @classmethod
    def _check_samples(cls, samples: str) -> str:
        from perlin_rl.envs.presets import SAMPLE_READINGS

        if samples not in SAMPLE_READINGS:
            raise choice_error("samples reading", samples, SAMPLE_READINGS)
        return samples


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


class SweepConfig(RunSettings):
    """A grid of runs: every env of the suites and envs, every noise arm, every seed.

    :param suites: names of `perlin_rl.envs.SUITES` whose envs are run
    :param envs: more env ids (after the suites' envs; duplicates are dropped)
    :param noises: the noise arms, kinds as strings or NoiseSpec mappings
    :param seeds: a count N (seeds 0..N-1) or an explicit list of distinct seeds in 0..2**32 - 1
    """

    suites: list[str] = Field(default_factory=list)
    envs: list[str] = Field(default_factory=list)
    noises: list[NoiseSpec] = Field(min_length=1)
    seeds: list[int] = Field(min_length=1)

    @field_validator("seeds", mode="before")
    @classmethod
    def _seed_count(cls, seeds: Any) -> Any:
        if isinstance(seeds, int) and not isinstance(seeds, bool):
            if not 0 < seeds <= MAX_SEED_COUNT:
                raise ValueError(
                    f"the number of seeds must be in 1..{MAX_SEED_COUNT}, got {seeds} (every "
                    "run of a sweep is planned in its store up front)"
                )
            return list(range(seeds))
        return seeds

    @field_validator("seeds")
    @classmethod
    def _check_seeds(cls, seeds: list[int]) -> list[int]:
        if len(set(seeds)) != len(seeds):
            raise ValueError(f"seeds must be distinct, got {seeds}")
        for seed in seeds:
            check_run_seed(seed)
        return seeds

    @field_validator("suites")
    @classmethod
    def _check_suites(cls, suites: list[str]) -> list[str]:
        from perlin_rl.envs import SUITES

        for suite in suites:
            if suite not in SUITES:
                raise choice_error("suite", suite, SUITES)
        return suites

    @field_validator("envs")
    @classmethod
    def _check_envs(cls, envs: list[str]) -> list[str]:
        for env in envs:
            check_env(env)
        return envs

    @model_validator(mode="after")
    def _check_grid(self) -> SweepConfig:
        if not self.all_envs():
            raise ValueError("a sweep needs at least one env: give suites or envs")
        from perlin_rl.envs.factory import check_env_kwargs

        for env in self.all_envs():
            check_env_kwargs(env, self.env_kwargs)
        names = [noise.name for noise in self.noises]
        if len(set(names)) != len(names):
            raise ValueError(f"noise names must be distinct, got {names}")
        from perlin_rl.sb3.policies import check_policy_kwargs

        for noise in self.noises:
            check_policy_kwargs(noise.kind, self.algo_kwargs.get("policy_kwargs") or {})
        return self

    def all_envs(self) -> list[str]:
        """Return the env ids of the sweep: the suites' envs, then `envs`, without repeats.

        :return: the env ids in sweep order
        """
        from perlin_rl.envs import SUITES

        ids = [env for suite in self.suites for env in SUITES[suite]] + list(self.envs)
        return list(dict.fromkeys(ids))

    def runs(self) -> list[RunConfig]:
        """Return every run of the grid, seed-major, then env, then noise.

        Seed-major so that a sweep stopped part way holds the first seeds of every arm, a
        smaller but balanced comparison, rather than every seed of the first arms only.

        :return: the run configs
        """
        settings = RunSettings.model_fields
        common = {name: getattr(self, name) for name in settings}
        return [
            RunConfig(env=env, noise=noise, seed=seed, **common)
            for seed in self.seeds
            for env in self.all_envs()
            for noise in self.noises
        ]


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
