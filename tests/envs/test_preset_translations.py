"""Appendix C's presets: framework-free data, translated once for SB3 and once for JAX, agreeing."""

import subprocess
import sys

import pytest
from torch import nn

from perlin_rl.envs import SUITE_SPECS, TABLES, preset
from perlin_rl.envs.presets import ACTIVATIONS, SB3_VF_COEF, ppo_hyperparams

SUITES = sorted({*TABLES, *SUITE_SPECS})


def test_the_data_is_plain_values() -> None:
    for suite in SUITES:
        for value in ppo_hyperparams(suite).values():
            assert isinstance(value, int | float | str | tuple | bool | None)
        assert ppo_hyperparams(suite)["activation"] in ACTIVATIONS


def test_importing_the_presets_imports_no_torch() -> None:
    code = (
        "import sys; import perlin_rl.envs.presets as p; p.ppo_hyperparams('base'); "
        "print('torch' in sys.modules)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split()[-1] == "False"


@pytest.mark.parametrize("noise", ["perlin", "gsde"])
@pytest.mark.parametrize("suite", SUITES)
def test_the_sb3_and_jax_translations_agree_on_every_field(suite: str, noise: str) -> None:
    trainer = pytest.importorskip("perlin_rl.jax.ppo.trainer")
    hp, sb3 = ppo_hyperparams(suite, noise), preset(suite, noise)
    policy = sb3["policy_kwargs"]
    assert policy["net_arch"] == {"pi": list(hp["hidden"]), "vf": list(hp["hidden"])}
    assert policy["activation_fn"] is getattr(nn, ACTIVATIONS[hp["activation"]])
    assert (policy["log_std_init"], policy["ortho_init"]) == (hp["log_std_init"], hp["ortho_init"])
    same = ("n_steps", "batch_size", "n_epochs", "learning_rate", "gae_lambda", "gamma")
    assert {k: sb3[k] for k in same} == {k: hp[k] for k in same}
    assert (sb3["ent_coef"], sb3.get("vf_coef", SB3_VF_COEF), sb3["max_grad_norm"]) == (
        hp["ent_coef"],
        hp["vf_coef"],
        hp["max_grad_norm"],
    )
    if hp["clip_range"] is None:  # Meta-World's schedule: SB3 only
        with pytest.raises(ValueError, match="has a clip schedule; choose one of"):
            trainer.ppo_settings(suite, noise=noise)
        return
    jax = trainer.ppo_settings(suite, noise=noise)
    assert sb3["clip_range"] == jax["clip_eps"] == hp["clip_range"]
    assert jax["num_envs"] == hp["n_envs"]
    assert (jax["num_steps"], jax["num_epochs"]) == (sb3["n_steps"], sb3["n_epochs"])
    assert jax["num_steps"] * jax["num_envs"] == jax["num_minibatches"] * sb3["batch_size"]
    for sb3_key, jax_key in [
        ("learning_rate", "learning_rate"),
        ("gamma", "gamma"),
        ("gae_lambda", "gae_lambda"),
        ("ent_coef", "ent_coef"),
        ("max_grad_norm", "max_grad_norm"),
    ]:
        assert sb3[sb3_key] == jax[jax_key]
    assert sb3.get("vf_coef", SB3_VF_COEF) == jax["vf_coef"]
    assert jax["hidden"] == tuple(policy["net_arch"]["pi"])
    assert jax["log_std_init"] == policy["log_std_init"]
