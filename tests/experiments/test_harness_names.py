"""`perlin_rl.experiments` hands on the documented names, each from its module on first use."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import perlin_rl.experiments as harness

SRC = Path(__file__).resolve().parents[2] / "src"


@pytest.mark.parametrize("name", harness.__all__)
def test_each_name_is_the_one_its_module_defines(name):
    value = getattr(harness, name)
    assert value.__name__ == name
    assert value.__module__.startswith("perlin_rl.experiments.")
    assert getattr(sys.modules[value.__module__], name) is value


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="has no attribute 'run_sweeps'"):
        _ = harness.run_sweeps


def test_reading_a_store_and_reporting_load_no_engine():
    code = (
        "import json, sys\n"
        "import perlin_rl.experiments as harness\n"
        "harness.ResultsStore, harness.write_report, harness.SweepConfig\n"
        "print(json.dumps(sorted(m for m in ('torch', 'stable_baselines3', 'jax') "
        "if m in sys.modules)))\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(SRC)},
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout) == []
