"""`perlin-rl train` or `sweep` with runs that only sleep, for the signal tests."""

import sys
from functools import partial

from sweep_fakes import slow_run

from perlin_rl import cli
from perlin_rl.experiments.sweep import runner

if __name__ == "__main__":
    # The CLI looks `train` and `run_sweep` up when it runs, so this swaps the training for a
    # sleep.
    runner.train = partial(runner.train, run_fn=slow_run)
    runner.run_sweep = partial(runner.run_sweep, run_fn=slow_run)
    sys.exit(cli.main())  # as the console script calls it: the arguments from sys.argv
