"""envpool's DMC ports against dm_control by the law of whole episodes' returns.

envpool cannot be set to a dm_control state, so its ports (`perlin_rl.envs.dmc_pool`) are
checked by what they do over whole episodes from their own random resets: the mean return of
fixed policies, zero and sine actions (open loop) and uniform random actions, over many
episodes in both simulators, compared with a two-sample z statistic. Run over the suite:

    python -m perlin_rl.envs.dmc_law [--tasks cheetah-run,...] [--episodes 100] [--workers 2]
"""

from __future__ import annotations

import argparse
import math
import os
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from perlin_rl.envs.dmc_pool import (
    DMC_EPISODE_STEPS,
    DMC_OBSERVATION_KEYS,
    DmcPool,
    check_dmc_task,
    dmc_spaces,
)

POLICIES = ("zero", "sine", "random")
"""The fixed policies: zero actions, ``sin(t / 15)`` in every dimension, uniform in the box."""


@dataclass(frozen=True)
class LawCheck:
    """The returns of one policy on one task in both simulators.

    :param task: the `dmc` suite's task
    :param policy: one of `POLICIES`
    :param envpool: the episodes' returns on envpool's port
    :param dm_control: the episodes' returns on dm_control through our gymnasium env
    """

    task: str
    policy: str
    envpool: np.ndarray
    dm_control: np.ndarray

    def z(self) -> float:
        """Return the difference of the mean returns over its standard error.

        With no spread in either simulator: 0 if the means agree exactly, else infinite.
        """
        n_a, n_b = len(self.envpool), len(self.dm_control)
        diff = float(self.envpool.mean() - self.dm_control.mean())
        se = math.sqrt(self.envpool.var(ddof=1) / n_a + self.dm_control.var(ddof=1) / n_b)
        if se > 0:
            return abs(diff) / se
        return 0.0 if abs(diff) <= 1e-6 * max(1.0, abs(float(self.dm_control.mean()))) else math.inf


def _actions(
    policy: str, t: int, rng: np.random.Generator, n: int, low: np.ndarray, high: np.ndarray
) -> np.ndarray:
    if policy == "zero":
        return np.zeros((n, len(low)))
    if policy == "sine":
        return np.full((n, len(low)), np.sin(t / 15.0))
    return rng.uniform(low, high, (n, len(low)))


def check_law(task: str, policy: str, episodes: int, seed: int = 0) -> LawCheck:
    """Run `episodes` episodes of a fixed policy on both simulators of a task.

    Each simulator resets from its own seeds (envpool's envs `seed`, `seed + 1`, ...; the
    gymnasium env `seed + 10_000 + e`), and the random policy draws from its own generator.

    :param task: a task of the `dmc` suite
    :param policy: one of `POLICIES`
    :param episodes: episodes per simulator (at least 2)
    :param seed: the seed of the resets and of the random actions
    :raises ValueError: an unknown policy or task, or fewer than 2 episodes
    """
    from perlin_rl.envs.factory import make_single_env

    if policy not in POLICIES:
        raise ValueError(f"unknown policy {policy!r}; choose one of: {', '.join(POLICIES)}")
    if episodes < 2:
        raise ValueError(f"episodes must be at least 2, got {episodes}")
    _, low, high = dmc_spaces(task)
    pool = DmcPool(task, [seed + e for e in range(episodes)], threads=1)
    rng = np.random.default_rng(seed)
    ours = np.zeros(episodes)
    pool.reset()
    for t in range(DMC_EPISODE_STEPS):
        ours += pool.step(_actions(policy, t, rng, episodes, low, high))[1]
    reference = make_single_env(f"dmc/{task}")
    theirs = np.zeros(episodes)
    for e in range(episodes):
        reference.reset(seed=seed + 10_000 + e)
        for t in range(DMC_EPISODE_STEPS):
            action = _actions(policy, t, rng, 1, low, high)[0].astype(np.float32)
            theirs[e] += reference.step(action)[1]
    reference.close()
    return LawCheck(task, policy, ours, theirs)


def _check_all_policies(args: tuple[str, int, int]) -> list[LawCheck]:
    task, episodes, seed = args
    return [check_law(task, policy, episodes, seed) for policy in POLICIES]


def z_bound(tests: int, alpha: float = 0.05) -> float:
    """Return the two-sided Bonferroni bound on z for `tests` checks at family-wise `alpha`."""
    from scipy.stats import norm

    return float(norm.isf(alpha / (2 * tests)))


def law_table(checks: Sequence[LawCheck]) -> list[str]:
    """Return a markdown table of the checks: means with their standard errors, z, verdict.

    A check agrees when its z is below `z_bound` over all the checks of the table.
    """
    bound = z_bound(len(checks))
    lines = [
        f"| task | policy | episodes | envpool mean (SE) | dm_control mean (SE) | z "
        f"| z < {bound:.2f} |",
        "| --- | --- | ---: | ---: | ---: | ---: | --- |",
    ]
    for c in checks:
        cells = [c.task, c.policy, str(len(c.envpool))]
        for returns in (c.envpool, c.dm_control):
            se = returns.std(ddof=1) / math.sqrt(len(returns))
            cells.append(f"{returns.mean():.4g} ({se:.2g})")
        cells += [f"{c.z():.2f}", "agrees" if c.z() < bound else "**differs**"]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def main(argv: Sequence[str] | None = None) -> None:
    """Check the suite's tasks and print the table (see the module)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", default=",".join(DMC_OBSERVATION_KEYS))
    parser.add_argument("--episodes", type=int, default=100, help="episodes per simulator")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args(argv)
    tasks = args.tasks.split(",")
    for task in tasks:
        try:
            check_dmc_task(task)
        except ValueError as error:
            parser.error(str(error))
    if args.episodes < 2 or args.workers < 1:
        parser.error(
            f"--episodes must be >= 2 and --workers >= 1, got {args.episodes}, {args.workers}"
        )
    with ProcessPoolExecutor(args.workers) as pool:
        jobs = [(task, args.episodes, args.seed) for task in tasks]
        checks = [c for result in pool.map(_check_all_policies, jobs) for c in result]
    print("\n".join(law_table(checks)))


if __name__ == "__main__":
    main()
