"""``make_model`` for sbx: one call that builds an sbx algorithm exploring with any perlin-rl noise.

Chooses the noisy policy (PPO, SAC) or the action-noise adapter (TD3, DDPG) for the algorithm.
"""

from __future__ import annotations

from typing import Any

from sbx import DDPG, PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm, maybe_make_env
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.type_aliases import GymEnv
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

from perlin_rl.noise import GSDE, NOISE_KINDS, NoiseProcess, check_exploration, make_noise
from perlin_rl.noise.action_noise import DEFAULT_SIGMA
from perlin_rl.noise.choices import check_choice
from perlin_rl.sbx.action_noise import ProcessActionNoise
from perlin_rl.sbx.policies import NoisyPPOPolicy, NoisySACPolicy, check_box_action_space
from perlin_rl.sbx.vec_env import attach_noise_resets

ALGOS: dict[str, type[BaseAlgorithm]] = {"PPO": PPO, "SAC": SAC, "TD3": TD3, "DDPG": DDPG}
ACTION_NOISE = ("TD3", "DDPG")


def make_model(
    algo: str,
    env: GymEnv | str,
    noise: str | NoiseProcess = "perlin",
    noise_kwargs: dict[str, Any] | None = None,
    seed: int | None = None,
    **algo_kwargs: Any,
) -> BaseAlgorithm:
    """Build an sbx algorithm whose exploration is ``noise``.

    PPO gets ``NoisyPPOPolicy``, SAC ``NoisySACPolicy``: the Gaussian policy stays, only its
    standard-normal draw comes from the noise (handed into sbx's jitted sampling as eps).
    TD3 and DDPG get a ``ProcessActionNoise`` of std ``sigma`` (``noise_kwargs["sigma"]``,
    default 0.1). In every case each env's noise restarts at its episode end and the noise
    seed is ``seed``. sbx has no gSDE, so ``"gsde"`` is refused. The model is a plain
    instance of the sbx class; after ``load(path, env=env)`` call ``attach_noise_resets``.

    :param algo: one of PPO, SAC, TD3, DDPG
    :param env: an env id, a gymnasium env or an SB3 VecEnv (one noise stream per env)
    :param noise: a kind of ``perlin_rl.noise.NOISE_KINDS`` or a process of shape
        ``(n_envs, action_dim)``
    :param noise_kwargs: keyword arguments of the kind (e.g. ``{"k_speed": 0.33}``)
    :param seed: seed of the algorithm and of the noise
    :param algo_kwargs: any other keyword argument of the algorithm (n_steps, policy_kwargs, ...)
    :return: the model, ready for ``learn``
    """
    check_choice("algo", algo, ALGOS)
    for owned in ("policy", "use_sde", "action_noise"):
        if owned in algo_kwargs:
            raise ValueError(
                f"make_model sets {owned!r} from noise={noise!r}; do not pass it (build the "
                "algorithm directly to choose it yourself)"
            )
    kwargs = dict(noise_kwargs or {})
    if isinstance(noise, str):
        if noise == GSDE:
            raise ValueError(
                f"gsde is not available in sbx; choose one of: {', '.join(NOISE_KINDS)}"
            )
        # TD3/DDPG's `sigma` is the adapter's, not the noise kind's.
        own = {k: v for k, v in kwargs.items() if not (algo in ACTION_NOISE and k == "sigma")}
        check_exploration(noise, own, noise_only=True)
    env = maybe_make_env(env, verbose=0)
    if not isinstance(env, VecEnv):
        env = DummyVecEnv([lambda: env])
    check_box_action_space(env.action_space)
    cls = ALGOS[algo]
    if algo in ACTION_NOISE:
        sigma = kwargs.pop("sigma", DEFAULT_SIGMA)
        process = _action_noise_process(noise, kwargs, env, seed)
        action_noise = ProcessActionNoise(process, sigma)
        return cls("MlpPolicy", env, action_noise=action_noise, seed=seed, **algo_kwargs)
    policy = NoisyPPOPolicy if algo == "PPO" else NoisySACPolicy
    policy_kwargs = {
        **(algo_kwargs.pop("policy_kwargs", None) or {}),
        "noise": noise,
        "noise_kwargs": kwargs or None,
        "noise_seed": seed,
    }
    model = cls(policy, env, seed=seed, policy_kwargs=policy_kwargs, **algo_kwargs)
    attach_noise_resets(model)
    return model


def _action_noise_process(
    noise: str | NoiseProcess, kwargs: dict[str, Any], env: VecEnv, seed: int | None
) -> NoiseProcess:
    if isinstance(noise, NoiseProcess):
        if kwargs:
            raise ValueError(
                f"noise_kwargs {sorted(kwargs)} cannot be used with a NoiseProcess instance "
                "(only 'sigma' can); its parameters are fixed"
            )
        return noise
    return make_noise(noise, (env.num_envs, get_action_dim(env.action_space)), seed=seed, **kwargs)
