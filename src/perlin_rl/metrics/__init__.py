"""Metrics of exploration: smoothness, state-space coverage and rliable-based statistics.

Pure functions from numpy arrays to numbers; plotting lives in the reports.
"""

from importlib import import_module
from typing import Any

from perlin_rl.extras import extra_needed
from perlin_rl.metrics.coverage import coverage
from perlin_rl.metrics.smoothness import ACTION_KINDS, ActionKind, JerkMeter, mean_squared_jerk

# The statistics pull in rliable (about 2 s of imports, and the `experiments` extra); they load
# on first use so that the noise processes and the SB3 integration, which need only the jerk,
# start fast and install light.
_STATISTICS = (
    "fisher_exact",
    "holm",
    "iqm",
    "iqm_ci",
    "iqm_curve_ci",
    "mcnemar_exact",
    "mean_se",
    "normalize_to_best",
    "rank_sum_test",
    "sign_test",
    "solve_rate_ci",
)

__all__ = [
    "ACTION_KINDS",
    "ActionKind",
    "JerkMeter",
    "coverage",
    "mean_squared_jerk",
    *_STATISTICS,
]


def __getattr__(name: str) -> Any:
    if name in _STATISTICS:
        with extra_needed(f"perlin_rl.metrics.{name}", "experiments"):
            return getattr(import_module("perlin_rl.metrics.statistics"), name)
    raise AttributeError(f"module 'perlin_rl.metrics' has no attribute {name!r}")
