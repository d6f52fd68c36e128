"""Metrics of exploration: smoothness (mean squared jerk) and state-space coverage.

Pure functions from numpy arrays to numbers; plotting lives in the reports.
"""

from perlin_rl.metrics.coverage import coverage
from perlin_rl.metrics.smoothness import mean_squared_jerk

__all__ = ["coverage", "mean_squared_jerk"]
