"""The results stores committed under results/ resume with the configs of experiments/."""

import shutil
from pathlib import Path

import pytest

from perlin_rl.experiments.config.parsing import build_sweep_config
from perlin_rl.experiments.store.results_store import ResultsStore
from perlin_rl.experiments.sweep.planning import plan

ROOT = Path(__file__).resolve().parents[3]
STORES = sorted((ROOT / "results").glob("*/results.sqlite"))


def test_some_store_is_committed():
    assert STORES, "results/ holds no committed results store"


@pytest.mark.parametrize("store_path", STORES, ids=lambda path: path.parent.name)
def test_committed_store_resumes_with_its_config(store_path, tmp_path):
    config_path = ROOT / "experiments" / f"{store_path.parent.name}.yaml"
    assert config_path.exists(), f"no sweep config {config_path.name} for {store_path}"
    copy = tmp_path / "results.sqlite"
    shutil.copyfile(store_path, copy)
    config = build_sweep_config(config_path)
    with ResultsStore(copy) as store:
        before = store.counts()
        todo = plan(store, config)  # raises if the sweep or any run's resolved config changed
        assert store.counts().get("complete", 0) == before.get("complete", 0)
        assert len(todo) == len(config.runs()) - before.get("complete", 0) - before.get("failed", 0)
