"""The experiment harness: configs, the engines that train runs, resumable sweeps and reports.

Its subpackages follow a sweep's data: `config` (what to run), `sweep` (plan it into the store,
hand the runs to a backend), `engines` (SB3 or JAX train them), `store` (their records), `report`
(read from the store alone). `perlin-rl train / sweep / report / demo` are thin commands over
them. It needs the `experiments` extra: `pip install "perlin-rl[experiments]"`.
"""

from importlib import import_module
from typing import Any

from perlin_rl.extras import require_extra
from perlin_rl.silencers import import_gym_quietly

# Checked here, before any module of the harness imports them, for every part at once.
require_extra("perlin_rl.experiments", "experiments")
import_gym_quietly()

# The names users import from here, each from its module on first use: reading a store or
# writing a report then loads no engine (torch, jax).
_MODULES = {
    "NoiseSpec": "config.run_config",
    "RunConfig": "config.run_config",
    "SweepConfig": "config.sweep_config",
    "build_sweep_config": "config.parsing",
    "validate": "config.parsing",
    "run_sweep": "sweep.runner",
    "train": "sweep.runner",
    "run_training": "engines.sb3_engine",
    "EvalRecord": "store.results_store",
    "ResultsStore": "store.results_store",
    "write_report": "report.writer",
}

__all__ = [
    "EvalRecord",
    "NoiseSpec",
    "ResultsStore",
    "RunConfig",
    "SweepConfig",
    "build_sweep_config",
    "run_sweep",
    "run_training",
    "train",
    "validate",
    "write_report",
]


def __getattr__(name: str) -> Any:
    if name in _MODULES:
        return getattr(import_module(f"perlin_rl.experiments.{_MODULES[name]}"), name)
    raise AttributeError(f"module 'perlin_rl.experiments' has no attribute {name!r}")
