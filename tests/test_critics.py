"""The critic-information measure: its returns and its score."""

import torch

from mingle.judging.critics import discounted_returns, explained_variance


def test_discounted_returns_satisfy_the_bellman_recursion():
    torch.manual_seed(0)
    reward = torch.randn(3, 7, 2, 1)
    g = discounted_returns(reward, 0.9)
    assert torch.allclose(g[:, :-1], reward[:, :-1] + 0.9 * g[:, 1:], atol=1e-6)
    assert torch.equal(g[:, -1], reward[:, -1])  # nothing after the batch's last step
    by_hand = sum(0.9**k * reward[:, k] for k in range(7))
    assert torch.allclose(g[:, 0], by_hand, atol=1e-5)


def test_explained_variance_is_one_for_a_perfect_fit_and_zero_for_the_mean():
    target = torch.tensor([1.0, 2.0, 4.0, 7.0])
    assert explained_variance(target, target) == 1.0
    assert abs(explained_variance(target, torch.full_like(target, target.mean().item()))) < 1e-6
    half = target.mean() + 0.5 * (target - target.mean())
    assert abs(explained_variance(target, half) - 0.75) < 1e-6  # residual is half the deviation
