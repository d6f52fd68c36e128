"""envpool's DMC ports against dm_control by the law of whole episodes.

envpool cannot be set to a dm_control state, so its ports (`perlin_rl.envs.dmc_pool`) are
checked by what they do over whole episodes from their own random resets, in both simulators,
each difference of means over its standard error (a two-sample z statistic):

- the mean return of fixed policies: zero and sine actions (open loop) and uniform random ones;
- with `--observations`, the dynamics under sine actions: per episode, the mean of every
  observation entry and of its absolute value (a far finer test than the returns: the returns
  of a sparse task can agree while its bodies move differently).

Run over the suite:

    python -m perlin_rl.envs.dmc_law [--tasks cheetah-run,...] [--episodes 100] [--workers 2]
        [--observations]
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
    """One statistic of the episodes of one policy on one task in both simulators.

    :param task: the `dmc` suite's task
    :param policy: one of `POLICIES`
    :param envpool: the statistic of each episode on envpool's port
    :param dm_control: the statistic of each episode on dm_control through our gymnasium env
    :param statistic: what was measured per episode: ``"return"``, or e.g.
        ``"mean abs velocity[2]"`` (an observation entry's mean absolute value)
    """

    task: str
    policy: str
    envpool: np.ndarray
    dm_control: np.ndarray
    statistic: str = "return"

    def z(self) -> float:
        """Return the difference of the statistic's means over its standard error.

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


@dataclass(frozen=True)
class _Episodes:
    # Each simulator's episodes of one policy: returns (episodes,), observations
    # (episodes, steps + 1, entries) from the reset's on.
    envpool_returns: np.ndarray
    dm_control_returns: np.ndarray
    envpool_obs: np.ndarray
    dm_control_obs: np.ndarray


def _episodes(task: str, policy: str, episodes: int, seed: int) -> _Episodes:
    """Run `episodes` episodes of a fixed policy on both simulators of a task."""
    from perlin_rl.envs.factory import make_single_env

    if policy not in POLICIES:
        raise ValueError(f"unknown policy {policy!r}; choose one of: {', '.join(POLICIES)}")
    if episodes < 2:
        raise ValueError(f"episodes must be at least 2, got {episodes}")
    _, low, high = dmc_spaces(task)
    pool = DmcPool(task, [seed + e for e in range(episodes)], threads=1)
    rng = np.random.default_rng(seed)
    ours = np.zeros(episodes)
    our_obs = [pool.reset()]
    for t in range(DMC_EPISODE_STEPS):
        step = pool.step(_actions(policy, t, rng, episodes, low, high))
        ours += step[1]
        our_obs.append(step[4])
    reference = make_single_env(f"dmc/{task}")
    theirs = np.zeros(episodes)
    their_obs = []
    for e in range(episodes):
        seen = [reference.reset(seed=seed + 10_000 + e)[0]]
        for t in range(DMC_EPISODE_STEPS):
            action = _actions(policy, t, rng, 1, low, high)[0].astype(np.float32)
            obs, reward, *_ = reference.step(action)
            theirs[e] += reward
            seen.append(obs)
        their_obs.append(seen)
    reference.close()
    return _Episodes(ours, theirs, np.stack(our_obs, 1), np.asarray(their_obs, np.float64))


def check_law(task: str, policy: str, episodes: int, seed: int = 0) -> LawCheck:
    """Compare the returns of `episodes` episodes of a fixed policy on both simulators.

    Each simulator resets from its own seeds (envpool's envs `seed`, `seed + 1`, ...; the
    gymnasium env `seed + 10_000 + e`), and the random policy draws from its own generator.

    :param task: a task of the `dmc` suite
    :param policy: one of `POLICIES`
    :param episodes: episodes per simulator (at least 2)
    :param seed: the seed of the resets and of the random actions
    :raises ValueError: an unknown policy or task, or fewer than 2 episodes
    """
    runs = _episodes(task, policy, episodes, seed)
    return LawCheck(task, policy, runs.envpool_returns, runs.dm_control_returns)


def observation_names(task: str) -> list[str]:
    """Return the names of a task's flat observation entries, e.g. ``"velocity[2]"``."""
    import envpool

    from perlin_rl.envs.dmc_pool import envpool_id

    spaces = envpool.make_spec(envpool_id(task)).observation_space.spaces
    names = []
    for key in DMC_OBSERVATION_KEYS[task]:
        size = int(np.prod(spaces[key].shape))
        names += [key] if size == 1 else [f"{key}[{i}]" for i in range(size)]
    return names


def check_observations(task: str, episodes: int, seed: int = 0) -> list[LawCheck]:
    """Compare the dynamics under sine actions: each observation entry's mean and mean |.|.

    :param task: a task of the `dmc` suite
    :param episodes: episodes per simulator (at least 2)
    :param seed: the seed of the resets
    :return: two checks per observation entry, named by `observation_names`
    """
    runs = _episodes(task, "sine", episodes, seed)
    checks = []
    for j, name in enumerate(observation_names(task)):
        ours, theirs = runs.envpool_obs[..., j], runs.dm_control_obs[..., j]
        checks.append(LawCheck(task, "sine", ours.mean(1), theirs.mean(1), f"mean {name}"))
        checks.append(
            LawCheck(task, "sine", np.abs(ours).mean(1), np.abs(theirs).mean(1), f"mean abs {name}")
        )
    return checks


def _check_all_policies(args: tuple[str, int, int]) -> list[LawCheck]:
    task, episodes, seed = args
    return [check_law(task, policy, episodes, seed) for policy in POLICIES]


def _check_observations(args: tuple[str, int, int]) -> list[LawCheck]:
    return check_observations(*args)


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


def observation_table(checks: Sequence[LawCheck]) -> list[str]:
    """Return a markdown table of the observation checks, a row per task: its largest z.

    A task agrees when every z of its statistics is below `z_bound` over all the checks.
    """
    bound = z_bound(len(checks))
    lines = [
        f"| task | episodes | statistics | largest z | at | z < {bound:.2f} |",
        "| --- | ---: | ---: | ---: | --- | --- |",
    ]
    for task in dict.fromkeys(c.task for c in checks):
        mine = [c for c in checks if c.task == task]
        worst = max(mine, key=LawCheck.z)
        verdict = "agrees" if worst.z() < bound else "**differs**"
        cells = [task, str(len(worst.envpool)), str(len(mine)), f"{worst.z():.2f}"]
        lines.append("| " + " | ".join([*cells, worst.statistic, verdict]) + " |")
    return lines


def main(argv: Sequence[str] | None = None) -> None:
    """Check the suite's tasks and print the table (see the module)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", default=",".join(DMC_OBSERVATION_KEYS))
    parser.add_argument("--episodes", type=int, default=100, help="episodes per simulator")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument(
        "--observations",
        action="store_true",
        help="check the dynamics under sine actions (every observation entry) instead",
    )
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
    check, table = (
        (_check_observations, observation_table)
        if args.observations
        else (_check_all_policies, law_table)
    )
    with ProcessPoolExecutor(args.workers) as pool:
        jobs = [(task, args.episodes, args.seed) for task in tasks]
        checks = [c for result in pool.map(check, jobs) for c in result]
    print("\n".join(table(checks)))


if __name__ == "__main__":
    main()
