"""`perlin-rl train` with a run that only sleeps, for the signal tests: _train_driver.py ARGS."""

import sys
from functools import partial

from sweep_fakes import slow_run

from perlin_rl import cli
from perlin_rl.experiments import sweep

if __name__ == "__main__":
    # The CLI looks `train` up when it runs, so this swaps the training for a sleep.
    sweep.train = partial(sweep.train, run_fn=slow_run)
    sys.exit(cli.main(sys.argv[1:]))
