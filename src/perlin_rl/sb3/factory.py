"""``make_model``: one call that builds an SB3 algorithm exploring with any perlin-rl noise or gSDE.

Chooses the noisy policy, the action-noise adapter or SB3's gSDE for the algorithm named.
"""

from __future__ import annotations

from typing import Any

from sb3_contrib import TRPO
from stable_baselines3 import A2C, DDPG, PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm, maybe_make_env
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.type_aliases import GymEnv
from stable_baselines3.common.vec_env import VecEnv

from perlin_rl.noise import GSDE, NoiseProcess, check_exploration, make_noise
from perlin_rl.noise.action_noise import DEFAULT_SIGMA
from perlin_rl.noise.choices import check_choice
from perlin_rl.noise.registry import DEFAULT_SDE_SAMPLE_FREQ
from perlin_rl.sb3.action_noise import ProcessActionNoise
from perlin_rl.sb3.policies import NoisyActorCriticPolicy, NoisySACPolicy, check_box_action_space
from perlin_rl.sb3.vec_env import attach_noise_resets

ALGOS: dict[str, type[BaseAlgorithm]] = {
    "PPO": PPO,
    "A2C": A2C,
    "TRPO": TRPO,
    "SAC": SAC,
    "TD3": TD3,
    "DDPG": DDPG,
}
ON_POLICY = ("PPO", "A2C", "TRPO")
ACTION_NOISE = ("TD3", "DDPG")


def make_model(
    algo: str,
    env: GymEnv | str,
    noise: str | NoiseProcess = "perlin",
    noise_kwargs: dict[str, Any] | None = None,
    seed: int | None = None,
    **algo_kwargs: Any,
) -> BaseAlgorithm:
    """Build an SB3 / sb3-contrib algorithm whose exploration is ``noise``.

    PPO, A2C and TRPO get ``NoisyActorCriticPolicy``, SAC gets ``NoisySACPolicy``: the Gaussian
    policy stays, only its standard-normal draw comes from the noise. TD3 and DDPG get a
    ``ProcessActionNoise`` of std ``sigma`` (``noise_kwargs["sigma"]``, default 0.1). ``"gsde"``
    builds SB3's own gSDE (``use_sde=True``; ``noise_kwargs`` may hold ``sde_sample_freq``, the
    steps between two resamplings of the exploration matrix, -1 = once per rollout). In every
    case each env's noise restarts at its episode end; pass
    ``callback=ExplorationLogCallback()`` to ``learn`` to log ``rollout/action_msj`` and
    ``rollout/policy_std``. The model is a plain instance of the SB3 class.

    :param algo: one of PPO, A2C, TRPO, SAC, TD3, DDPG
    :param env: an env id, a gymnasium env or an SB3 VecEnv (one noise stream per env)
    :param noise: a kind of ``perlin_rl.noise.NOISE_KINDS``, ``"gsde"``, or a process of shape
        ``(n_envs, action_dim)``
    :param noise_kwargs: keyword arguments of the kind (e.g. ``{"k_speed": 0.33}``)
    :param seed: seed of the algorithm; the noise seed follows it
    :param algo_kwargs: any other keyword argument of the algorithm (n_steps, policy_kwargs, ...)
    :return: the model, ready for ``learn``
    """
    check_choice("algo", algo, ALGOS)
    for owned in ("policy", "use_sde", "sde_sample_freq", "action_noise"):
        if owned in algo_kwargs:
            raise ValueError(
                f"make_model sets {owned!r} from noise={noise!r}; do not pass it "
                "(sde_sample_freq goes in noise_kwargs of gsde; build the algorithm directly "
                "to choose the others yourself)"
            )
    env = maybe_make_env(env, verbose=0)
    check_box_action_space(env.action_space)
    kwargs = dict(noise_kwargs or {})
    cls = ALGOS[algo]
    if isinstance(noise, str):
        # TD3/DDPG's `sigma` is the adapter's, not the noise kind's.
        own = {k: v for k, v in kwargs.items() if not (algo in ACTION_NOISE and k == "sigma")}
        check_exploration(noise, own)
    if isinstance(noise, str) and noise == GSDE:
        return _make_gsde(algo, cls, env, kwargs, seed, algo_kwargs)
    if algo in ACTION_NOISE:
        sigma = kwargs.pop("sigma", DEFAULT_SIGMA)
        action_noise = ProcessActionNoise(_action_noise_process(noise, kwargs, env, seed), sigma)
        return cls("MlpPolicy", env, action_noise=action_noise, seed=seed, **algo_kwargs)
    policy = NoisyActorCriticPolicy if algo in ON_POLICY else NoisySACPolicy
    policy_kwargs = {
        **(algo_kwargs.pop("policy_kwargs", None) or {}),
        "noise": noise,
        "noise_kwargs": kwargs or None,
    }
    model = cls(policy, env, seed=seed, policy_kwargs=policy_kwargs, **algo_kwargs)
    attach_noise_resets(model)
    return model


def _make_gsde(
    algo: str,
    cls: type[BaseAlgorithm],
    env: GymEnv,
    kwargs: dict[str, Any],
    seed: int | None,
    algo_kwargs: dict[str, Any],
) -> BaseAlgorithm:
    if algo in ACTION_NOISE:
        raise ValueError(
            f"gsde is not available for {algo} in Stable-Baselines3; choose one of: "
            f"{', '.join(a for a in ALGOS if a not in ACTION_NOISE)}, or another noise"
        )
    return cls(
        "MlpPolicy",
        env,
        use_sde=True,
        sde_sample_freq=kwargs.get("sde_sample_freq", DEFAULT_SDE_SAMPLE_FREQ),
        seed=seed,
        **algo_kwargs,
    )


def _action_noise_process(
    noise: str | NoiseProcess, kwargs: dict[str, Any], env: GymEnv, seed: int | None
) -> NoiseProcess:
    if isinstance(noise, NoiseProcess):
        if kwargs:
            raise ValueError(
                f"noise_kwargs {sorted(kwargs)} cannot be used with a NoiseProcess instance "
                "(only 'sigma' can); its parameters are fixed"
            )
        return noise
    n_envs = env.num_envs if isinstance(env, VecEnv) else 1
    action_dim = get_action_dim(env.action_space)
    return make_noise(noise, (n_envs, action_dim), seed=seed, **kwargs)
