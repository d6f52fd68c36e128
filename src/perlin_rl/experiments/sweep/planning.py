"""Planning a sweep into its store: each run's row, the one-config check, what made the numbers.

A store holds one sweep config; `plan` refuses another before writing anything.
"""

from __future__ import annotations

import json
import sys
from typing import Any

from perlin_rl.experiments.config.documents import config_hash
from perlin_rl.experiments.config.run_config import RunConfig
from perlin_rl.experiments.config.sweep_config import SweepConfig
from perlin_rl.experiments.store.results_store import ResultsStore, utc_now
from perlin_rl.experiments.store.schema import SCHEMA_KEY, SCHEMA_VERSION
from perlin_rl.extras import installed_version

# Distributions whose versions a report names (what produced the numbers).
VERSIONED = (
    "perlin-rl",
    "numpy",
    "torch",
    "stable-baselines3",
    "sb3-contrib",
    "gymnasium",
    "gymnasium-robotics",
    "mujoco",
    "dm-control",
    "metaworld",
    "pybullet",
    "colorednoise",
    "rliable",
    "ray",
)


def package_versions() -> dict[str, str]:
    """Return the installed versions of the packages that shape the results.

    :return: distribution name -> version (or "not installed"), and "python"
    """
    versions = {"python": sys.version.split()[0]}
    for name in VERSIONED:
        versions[name] = installed_version(name) or "not installed"
    return versions


def planned_rows(config: SweepConfig) -> list[dict[str, Any]]:
    """Resolve every run of a sweep into its row of the store, without touching any store.

    Resolving applies the suite presets, which refuse settings a preset cannot take (an
    n_envs that does not divide its samples), so a sweep calls it before creating its store.

    :param config: the sweep
    :return: one mapping per run, in sweep order, as `ResultsStore.add_runs` takes them
    :raises ValueError: naming a setting the presets refuse
    """
    rows = []
    for run in config.runs():
        resolved = run.resolved()
        rows.append(
            {
                "run_id": run.run_id,
                "env": run.env,
                "suite": run.suite,
                "noise": run.noise.name,
                "seed": run.seed,
                "config_json": json.dumps(resolved, sort_keys=True),
                "config_hash": config_hash(resolved),
            }
        )
    return rows


def plan(
    store: ResultsStore,
    config: SweepConfig,
    retry_failed: bool = False,
    rows: list[dict[str, Any]] | None = None,
) -> list[RunConfig]:
    """Put the sweep's runs in the store and return those still to do.

    A store holds one sweep config: another config is refused, before anything is written.
    Complete runs are skipped, pending and running (interrupted) ones are returned, failed
    ones only with retry_failed.

    :param store: the store of the output dir
    :param config: the sweep
    :param retry_failed: also return the failed runs
    :param rows: `planned_rows(config)` if already computed
    :return: the runs to execute, in sweep order
    :raises ValueError: if the store was made by another sweep config
    """
    document = config.model_dump(mode="json")
    digest = config_hash(document)
    stored = store.get_meta("sweep_hash")
    if stored is not None and stored != digest:
        differs = _differences(json.loads(store.get_meta("sweep_json") or "{}"), document)
        raise ValueError(
            f"{str(store.path)!r} holds results of another config ({differs}); use another "
            "--out, or the config that made it"
        )
    rows = planned_rows(config) if rows is None else rows
    stored_runs = {row["run_id"]: row for row in store.runs()}
    for row in rows:
        there = stored_runs.get(row["run_id"])
        if there is not None and there["config_hash"] != row["config_hash"]:
            raise ValueError(
                f"run {row['run_id']!r} in {str(store.path)!r} was made with another resolved "
                "config (a preset or default changed); use another --out"
            )
    meta = {"sweep_hash": digest, "sweep_json": json.dumps(document, sort_keys=True)}
    if stored is None:
        meta["created"] = utc_now()
    meta["versions"] = json.dumps(package_versions())
    meta[SCHEMA_KEY] = str(SCHEMA_VERSION)
    store.set_meta(meta)
    store.add_runs(rows)
    stored_runs = {row["run_id"]: row for row in store.runs()}
    runs = config.runs()
    wanted = {"pending", "running"} | ({"failed"} if retry_failed else set())
    return [run for run in runs if stored_runs[run.run_id]["status"] in wanted]


def _differences(stored: dict[str, Any], wanted: dict[str, Any], most: int = 3) -> str:
    # Name what the store holds where it differs, so that a user sees which flag to change.
    keys = [k for k in sorted(stored.keys() | wanted.keys()) if stored.get(k) != wanted.get(k)]
    parts = [
        "{} {} there, {} here".format(key, *map(_short, _arms(stored.get(key), wanted.get(key))))
        for key in keys[:most]
    ]
    if len(keys) > most:
        parts.append(f"{len(keys) - most} more keys differ")
    return "; ".join(parts) or "an older sweep hash"


def _arms(there: Any, here: Any) -> tuple[Any, Any]:
    # Noise arms by name when the names differ, else the first arm that differs, in full.
    def names(value: Any) -> list[str] | None:
        named = isinstance(value, list) and all(isinstance(a, dict) and "name" in a for a in value)
        return [arm["name"] for arm in value] if named else None

    if names(there) is None or names(here) is None:
        return there, here
    if names(there) != names(here):
        return names(there), names(here)
    return next((a, b) for a, b in zip(there, here, strict=True) if a != b)


def _short(value: Any, width: int = 90) -> str:
    text = json.dumps(value, sort_keys=True)
    return text if len(text) <= width else text[: width - 3] + "..."
