"""Benchmark of import cost: wall time of a fresh interpreter importing each part of perlin-rl.

Side by side: an empty interpreter, numpy alone (the core's floor), then `perlin_rl.noise`,
`perlin_rl.metrics`, `perlin_rl.sb3` and `perlin_rl.envs`; the best of N fresh processes each,
and the import alone (wall time minus the empty interpreter's). Run:
`.venv/bin/python bench/imports.py`.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

STATEMENTS = (
    ("(empty interpreter)", "pass"),
    ("numpy", "import numpy"),
    ("perlin_rl.noise", "import perlin_rl.noise"),
    ("perlin_rl.metrics", "import perlin_rl.metrics"),
    ("perlin_rl.sb3", "import perlin_rl.sb3"),
    ("perlin_rl.envs", "import perlin_rl.envs"),
)
SRC = Path(__file__).resolve().parents[1] / "src"


def best_wall_time(statement: str, repeats: int) -> float:
    """Return the least wall time of `repeats` fresh interpreters running `statement`."""
    env = dict(os.environ, PYTHONPATH=str(SRC))
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", statement], env=env, check=True)
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    """Print the table of import times."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=15, help="fresh processes per row")
    args = parser.parse_args()
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"{platform.python_implementation()} {platform.python_version()}, "
        f"load average {os.getloadavg()[0]:.1f}; best of {args.repeats} processes"
    )
    empty = best_wall_time("pass", args.repeats)
    print(f"{'import':<22}{'wall s':>8}{'import s':>10}")
    for label, statement in STATEMENTS:
        wall = empty if statement == "pass" else best_wall_time(statement, args.repeats)
        print(f"{label:<22}{wall:>8.3f}{wall - empty:>10.3f}")


if __name__ == "__main__":
    main()
