"""The config of a sweep: a grid of envs (suites' or named), noise arms and seeds.

`SweepConfig.runs` lists the grid's runs, each a `RunConfig`.
"""

from __future__ import annotations

from typing import Any

from pydantic import Field, field_validator, model_validator

from perlin_rl.experiments.config.run_config import (
    NoiseSpec,
    RunConfig,
    check_env,
    check_run_seed,
)
from perlin_rl.experiments.config.settings import RunSettings
from perlin_rl.noise.choices import choice_error

MAX_SEED_COUNT = 100_000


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
