"""The complete runs of several results stores, read as one set for the figure reports.

Each run gets its arm (noise kind and resolved parameters), the env's keyword arguments and its
store's engine; runs that cannot be told apart, or one name meaning two arms, are refused.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from perlin_rl.experiments.report.tables import load_results
from perlin_rl.experiments.store.results_store import ResultsStore, utc_now

# A store without the key was written by the SB3 harness (the jax engine writes "jax").
DEFAULT_ENGINE = "sb3"


@dataclass(frozen=True)
class StoreSet:
    """The complete runs and their records of one or more stores.

    :param dirs: the output dirs, in the order given
    :param runs: one row per complete run: the store's columns plus store (its dir), engine,
        env_kwargs and arm (canonical JSON), noise_kind and arm_label (e.g. "perlin k_speed=0.1")
    :param records: the records of those runs, with env, suite, noise and seed
    :param counts: per dir, the number of runs per status
    :param physics: per env, what stepped it, as the jax engine's stores record it (its meta's
        "physics"; SB3's stores do not: their envs are the gymnasium ones)
    """

    dirs: tuple[str, ...]
    runs: pd.DataFrame
    records: pd.DataFrame
    counts: dict[str, dict[str, int]]
    physics: dict[str, str] = field(default_factory=dict)

    @property
    def engines(self) -> list[str]:
        """The engines of the stores' complete runs, in order of appearance."""
        return list(dict.fromkeys(self.runs["engine"])) if not self.runs.empty else []

    def physics_sentence(self) -> str:
        """Return "Physics: ..." naming what stepped the envs, each with its envs; "" if unknown.

        Envs that share a simulator are named together, or counted when more than three.
        """
        envs_of: dict[str, list[str]] = {}
        for env, what in self.physics.items():
            envs_of.setdefault(what, []).append(env)
        named = {
            what: ", ".join(f"`{e}`" for e in envs) if len(envs) <= 3 else f"{len(envs)} envs"
            for what, envs in envs_of.items()
        }
        parts = [f"{what} ({envs})" for what, envs in named.items()]
        return f"Physics: {'; '.join(parts)}." if parts else ""


def generated_line(stores: StoreSet, against: StoreSet | None, with_engines: bool) -> str:
    """Return a report's "Generated ..." line: when, and from which stores.

    It names each store's runs by status, then the engine (`with_engines`), the `--against`
    stores and the physics, where there are some.
    """
    counts = "; ".join(
        f"`{d}`: " + ", ".join(f"{n} {status}" for status, n in c.items())
        for d, c in stores.counts.items()
    )
    engines = f" (engine: {', '.join(stores.engines) or 'none'})" if with_engines else ""
    line = f"Generated {utc_now()} from {counts}{engines}."
    if against is not None:
        line += f" Against: {', '.join(f'`{d}`' for d in against.dirs)}."
    if stores.physics:
        line += f" {stores.physics_sentence()}"
    return line


def markdown_table(header: list[str], rows: list[list[str]]) -> list[str]:
    """Return the lines of a markdown table.

    :param header: the column titles
    :param rows: the cells, row by row
    """
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return lines + ["| " + " | ".join(row) + " |" for row in rows]


def _canonical(value: object) -> str:
    return json.dumps(value if value is not None else {}, sort_keys=True)


def _arm_label(kind: str, params: dict) -> str:
    return " ".join([kind, *(f"{key}={value}" for key, value in sorted(params.items()))])


def _describe(config_json: str, noise: str) -> dict[str, str]:
    document = json.loads(config_json)
    config = document.get("config", {})
    kind = config.get("noise", {}).get("kind", noise)
    params = document.get("noise_kwargs", {})
    return {
        "env_kwargs": _canonical(config.get("env_kwargs")),
        "noise_kind": kind,
        "arm": _canonical({"kind": kind, "noise_kwargs": params}),
        "arm_label": _arm_label(kind, params),
    }


def load_stores(dirs: Sequence[str | Path], one_engine: bool = True) -> StoreSet:
    """Read the complete runs of the stores of several output dirs as one set.

    :param dirs: output dirs (each holding a results.sqlite)
    :param one_engine: refuse stores of different engines (runs paired by seed must share one)
    :return: the runs and records of every store
    :raises ValueError: no dir; a run (env, noise, seed) in two stores; a noise name that is
        two arms, or an env run with two sets of env_kwargs; two engines where one is needed
    """
    if not dirs:
        raise ValueError("no output dir given; name one or more dirs holding a results.sqlite")
    runs, records, counts, physics = [], [], {}, {}
    for out_dir in map(str, dirs):
        with ResultsStore.in_dir(out_dir, readonly=True) as store:
            store_runs, store_records = load_results(store)
            counts[out_dir] = store.counts()
            engine = store.get_meta("engine") or DEFAULT_ENGINE
            physics.update(json.loads(store.get_meta("physics") or "{}"))
        if store_runs.empty:
            continue
        described = pd.DataFrame(
            [
                _describe(c, n)
                for c, n in zip(store_runs["config_json"], store_runs["noise"], strict=True)
            ],
            index=store_runs.index,
        )
        runs.append(store_runs.assign(store=out_dir, engine=engine, **described))
        records.append(store_records)
    if not runs:
        return StoreSet(tuple(map(str, dirs)), pd.DataFrame(), pd.DataFrame(), counts, physics)
    merged = pd.concat(runs, ignore_index=True)
    _check(merged, one_engine)
    all_records = pd.concat(records, ignore_index=True)
    return StoreSet(tuple(map(str, dirs)), merged, all_records, counts, physics)


def load_against(against: Sequence[str | Path], stores: StoreSet) -> StoreSet | None:
    """Read another engine's stores of the same tasks, to be compared unpaired with `stores`.

    :param against: output dirs; none: nothing to compare with
    :param stores: the runs they are compared with (`load_stores`)
    :return: their runs, or None when `against` is empty
    :raises ValueError: see `load_stores`; `against` holds runs of an engine of `stores`
    """
    if not against:
        return None
    other = load_stores(against)
    if set(other.engines) & set(stores.engines):
        raise ValueError(
            f"the --against stores hold runs of the {stores.engines[0]} engine, whose runs are "
            "paired by seed with the others: name them among the DIRs instead"
        )
    return other


def _check(runs: pd.DataFrame, one_engine: bool) -> None:
    twice = runs[runs.duplicated(["env", "noise", "seed"], keep=False)]
    if not twice.empty:
        first = twice.iloc[0]
        stores = twice[twice["run_id"] == first["run_id"]]["store"].tolist()
        raise ValueError(
            f"run {first['run_id']!r} is complete in more than one store ({', '.join(stores)}); "
            "report each store apart or leave one out"
        )
    for (env, noise), group in runs.groupby(["env", "noise"], sort=False):
        if group["arm"].nunique() > 1:
            labels = ", ".join(dict.fromkeys(group["arm_label"] + " in " + group["store"]))
            raise ValueError(
                f"noise {noise!r} of {env!r} is two arms: {labels}; report those stores apart"
            )
    for env, group in runs.groupby("env", sort=False):
        if group["env_kwargs"].nunique() > 1:
            kwargs = ", ".join(dict.fromkeys(group["env_kwargs"] + " in " + group["store"]))
            raise ValueError(
                f"the runs of {env!r} differ in env_kwargs: {kwargs}; report those stores apart"
            )
    engines = list(dict.fromkeys(runs["engine"]))
    if one_engine and len(engines) > 1:
        raise ValueError(
            f"the stores hold runs of {len(engines)} engines ({', '.join(engines)}); runs are "
            "paired by seed within one engine only: report each engine's stores apart"
        )
