"""A sweep driver process for the kill tests: python _sweep_driver.py OUT."""

import sys

from sweep_fakes import slow_run

from perlin_rl.experiments.config.parsing import validate
from perlin_rl.experiments.config.sweep_config import SweepConfig
from perlin_rl.experiments.sweep.runner import run_sweep

CONFIG = {"envs": ["MountainCarContinuous-v0"], "noises": ["perlin", "white"], "seeds": 4}

if __name__ == "__main__":
    run_sweep(validate(SweepConfig, CONFIG), sys.argv[1], workers=2, run_fn=slow_run)
