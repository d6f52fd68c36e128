"""Importing perlin_rl, every subpackage and module of it, changes nothing in SB3."""

import subprocess
import sys

SCRIPT = """
import importlib, pkgutil
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm

classes = (BaseAlgorithm, OnPolicyAlgorithm, OffPolicyAlgorithm)
before = [dict(vars(cls)) for cls in classes]
setup_learn = BaseAlgorithm._setup_learn
import perlin_rl
for module in pkgutil.walk_packages(perlin_rl.__path__, "perlin_rl."):
    try:
        importlib.import_module(module.name)
    except ModuleNotFoundError as error:  # an optional extra (jax) that is not installed
        if not (error.name or "").startswith(("jax", "flax", "optax")):
            raise
assert BaseAlgorithm._setup_learn is setup_learn, "BaseAlgorithm._setup_learn was replaced"
for cls, attrs in zip(classes, before):
    assert dict(vars(cls)) == attrs, f"{cls.__name__} was changed"
print("unchanged")
"""


def test_importing_every_perlin_rl_module_leaves_sb3_untouched():
    result = subprocess.run(
        [sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.strip().endswith("unchanged")
