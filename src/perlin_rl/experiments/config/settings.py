"""The settings every run of a sweep shares: its budget, envs, evaluations and PPO arguments.

`RunConfig` and `SweepConfig` both build on `RunSettings`.
"""

from __future__ import annotations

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
    ppo_arguments,
)
from perlin_rl.noise.choices import choice_error

# 10^12 steps take over three months at 10^5 steps/s (the jax engine's rate on a big GPU): no
# run reaches more, and a budget beyond it is a typo (1e30), not a plan.
MAX_TIMESTEPS = 10**12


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
