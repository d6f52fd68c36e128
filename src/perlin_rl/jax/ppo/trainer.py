"""Train many PPO agents at once: seeds x noises vmapped in one compiled program.

`train_many` builds NoisyPPO from appendix C's preset (either reading of its n_steps), compiles
once, runs, and returns every lane's evaluations as numpy arrays, with compile and run times.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import jax
import numpy as np
from jax.sharding import Mesh, PartitionSpec

from perlin_rl.envs.presets import (
    DEFAULT_SAMPLE_READING,
    SampleReading,
    noise_kwargs,
    ppo_hyperparams,
    table,
)
from perlin_rl.envs.suites import actions_are
from perlin_rl.jax.base import DEVICES_AXIS, LANES_AXIS
from perlin_rl.jax.envs import make_jax_env
from perlin_rl.jax.envs.host_env import HostEnv
from perlin_rl.jax.ppo.algorithm import NoisyPPO
from perlin_rl.jax.ppo.evaluation import Evaluation, evaluate
from perlin_rl.jax.ppo.gsde import GSDEPPO, GSDEMatrices
from perlin_rl.jax.registry import NoiseSwitch, make_jax_noise
from perlin_rl.metrics.smoothness import jerk_order
from perlin_rl.noise import GSDE, check_exploration
from perlin_rl.noise.base import check_int_at_least
from perlin_rl.noise.registry import DEFAULT_SDE_SAMPLE_FREQ
from perlin_rl.policy_std import check_std


def ppo_settings(
    suite: str = "base",
    samples: SampleReading = DEFAULT_SAMPLE_READING,
    n_envs: int | None = None,
    noise: str = "perlin",
) -> dict[str, Any]:
    """Return appendix C's PPO hyper-parameters as NoisyPPO settings: the JAX translation.

    Every field of `perlin_rl.envs.presets.ppo_hyperparams` (their one home) is carried or,
    where the trainer has no such option (another activation, no orthogonal init, a clip
    schedule), refused.

    :param suite: a suite or table name, as `perlin_rl.envs.preset` takes
    :param samples: the reading of "number samples (n_steps)": "total" or "per_env"
    :param n_envs: parallel envs per agent; None for the table's 4
    :param noise: the table's column: "gsde" has its own (table 1: 20 epochs, batch 2048),
        every other noise the shared one
    """
    hp = ppo_hyperparams(suite, noise, n_envs=n_envs, samples=samples)
    tab = table(suite)
    if hp["clip_range"] is None:
        raise ValueError(f"suite {suite!r} has a clip schedule; choose one of: base, pybullet")
    # The flax networks are SB3's MlpPolicy: tanh layers, orthogonal init.
    if hp["activation"] != "tanh" or not hp["ortho_init"]:
        raise ValueError(
            f"suite {suite!r} asks for activation {hp['activation']!r} and ortho_init "
            f"{hp['ortho_init']}; the JAX trainer has tanh with orthogonal init only"
        )
    return {
        "num_envs": hp["n_envs"],
        "num_steps": hp["n_steps"],
        "num_minibatches": hp["n_steps"] * hp["n_envs"] // hp["batch_size"],
        "num_epochs": hp["n_epochs"],
        "learning_rate": hp["learning_rate"],
        "gamma": hp["gamma"],
        "gae_lambda": hp["gae_lambda"],
        "clip_eps": hp["clip_range"],
        "ent_coef": hp["ent_coef"],
        "vf_coef": hp["vf_coef"],
        "max_grad_norm": hp["max_grad_norm"],
        "norm_obs": tab.norm_obs,
        "norm_reward": tab.norm_reward,
        "hidden": tuple(hp["hidden"]),
        "log_std_init": hp["log_std_init"],
    }


@dataclass
class ManyRuns:
    """The evaluations of every (noise, seed) lane of one compiled program.

    :param noises: the noise kinds, in lane order of axis 0
    :param seeds: the seeds, axis 1
    :param evaluations: `Evaluation` of numpy arrays (n_noises, n_seeds, n_evals)
    :param compile_seconds: time to trace and compile
    :param run_seconds: time to run the compiled program
    :param run_cpu_seconds: CPU time of this process (all its threads) while it ran
    :param timesteps: environment steps per lane actually trained (whole rollouts)
    :param host_setup_seconds: the part of `run_seconds` the host simulators spent building
        their envs (envpool's DMC pools, built afresh in each call from its lanes' seeds)
    :param settings: the NoisyPPO settings used
    """

    noises: tuple[str, ...]
    seeds: tuple[int, ...]
    evaluations: Evaluation
    compile_seconds: float
    run_seconds: float
    run_cpu_seconds: float
    timesteps: int
    host_setup_seconds: float = 0.0
    settings: dict[str, Any] = field(default_factory=dict)

    def final_returns(self) -> np.ndarray:
        """Return the last deterministic evaluation return of each lane, (n_noises, n_seeds)."""
        return np.asarray(self.evaluations.return_mean)[..., -1]

    def _steps(self) -> int:
        return self.timesteps * len(self.noises) * len(self.seeds)

    def steps_per_second(self) -> float:
        """Return training environment steps per second over all lanes (compile excluded)."""
        return self._steps() / self.run_seconds

    def steady_steps_per_second(self) -> float:
        """Return training steps per second over all lanes, the host envs' building excluded.

        The rate of a long run, where building the envs once per call is a small part.
        """
        return self._steps() / (self.run_seconds - self.host_setup_seconds)


def build_algorithm(
    env_id: str,
    noises: Sequence[str],
    timesteps: int,
    eval_every: int,
    eval_episodes: int = 10,
    suite: str = "base",
    samples: SampleReading = DEFAULT_SAMPLE_READING,
    n_envs: int | None = None,
    noise_params: Sequence[dict[str, Any]] | None = None,
    normalize: bool | None = None,
    std: str = "sb3",
    env_kwargs: dict[str, Any] | None = None,
) -> tuple[NoisyPPO, dict[str, Any]]:
    """Return the NoisyPPO of a preset, with one noise branch per kind, and its settings.

    Noises ["gsde", ...] (gSDE only) give a `GSDEPPO` with the preset's gSDE column, one branch
    per gsde (each with its `sde_sample_freq`); gSDE beside other kinds is refused.

    :param env_id: an id of `perlin_rl.jax.envs.JAX_ENV_IDS`
    :param noises: noise kinds, one branch each (a kind may repeat with other parameters)
    :param timesteps: training steps per agent (rounded up to whole evaluation periods)
    :param eval_every: steps between evaluations (rounded up to whole rollouts)
    :param eval_episodes: episodes per evaluation
    :param suite: the preset's suite or table
    :param samples: the reading of n_steps
    :param n_envs: parallel envs per agent
    :param noise_params: the parameters of each noise; None gives every noise the preset's
        (Perlin's k_speed, gSDE's sde_sample_freq of the table)
    :param normalize: VecNormalize of observations and rewards; None = the preset's
    :param std: the actor's std, "sb3" or "softplus" (the noisy SB3 policy's option `std`);
        gSDE's std is SB3's own, so it takes "sb3" only
    :param env_kwargs: keyword arguments of the env (`make_jax_env`), e.g. the mazes'
        ``{"contacts": False}``
    """
    env, env_params = make_jax_env(env_id, **(env_kwargs or {}))
    is_gsde = _is_gsde_program(noises)
    settings = ppo_settings(suite, samples, n_envs, GSDE if is_gsde else "perlin")
    if normalize is not None:
        settings.update(norm_obs=normalize, norm_reward=normalize)
    n_dims = int(env.action_space(env_params).shape[0])
    if noise_params is None:
        noise_params = [noise_kwargs(suite, kind) for kind in noises]
    if len(noise_params) != len(noises):
        raise ValueError(f"{len(noise_params)} noise_params for {len(noises)} noises")
    if is_gsde:
        if check_std(std) != "sb3":
            raise ValueError(f"std {std!r} is the noisy policy's; gsde has SB3's own: choose sb3")
        for params in noise_params:
            check_exploration(GSDE, params)
        freqs = tuple(p.get("sde_sample_freq", DEFAULT_SDE_SAMPLE_FREQ) for p in noise_params)
        cls, noise = GSDEPPO, GSDEMatrices(freqs, settings["hidden"][-1], n_dims)
    else:
        settings["std"] = check_std(std)
        branches = tuple(
            make_jax_noise(kind, n_dims, **params)
            for kind, params in zip(noises, noise_params, strict=True)
        )
        cls, noise = NoisyPPO, NoiseSwitch(branches)
    rollout = settings["num_envs"] * settings["num_steps"]
    eval_freq = rollout * max(1, math.ceil(eval_every / rollout))
    algo = cls.create(
        env=env,
        eval_env=env.twin() if isinstance(env, HostEnv) else None,
        env_params=env_params,
        total_timesteps=int(timesteps),
        eval_freq=eval_freq,
        noise=noise,
        eval_episodes=eval_episodes,
        jerk_order=jerk_order(actions_are(env_id)),
        **settings,
    )
    return algo.replace(eval_callback=evaluate), {**settings, "eval_freq": eval_freq}


def _is_gsde_program(noises: Sequence[str]) -> bool:
    gsde = [kind for kind in noises if kind == GSDE]
    if gsde and len(gsde) < len(noises):
        others = [kind for kind in noises if kind != GSDE]
        raise ValueError(
            f"gsde trains in a program of its own (its actor and PPO settings differ); call "
            f"train_many once per program, choose one of: {gsde}, {others}"
        )
    return bool(gsde)


# Lanes per call of the compiled program: a call's results are kept as soon as it ends, and its
# memory stays bounded (each lane holds its rollout, 4 x 2048 steps under the per_env reading).
MAX_LANES = 50


LanePart = Callable[[Sequence[tuple[int, int]], Evaluation], None]
"""A callback of `train_many`: (noise index, seed index) of each lane of one call, and those
lanes' evaluations as numpy arrays (n_lanes, n_evals)."""


def lane_width(n_noises: int, n_lanes: int, max_lanes: int) -> int:
    """Return the lanes per call: whole seeds (all noises of a seed in one call) where they fit.

    :param n_noises: noises per seed
    :param n_lanes: all lanes to train
    :param max_lanes: the most lanes per call
    """
    if max_lanes < 1:
        raise ValueError(f"max_lanes must be at least 1, got {max_lanes}")
    width = min(max_lanes, n_lanes)
    if n_noises <= width:
        width -= width % n_noises
    return width


def lanes_program(lane: Callable[..., Any], devices: Sequence[jax.Device]) -> Any:
    """Return the jitted program of many lanes: `lane` vmapped, its lanes split over `devices`.

    Each device trains its shard of the lanes on its own (`jax.shard_map`, no collective
    between the devices): its host envs' steps can run while the other devices compute,
    and a slow host step on one device never holds up another.

    :param lane: one lane's function of per-lane arrays
    :param devices: the devices; the lanes' axis must be a multiple of their number
    """
    shards = PartitionSpec(DEVICES_AXIS)
    return jax.jit(
        jax.shard_map(
            jax.vmap(lane, axis_name=LANES_AXIS),
            mesh=Mesh(np.array(devices), (DEVICES_AXIS,)),
            in_specs=shards,
            out_specs=shards,
            check_vma=False,  # every value is per-device: nothing is replicated to check
        )
    )


def check_seeds(seeds: object) -> tuple[int, ...]:
    """Return `seeds` as a tuple of ints if it is a non-empty sequence of integers >= 0.

    :param seeds: the candidate seeds of `train_many`
    :return: the seeds
    :raises ValueError: naming the bad value, in the numpy core's wording for one seed
    """
    if isinstance(seeds, str) or not isinstance(seeds, Sequence) or len(seeds) == 0:
        raise ValueError(f"seeds must be a non-empty sequence of integers >= 0, got {seeds!r}")
    return tuple(check_int_at_least(seed, "seed", 0) for seed in seeds)


def train_many(
    env_id: str,
    noises: Sequence[str],
    seeds: Sequence[int],
    timesteps: int,
    eval_every: int = 10_000,
    max_lanes: int = MAX_LANES,
    on_part: LanePart | None = None,
    on_compiled: Callable[[float], None] | None = None,
    **kwargs: Any,
) -> ManyRuns:
    """Train one agent per (noise, seed): the lanes vmapped in one jitted program.

    Lanes run seed by seed (every noise of a seed side by side), at most `max_lanes` per call
    of the compiled program; `on_part` sees each call's lanes as soon as it ends, so a caller
    can keep what is done if a later call is interrupted. Each call's lanes are split over
    the local devices (`jax.local_devices()`): several GPUs, or on CPU one device per core
    when XLA_FLAGS holds `--xla_force_host_platform_device_count=<cores>` before jax starts
    (XLA's CPU runtime otherwise runs one device, about 1.3 of 2 cores here); a call is padded
    to a multiple of the devices. Each device trains its shard of lanes on its own
    (`jax.shard_map`), with host envs of its own stepped from its thread.

    :param env_id: an id of `perlin_rl.jax.envs.JAX_ENV_IDS`
    :param noises: noise kinds (see `perlin_rl.jax.JAX_NOISE_KINDS`), or only gsde ones:
        gSDE trains in a program of its own, so gsde beside other kinds is refused
    :param seeds: integer seeds; lane (noise, seed) uses PRNGKey(seed), so a seed gives the
        same numbers whichever other lanes run beside it (up to float reassociation)
    :param timesteps: training steps per agent
    :param eval_every: steps between evaluations
    :param max_lanes: lanes per call of the compiled program; more lanes run as several calls
        of the same program (the last one padded)
    :param on_part: called after each call with its lanes and their evaluations
    :param on_compiled: called with the seconds of tracing and compiling, once they end
    :param kwargs: further arguments of `build_algorithm`
    :return: the evaluations of every lane, and the compile and run times
    """
    check_seeds(seeds)
    check_int_at_least(timesteps, "timesteps", 1)
    algo, settings = build_algorithm(env_id, noises, timesteps, eval_every, **kwargs)
    lanes = [(n, s) for s in range(len(seeds)) for n in range(len(noises))]
    seed_keys = np.stack([np.asarray(jax.random.key_data(jax.random.key(int(s)))) for s in seeds])
    keys = seed_keys[[s for _, s in lanes]]
    index = np.array([n for n, _ in lanes], dtype=np.int32)
    width = lane_width(len(noises), len(lanes), max_lanes)
    calls = math.ceil(len(lanes) / width)
    devices = jax.local_devices()
    call_width = len(devices) * math.ceil(width / len(devices))

    def padded(x: np.ndarray) -> np.ndarray:
        return np.concatenate([x, np.repeat(x[-1:], call_width - len(x), axis=0)])

    def lane(key_data: jax.Array, noise_index: jax.Array) -> Evaluation:
        return algo.train_lane(jax.random.wrap_key_data(key_data), noise_index)[1]

    start = time.perf_counter()
    program = lanes_program(lane, devices)
    compiled = program.lower(padded(keys[:width]), padded(index[:width])).compile()
    compiled_at, cpu = time.perf_counter(), time.process_time()
    if on_compiled is not None:
        on_compiled(compiled_at - start)
    host_envs = [env for env in (algo.env, algo.eval_env) if isinstance(env, HostEnv)]
    built_before = sum(env.build_seconds for env in host_envs)
    parts = []
    for c in range(calls):
        part = slice(c * width, (c + 1) * width)
        for env in host_envs:
            env.fresh()  # each call's envs seeded from its own lanes' keys
        out = jax.block_until_ready(compiled(padded(keys[part]), padded(index[part])))
        done = lanes[part]
        parts.append(Evaluation(*(np.asarray(x)[: len(done)] for x in out)))
        if on_part is not None:
            on_part(done, parts[-1])
    finished, cpu = time.perf_counter(), time.process_time() - cpu
    for env in host_envs:
        env.fresh()  # the last call's pools end with the program, not with the process
    by_lane = Evaluation(*(np.concatenate(field) for field in zip(*parts, strict=True)))
    order = np.argsort([n * len(seeds) + s for n, s in lanes])
    shape = (len(noises), len(seeds))
    evaluations = Evaluation(*(x[order].reshape(*shape, -1) for x in by_lane))
    n_evals = math.ceil(algo.total_timesteps / algo.eval_freq)
    return ManyRuns(
        tuple(noises),
        tuple(int(s) for s in seeds),
        evaluations,
        compiled_at - start,
        finished - compiled_at,
        cpu,
        n_evals * settings["eval_freq"],
        sum(env.build_seconds for env in host_envs) - built_before,
        settings,
    )
