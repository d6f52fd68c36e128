"""SB3's diagonal and squashed Gaussian distributions with eps taken from a noise process.

Only the standard-normal draw of ``sample()`` changes; log_prob, entropy and KL stay the Gaussian's.
"""

from __future__ import annotations

import torch as th
from stable_baselines3.common.distributions import (
    DiagGaussianDistribution,
    SquashedDiagGaussianDistribution,
)
from torch import nn

from perlin_rl.policy_std import SOFTPLUS_BETA, SOFTPLUS_EPSILON, SOFTPLUS_THRESHOLD
from perlin_rl.sb3.streams import NoiseStreams


class SoftplusStd(nn.Module):
    """A per-state std, ``softplus(Linear(latent) + initial_std) + epsilon``, returned as its log.

    The published code's default std (``StdNet`` with ``CONT_DIAG``): the constant initial std
    is added before a sharp softplus (beta 10, the identity above 0.2), so the std starts near
    ``initial_std`` and stays positive. The log is what SB3's Gaussians take, so their
    log_prob, entropy and KL are used unchanged.

    :param latent_dim: size of the policy's latent
    :param action_dim: dimension of the action space
    :param initial_std: the constant added before the softplus (the paper's "initial std")
    :param epsilon: floor of the std, which keeps its log finite
    """

    def __init__(
        self,
        latent_dim: int,
        action_dim: int,
        initial_std: float,
        epsilon: float = SOFTPLUS_EPSILON,
    ) -> None:
        super().__init__()
        self.linear = nn.Linear(latent_dim, action_dim)
        self.initial_std = float(initial_std)
        self.epsilon = float(epsilon)
        self.softplus = nn.Softplus(beta=SOFTPLUS_BETA, threshold=SOFTPLUS_THRESHOLD)

    def forward(self, latent: th.Tensor) -> th.Tensor:
        """Return the log std of every row of ``latent``.

        :param latent: the policy's latent, shape (batch, latent_dim)
        :return: log std, shape (batch, action_dim)
        """
        return th.log(self.softplus(self.linear(latent) + self.initial_std) + self.epsilon)

    def extra_repr(self) -> str:
        """Return the constants of the head for ``repr``."""
        return f"initial_std={self.initial_std}, epsilon={self.epsilon}"


def _perturbed_mean(distribution: th.distributions.Normal, streams: NoiseStreams) -> th.Tensor:
    """Return mean + std * eps with eps from ``streams``, one row per observation.

    eps is a constant tensor, so gradients still flow into the mean and the std
    (the reparameterisation of ``rsample``).
    """
    mean = distribution.mean
    # from_numpy shares the draw's memory (about 1 us against 7 for as_tensor with a dtype);
    # the sum below is a new tensor, so nothing keeps pointing into the noise's buffer.
    eps = th.from_numpy(streams.draw(mean.shape[0]))
    if eps.dtype != mean.dtype or eps.device != mean.device:
        eps = eps.to(device=mean.device, dtype=mean.dtype)
    return mean + distribution.stddev * eps


class NoisyDiagGaussianDistribution(DiagGaussianDistribution):
    """Diagonal Gaussian whose samples are ``mean + std * eps`` with eps from a noise process.

    Used by PPO, A2C and TRPO. Because the process is marginally N(0, 1), the samples follow the
    Gaussian the algorithm assumes, so its log_prob, entropy, KL and the PPO ratio are unchanged.

    :param action_dim: dimension of the action space
    :param streams: the noise processes of the policy
    """

    def __init__(self, action_dim: int, streams: NoiseStreams) -> None:
        super().__init__(action_dim)
        self.streams = streams

    def sample(self) -> th.Tensor:
        """Return one action per observation, the noise taken from the policy's streams."""
        return _perturbed_mean(self.distribution, self.streams)


class NoisySquashedDiagGaussianDistribution(SquashedDiagGaussianDistribution):
    """SAC's tanh-squashed Gaussian whose exploration draw takes eps from a noise process.

    ``sample()`` (action selection, used by ``predict``) returns ``tanh(mean + std * eps)`` and
    keeps the pre-tanh value in ``gaussian_actions`` for ``log_prob``. ``log_prob_from_params``
    (SAC's actor loss and target on a replay batch, whose states are not a time series) keeps a
    fresh white draw, exactly as in SB3.

    :param action_dim: dimension of the action space
    :param streams: the noise processes of the policy
    :param epsilon: small value that keeps the log of the tanh correction finite
    """

    def __init__(self, action_dim: int, streams: NoiseStreams, epsilon: float = 1e-6) -> None:
        super().__init__(action_dim, epsilon=epsilon)
        self.streams = streams

    def sample(self) -> th.Tensor:
        """Return one squashed action per observation, the noise taken from the streams."""
        self.gaussian_actions = _perturbed_mean(self.distribution, self.streams)
        return th.tanh(self.gaussian_actions)

    def log_prob_from_params(
        self, mean_actions: th.Tensor, log_std: th.Tensor
    ) -> tuple[th.Tensor, th.Tensor]:
        """Return white reparameterised actions and their log probability, as SAC's loss needs.

        :param mean_actions: mean of the Gaussian before tanh
        :param log_std: log of its standard deviation
        :return: squashed actions and their log likelihood
        """
        self.proba_distribution(mean_actions, log_std)
        self.gaussian_actions = self.distribution.rsample()
        actions = th.tanh(self.gaussian_actions)
        return actions, self.log_prob(actions, self.gaussian_actions)
