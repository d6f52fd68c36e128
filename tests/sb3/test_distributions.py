import pytest
import torch as th
from stable_baselines3.common.distributions import (
    DiagGaussianDistribution,
    SquashedDiagGaussianDistribution,
    kl_divergence,
)

from perlin_rl.noise import make_noise
from perlin_rl.policy_std import check_std
from perlin_rl.sb3.distributions import (
    NoisyDiagGaussianDistribution,
    NoisySquashedDiagGaussianDistribution,
    SoftplusStd,
)
from perlin_rl.sb3.streams import NoiseStreams

N_ENVS, DIM = 4, 3


def _streams() -> NoiseStreams:
    streams = NoiseStreams("perlin", {"k_speed": 0.3}, DIM, seed=1)
    streams.bind(N_ENVS)
    streams.collecting = True
    return streams


def _reference():
    return make_noise("perlin", (N_ENVS, DIM), seed=1, k_speed=0.3)


def _params() -> tuple[th.Tensor, th.Tensor]:
    generator = th.Generator().manual_seed(0)
    return th.randn(N_ENVS, DIM, generator=generator), th.tensor([0.0, -1.0, 0.5])


def test_sample_is_mean_plus_std_times_the_noise_eps():
    dist, reference = NoisyDiagGaussianDistribution(DIM, _streams()), _reference()
    mean, log_std = _params()
    for _ in range(4):
        dist.proba_distribution(mean, log_std)
        eps = th.as_tensor(reference.sample())
        th.testing.assert_close(dist.sample(), mean + log_std.exp() * eps)


def test_log_prob_entropy_and_kl_are_the_gaussians():
    noisy, plain = NoisyDiagGaussianDistribution(DIM, _streams()), DiagGaussianDistribution(DIM)
    mean, log_std = _params()
    noisy.proba_distribution(mean, log_std)
    plain.proba_distribution(mean, log_std)
    actions = noisy.sample()
    th.testing.assert_close(noisy.log_prob(actions), plain.log_prob(actions))
    expected = th.distributions.Normal(mean, log_std.exp()).log_prob(actions).sum(dim=1)
    th.testing.assert_close(noisy.log_prob(actions), expected)
    th.testing.assert_close(noisy.entropy(), plain.entropy())
    other_noisy = NoisyDiagGaussianDistribution(DIM, _streams()).proba_distribution(
        mean + 1.0, log_std
    )
    other_plain = DiagGaussianDistribution(DIM).proba_distribution(mean + 1.0, log_std)
    th.testing.assert_close(kl_divergence(noisy, other_noisy), kl_divergence(plain, other_plain))


def test_gradient_flows_into_mean_and_std():
    dist, reference = NoisyDiagGaussianDistribution(DIM, _streams()), _reference()
    mean = th.zeros(N_ENVS, DIM, requires_grad=True)
    log_std = th.zeros(DIM, requires_grad=True)
    dist.proba_distribution(mean, log_std)
    dist.sample().sum().backward()
    eps = th.as_tensor(reference.sample())
    th.testing.assert_close(mean.grad, th.ones(N_ENVS, DIM))
    th.testing.assert_close(log_std.grad, eps.sum(dim=0))  # d(exp(s) * eps)/ds at s = 0


def test_deterministic_returns_the_mean_and_consumes_no_noise():
    dist, reference = NoisyDiagGaussianDistribution(DIM, _streams()), _reference()
    mean, log_std = _params()
    dist.proba_distribution(mean, log_std)
    for _ in range(3):
        th.testing.assert_close(dist.get_actions(deterministic=True), mean)
    eps = th.as_tensor(reference.sample())
    th.testing.assert_close(dist.sample(), mean + log_std.exp() * eps)


def test_squashed_sample_is_tanh_of_the_perturbed_mean_with_sb3_log_prob():
    dist, reference = NoisySquashedDiagGaussianDistribution(DIM, _streams()), _reference()
    plain = SquashedDiagGaussianDistribution(DIM)
    mean, log_std = _params()
    dist.proba_distribution(mean, log_std)
    plain.proba_distribution(mean, log_std)
    actions = dist.sample()
    gaussian = mean + log_std.exp() * th.as_tensor(reference.sample())
    th.testing.assert_close(dist.gaussian_actions, gaussian)
    th.testing.assert_close(actions, th.tanh(gaussian))
    th.testing.assert_close(
        dist.log_prob(actions, dist.gaussian_actions), plain.log_prob(actions, gaussian)
    )


def test_squashed_loss_draws_are_sb3_white_and_leave_the_streams_alone():
    dist, reference = NoisySquashedDiagGaussianDistribution(DIM, _streams()), _reference()
    plain = SquashedDiagGaussianDistribution(DIM)
    mean, log_std = _params()
    mean.requires_grad_(True)
    th.manual_seed(3)
    actions, log_prob = dist.log_prob_from_params(mean, log_std)
    th.manual_seed(3)
    expected_actions, expected_log_prob = plain.log_prob_from_params(mean, log_std)
    th.testing.assert_close(actions, expected_actions)
    th.testing.assert_close(log_prob, expected_log_prob)
    log_prob.sum().backward()
    assert mean.grad is not None and th.all(th.isfinite(mean.grad))
    dist.proba_distribution(mean.detach(), log_std)
    gaussian = mean.detach() + log_std.exp() * th.as_tensor(reference.sample())
    th.testing.assert_close(dist.sample(), th.tanh(gaussian))


def test_softplus_std_is_the_published_std_net():
    head = SoftplusStd(5, DIM, initial_std=1.0)
    latent = th.randn(7, 5, generator=th.Generator().manual_seed(1))
    pre = head.linear(latent) + 1.0
    # nn.Softplus(beta=10, threshold=2): log(1 + exp(10 x)) / 10, the identity above x = 0.2.
    expected = th.where(pre > 0.2, pre, th.log1p(th.exp(10 * pre)) / 10) + 1e-6
    th.testing.assert_close(head(latent).exp(), expected)
    with th.no_grad():
        head.linear.weight.zero_()
        head.linear.bias.fill_(-50.0)
    th.testing.assert_close(head(latent).exp(), th.full((7, DIM), 1e-6))  # the floor


def test_per_state_std_keeps_the_gaussian_log_prob_entropy_and_gradients():
    head = SoftplusStd(5, DIM, initial_std=0.5)
    latent = th.randn(N_ENVS, 5, generator=th.Generator().manual_seed(2))
    mean, _ = _params()
    dist, reference = NoisyDiagGaussianDistribution(DIM, _streams()), _reference()
    dist.proba_distribution(mean, head(latent))
    std = dist.distribution.stddev
    assert std.shape == (N_ENVS, DIM) and not th.allclose(std[0], std[1])
    actions = dist.sample()
    th.testing.assert_close(actions, mean + std * th.as_tensor(reference.sample()))
    normal = th.distributions.Normal(mean, std)
    th.testing.assert_close(dist.log_prob(actions.detach()), normal.log_prob(actions).sum(dim=1))
    th.testing.assert_close(dist.entropy(), normal.entropy().sum(dim=1))
    dist.log_prob(actions.detach()).sum().backward()
    assert head.linear.weight.grad is not None and head.linear.weight.grad.abs().sum() > 0


def test_unknown_std_names_the_choices():
    with pytest.raises(ValueError, match="unknown std 'state'; choose one of: sb3, softplus"):
        check_std("state")
