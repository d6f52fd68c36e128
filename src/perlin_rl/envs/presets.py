"""Appendix C's PPO hyper-parameters (tables 1-3) as keyword arguments of SB3 2.9's PPO.

Normalisation is not a PPO argument: :func:`normalization` gives the VecNormalize settings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal, get_args

from perlin_rl.envs.suites import BASE, SUITE_SPECS
from perlin_rl.noise.perlin_process import DEFAULT_K_SPEED

PAPER_NOISES = ("perlin", "white", "gsde", "pink", "halfbeta")
"""The five noises of the paper's tables, one column each. Only gSDE's PPO column and Perlin's
``k_speed`` differ, so these tables need no other noise name: which explorations exist is the
noise layer's to say (``perlin_rl.noise.check_exploration``), and any other name takes the shared
column."""

SampleReading = Literal["total", "per_env"]
"""The two readings of the tables' "number samples (n_steps)" (see :func:`preset`)."""
SAMPLE_READINGS: tuple[str, ...] = get_args(SampleReading)
DEFAULT_SAMPLE_READING: SampleReading = "total"


@dataclass(frozen=True)
class PresetTable:
    """One column of appendix C's tables, as the paper writes it.

    :param total_samples: "number samples (n_steps)": the number the table prints, read by
        :func:`preset` as the rollout's total over the ``n_envs`` envs or as SB3's per-env
        ``n_steps`` (see there for both readings).
    :param n_envs: "num parallel envs".
    :param gae_lambda: GAE lambda.
    :param gamma: discount factor.
    :param n_epochs: epochs of actor and critic (the same in every column).
    :param learning_rate: Adam's learning rate of actor and critic.
    :param batch_size: minibatch size.
    :param clip_range: PPO clip; None means Meta-World's schedule (:class:`MetaWorldClipSchedule`).
    :param max_grad_norm: gradient norm clip.
    :param initial_std: the policy's initial standard deviation.
    :param k_speed: Perlin's speed (the Perlin column's; tables 2-3 print it in every column).
    :param ent_coef: entropy coefficient.
    :param norm_obs: VecNormalize of the observations.
    :param norm_reward: VecNormalize of the rewards.
    :param ortho_init: orthogonal initialisation of the networks (SB3's default).
    :param vf_coef: value-loss coefficient (SB3's default; the tables print none).
    :param hidden: hidden layer widths of actor and critic, each its own MLP.
    :param activation: the hidden layers' activation, a name of ``ACTIVATIONS``.
    """

    total_samples: int
    n_envs: int
    gae_lambda: float
    gamma: float
    n_epochs: int
    learning_rate: float
    batch_size: int
    clip_range: float | None
    max_grad_norm: float
    initial_std: float
    k_speed: float = DEFAULT_K_SPEED
    ent_coef: float = 0.0
    norm_obs: bool = True
    norm_reward: bool = True
    ortho_init: bool = True
    vf_coef: float = 0.5
    hidden: tuple[int, ...] = (64, 64)
    activation: str = "tanh"


ACTIVATIONS: dict[str, str] = {"tanh": "Tanh", "relu": "ReLU"}
"""Activation names of the tables, with the ``torch.nn`` class each one is for SB3."""


TABLES: dict[str, PresetTable] = {
    # Table 1: MountainCar, custom mazes, MujocoMaze, DMC.
    "base": PresetTable(2048, 4, 0.95, 0.99, 10, 2.5e-4, 128, 0.2, 0.5, 1.0),
    # Table 2: PyBullet (the gSDE paper's settings).
    "pybullet": PresetTable(8192, 4, 0.9, 0.99, 20, 3e-4, 128, 0.4, 0.5, 0.33),
    # Table 3: Meta-World (adapted from Li et al., 2024).
    "metaworld": PresetTable(16000, 4, 0.95, 0.99, 10, 1e-3, 500, None, 0.5, 1.0),
}
"""Appendix C's tables by name, the columns of perlin, white, pink and halfbeta."""

# Table 1's gSDE column differs: 20 epochs, full-batch updates and a new exploration matrix every
# 4 steps. Its critic learning rate of 3e-4 cannot be had: SB3's PPO trains actor and critic with
# one optimiser and one learning rate, so both use the actor's 2.5e-4.
_GSDE_BASE = {"n_epochs": 20, "batch_size": 2048}
_GSDE_SAMPLE_FREQ = {"base": 4}


class MetaWorldClipSchedule:
    """Table 3's PPO clip: linear from 0.25 to 0.01 over the first 2/3 of training, then 0.01.

    A callable of SB3's ``progress_remaining`` (1 at the start of training, 0 at the end), and a
    class rather than a closure so that ``model.save`` pickles it.

    :param start: the clip at the start.
    :param end: the clip from ``fraction`` of training on.
    :param fraction: the fraction of training over which the clip falls.
    """

    def __init__(self, start: float = 0.25, end: float = 0.01, fraction: float = 2 / 3) -> None:
        self.start = start
        self.end = end
        self.fraction = fraction

    def __call__(self, progress_remaining: float) -> float:
        """Return the clip at a point of training.

        :param progress_remaining: 1 - elapsed fraction of training, as SB3 passes it.
        """
        done = min((1.0 - progress_remaining) / self.fraction, 1.0)
        return self.start + (self.end - self.start) * done

    def __repr__(self) -> str:
        return (
            f"MetaWorldClipSchedule(start={self.start}, end={self.end}, "
            f"fraction={self.fraction:.4g})"
        )


def table(suite: str) -> PresetTable:
    """Return appendix C's table that applies to a suite.

    :param suite: a suite name of ``SUITES``, ``"base"``, or a table name (``"pybullet"``,
        ``"metaworld"``).
    :raises ValueError: an unknown name, listing the known ones.
    """
    if suite in TABLES:
        return TABLES[suite]
    if suite in SUITE_SPECS:
        return TABLES[SUITE_SPECS[suite].table]
    known = ", ".join(dict.fromkeys([BASE, *SUITE_SPECS, *TABLES]))
    raise ValueError(f"unknown suite '{suite}'; choose one of: {known}")


def ppo_hyperparams(
    suite: str,
    noise: str = "perlin",
    n_envs: int | None = None,
    samples: SampleReading = DEFAULT_SAMPLE_READING,
) -> dict[str, Any]:
    """Return the suite's appendix C PPO hyper-parameters as plain data, for any engine.

    Numbers, tuples and names only (``activation`` "tanh", ``clip_range`` None for Meta-World's
    schedule, ``n_steps`` per env under the reading ``samples``); :func:`preset` translates
    them to SB3's keyword arguments, ``perlin_rl.jax.ppo.trainer.ppo_settings`` to the JAX
    trainer's settings. Arguments and errors: those of :func:`preset`.
    """
    tab = table(suite)
    if samples not in SAMPLE_READINGS:
        raise ValueError(
            f"unknown samples reading {samples!r}; choose one of: {', '.join(SAMPLE_READINGS)}"
        )
    envs = tab.n_envs if n_envs is None else n_envs
    if envs < 1 or (samples == "total" and tab.total_samples % envs):
        raise ValueError(
            f"n_envs={envs} must be a positive divisor of the {tab.total_samples} samples per "
            "rollout of the table"
        )
    hyperparams: dict[str, Any] = {
        "n_envs": envs,
        "n_steps": tab.total_samples // envs if samples == "total" else tab.total_samples,
        "batch_size": tab.batch_size,
        "n_epochs": tab.n_epochs,
        "learning_rate": tab.learning_rate,
        "gae_lambda": tab.gae_lambda,
        "gamma": tab.gamma,
        "clip_range": tab.clip_range,
        "ent_coef": tab.ent_coef,
        "vf_coef": tab.vf_coef,
        "max_grad_norm": tab.max_grad_norm,
        "hidden": tab.hidden,
        "activation": tab.activation,
        "log_std_init": math.log(tab.initial_std),
        "ortho_init": tab.ortho_init,
    }
    if noise == "gsde" and tab is TABLES["base"]:
        hyperparams.update(_GSDE_BASE)
    return hyperparams


SB3_VF_COEF = 0.5
"""SB3 2.9 PPO's default value-loss coefficient (what `preset` leaves out when a table has it)."""


def preset(
    suite: str,
    noise: str = "perlin",
    n_envs: int | None = None,
    samples: SampleReading = DEFAULT_SAMPLE_READING,
) -> dict[str, Any]:
    """Return the suite's appendix C hyper-parameters as SB3 2.9 ``PPO`` keyword arguments.

    The SB3 translation of :func:`ppo_hyperparams`: every field, the activation as its
    ``torch.nn`` class (torch is imported here, not when the presets are).

    The tables' "number samples (n_steps)" has two readings, chosen by ``samples``:

    - ``"total"`` (the default): the rollout's total over the envs, so SB3's per-env
      ``n_steps = total / n_envs``: 512 (base), 2048 (PyBullet), 4000 (Meta-World). This is
      what the cited sources mean: the gSDE paper's PyBullet PPO collects 16 envs x 512 = 8192
      samples per rollout, table 2's number, and table 1's gSDE batch of 2048 is then one
      full-batch update per epoch.
    - ``"per_env"``: the parenthesis names SB3's own parameter, which is per env, so
      ``n_steps`` is the table's number and a rollout holds ``n_envs`` times as many samples
      (8192 in table 1 with 4 envs): a quarter of the PPO iterations per sample, and GAE over
      rollouts four times as long.

    Normalisation and the noise's own parameters are not PPO arguments: see
    :func:`normalization` and :func:`noise_kwargs`; gSDE also needs ``use_sde=True``.

    :param suite: a suite name, ``"base"`` or a table name (see :func:`table`).
    :param noise: the column: ``"gsde"`` has its own; every other exploration (``perlin``,
        ``white``, ``pink``, ``halfbeta``, ...) takes the shared one. Callers check the name
        with ``perlin_rl.noise.check_exploration``.
    :param n_envs: the number of parallel envs; None for the table's 4. Under ``"total"`` the
        samples per rollout stay the table's.
    :param samples: the reading of "number samples (n_steps)": ``"total"`` or ``"per_env"``.
    :raises ValueError: an unknown suite or reading, or (under ``"total"``) ``n_envs``
        not dividing the total.
    """
    from torch import nn

    hp = ppo_hyperparams(suite, noise, n_envs, samples)
    hidden = list(hp["hidden"])
    kwargs: dict[str, Any] = {
        "n_steps": hp["n_steps"],
        "batch_size": hp["batch_size"],
        "n_epochs": hp["n_epochs"],
        "learning_rate": hp["learning_rate"],
        "gae_lambda": hp["gae_lambda"],
        "gamma": hp["gamma"],
        "clip_range": MetaWorldClipSchedule() if hp["clip_range"] is None else hp["clip_range"],
        "ent_coef": hp["ent_coef"],
        "max_grad_norm": hp["max_grad_norm"],
        "policy_kwargs": {
            "net_arch": {"pi": hidden, "vf": list(hidden)},
            "activation_fn": getattr(nn, ACTIVATIONS[hp["activation"]]),
            "log_std_init": hp["log_std_init"],
            "ortho_init": hp["ortho_init"],
        },
    }
    # Every table's value-loss coefficient is SB3's own default: left to SB3, as before the
    # field was carried, so that every stored run's resolved config (and hash) stays the same.
    if hp["vf_coef"] != SB3_VF_COEF:
        kwargs["vf_coef"] = hp["vf_coef"]
    return kwargs


def noise_kwargs(suite: str, noise: str = "perlin") -> dict[str, Any]:
    """Return the noise's own parameters of the suite's table (``make_model(noise_kwargs=)``).

    Perlin: ``k_speed``; gSDE: ``sde_sample_freq`` (4 in table 1, "n.a." in tables 2-3, which
    leaves SB3's default of one exploration matrix per rollout); the others take none (pink's and
    halfbeta's beta is their kind).

    :param suite: as :func:`preset` takes.
    :param noise: as :func:`preset` takes.
    """
    tab = table(suite)
    if noise == "perlin":
        return {"k_speed": tab.k_speed}
    if noise == "gsde":
        table_name = next(name for name, t in TABLES.items() if t is tab)
        freq = _GSDE_SAMPLE_FREQ.get(table_name)
        return {} if freq is None else {"sde_sample_freq": freq}
    return {}


def normalization(suite: str) -> dict[str, Any]:
    """Return VecNormalize's settings for a suite: its table's observation and reward flags.

    :param suite: as :func:`preset` takes.
    """
    tab = table(suite)
    return {"norm_obs": tab.norm_obs, "norm_reward": tab.norm_reward, "gamma": tab.gamma}
