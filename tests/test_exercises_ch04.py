"""Chapter 4: references pass, typical mistakes fail, and the references agree with TorchRL."""

import pytest
import torch
from tensordict import TensorDict
from tensordict.nn import InteractionType, NormalParamExtractor, TensorDictModule
from torch import nn
from torchrl._utils import _standardize
from torchrl.modules import MultiAgentMLP, ProbabilisticActor, TanhNormal
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value.functional import generalized_advantage_estimate

import mingle.exercises as ex

NAMES = (
    "clipped_surrogate",
    "expand_flags",
    "critic_in_keys",
    "gae_with_truncation",
    "normalise_advantage",
    "gradient_steps",
)


def test_references_pass():
    for name in NAMES:
        assert ex.assess(name, ex.solution(name)).passed


def unclipped(log_prob, old_log_prob, advantage, epsilon):  # plain policy gradient with importance weights
    return -((log_prob - old_log_prob).exp() * advantage).mean()


def clipped_without_min(log_prob, old_log_prob, advantage, epsilon):  # loses the pessimistic bound
    return -((log_prob - old_log_prob).exp().clamp(1 - epsilon, 1 + epsilon) * advantage).mean()


def surrogate_not_negated(log_prob, old_log_prob, advantage, epsilon):
    r = (log_prob - old_log_prob).exp()
    return torch.minimum(r * advantage, r.clamp(1 - epsilon, 1 + epsilon) * advantage).mean()


def flags_not_expanded(team_flags, n_agents):
    return team_flags


def flags_on_the_last_dim(team_flags, n_agents):  # [..., n_agents]: the robots' dim replaces the trailing 1
    return team_flags.expand(*team_flags.shape[:-1], n_agents)


def ippo_reading_the_state(algo):
    return [("agents", "observation"), "state"]


def mappo_without_own_observation(algo):
    return ["state"] if algo == "mappo" else [("agents", "observation")]


def bootstrap_at_termination(reward, value, next_value, terminated, truncated, gamma, lmbda):
    done = (terminated | truncated).float()
    delta = reward + gamma * next_value - value  # V(s') even after a terminal
    adv, running = torch.zeros_like(reward), torch.zeros(())
    for t in reversed(range(len(reward))):
        running = delta[t] + gamma * lmbda * (1 - done[t]) * running
        adv[t] = running
    return adv


def truncation_as_terminal(reward, value, next_value, terminated, truncated, gamma, lmbda):
    done = (terminated | truncated).float()
    delta = reward + gamma * (1 - done) * next_value - value  # the old convention: no bootstrap at the horizon
    adv, running = torch.zeros_like(reward), torch.zeros(())
    for t in reversed(range(len(reward))):
        running = delta[t] + gamma * lmbda * (1 - done[t]) * running
        adv[t] = running
    return adv


def recursion_through_truncation(reward, value, next_value, terminated, truncated, gamma, lmbda):
    delta = reward + gamma * (1 - terminated.float()) * next_value - value
    adv, running = torch.zeros_like(reward), torch.zeros(())
    for t in reversed(range(len(reward))):
        running = delta[t] + gamma * lmbda * (1 - terminated[t].float()) * running  # leaks across a reset
        adv[t] = running
    return adv


def normalised_across_robots(adv):
    return (adv - adv.mean()) / adv.std()


def normalised_over_robots(adv):  # each step over its robots: the wrong dimension
    return (adv - adv.mean(-2, keepdim=True)) / adv.std(-2, keepdim=True).clamp_min(1e-6)


def normalised_biased(adv):
    dims = tuple(d for d in range(adv.ndim) if d != adv.ndim - 2)
    return (adv - adv.mean(dims, keepdim=True)) / adv.std(dims, keepdim=True, correction=0)


def steps_without_epochs(frames_per_batch, minibatch_size, epochs):
    return frames_per_batch // minibatch_size


def steps_rounded_up(frames_per_batch, minibatch_size, epochs):
    return epochs * -(-frames_per_batch // minibatch_size)


@pytest.mark.parametrize(
    ("name", "wrong", "case"),
    [
        ("clipped_surrogate", unclipped, "case 1"),
        ("clipped_surrogate", clipped_without_min, "case 3"),
        ("clipped_surrogate", surrogate_not_negated, "case 1"),
        ("expand_flags", flags_not_expanded, "case 1"),
        ("expand_flags", flags_on_the_last_dim, "case 1"),
        ("critic_in_keys", ippo_reading_the_state, "case 1"),
        ("critic_in_keys", mappo_without_own_observation, "case 2"),
        ("gae_with_truncation", bootstrap_at_termination, "case 2"),
        ("gae_with_truncation", truncation_as_terminal, "case 1"),
        ("gae_with_truncation", recursion_through_truncation, "case 3"),
        ("normalise_advantage", normalised_across_robots, "case 1"),
        ("normalise_advantage", normalised_over_robots, "case 1"),
        ("normalise_advantage", normalised_biased, "case 1"),
        ("gradient_steps", steps_without_epochs, "case 1"),
        ("gradient_steps", steps_rounded_up, "case 3"),
    ],
)
def test_typical_mistakes_fail_with_the_case(name, wrong, case):
    result = ex.assess(name, wrong)
    assert result.status == "failed" and case in result.message


def _actor(n_agents: int, obs_dim: int) -> ProbabilisticActor:
    net = nn.Sequential(
        MultiAgentMLP(obs_dim, 4, n_agents, centralized=False, share_params=True, depth=1, num_cells=16),
        NormalParamExtractor(),
    )
    module = TensorDictModule(
        net, in_keys=[("agents", "observation")], out_keys=[("agents", "loc"), ("agents", "scale")]
    )
    return ProbabilisticActor(
        module,
        in_keys=[("agents", "loc"), ("agents", "scale")],
        out_keys=[("agents", "action")],
        distribution_class=TanhNormal,
        distribution_kwargs={"low": torch.tensor([-0.22, -2.84]), "high": torch.tensor([0.22, 2.84])},
        return_log_prob=True,
        log_prob_key=("agents", "action_log_prob"),
        default_interaction_type=InteractionType.RANDOM,
    )


def test_the_clipped_surrogate_is_clipppolosss_objective():
    torch.manual_seed(0)
    m, n, obs_dim = 256, 3, 5
    actor = _actor(n, obs_dim)
    td = TensorDict({("agents", "observation"): torch.randn(m, n, obs_dim)}, batch_size=[m])
    with torch.no_grad():
        actor(td)  # the behaviour policy's actions and log-probabilities
        for p in actor.parameters():  # the policy after a few updates
            p.add_(0.3 * torch.randn_like(p))
    td["advantage"] = torch.randn(m, n, 1)
    loss = ClipPPOLoss(actor, None, clip_epsilon=0.2, entropy_bonus=False, critic_coeff=None)
    loss.set_keys(action=("agents", "action"), sample_log_prob=("agents", "action_log_prob"))
    theirs = loss(td)["loss_objective"]
    with torch.no_grad():
        new_log_prob = actor.get_dist(td).log_prob(td["agents", "action"])
    ratio = (new_log_prob - td["agents", "action_log_prob"]).exp()
    assert ((ratio - 1).abs() > 0.2).float().mean() > 0.1, "the batch must exercise the clip"
    ours = ex.solution("clipped_surrogate")(
        new_log_prob.unsqueeze(-1), td["agents", "action_log_prob"].unsqueeze(-1), td["advantage"], 0.2
    )
    assert torch.allclose(ours, theirs, atol=1e-5)


def test_normalise_advantage_is_torchrls_per_robot_standardisation():
    adv = torch.randn(50, 3, 1) * torch.tensor([1.0, 5.0, 0.1]).view(3, 1) + 2.0
    assert torch.allclose(ex.solution("normalise_advantage")(adv), _standardize(adv, (-2,)), atol=1e-6)


def test_gae_with_truncation_is_torchrls_gae():
    torch.manual_seed(1)
    t = 30
    reward, value, next_value = torch.randn(t), torch.randn(t), torch.randn(t)
    terminated, truncated = torch.zeros(t, dtype=torch.bool), torch.zeros(t, dtype=torch.bool)
    terminated[9], truncated[19], truncated[-1] = True, True, True
    done = terminated | truncated
    theirs, _ = generalized_advantage_estimate(
        0.99, 0.95, value[:, None], next_value[:, None], reward[:, None], done[:, None], terminated[:, None], time_dim=0
    )
    ours = ex.solution("gae_with_truncation")(reward, value, next_value, terminated, truncated, 0.99, 0.95)
    assert torch.allclose(ours, theirs.squeeze(-1), atol=1e-5)


def test_expand_flags_matches_the_kits_training_loop():
    from mingle.training.ppo import expand_team_flags

    flags = torch.rand(4, 7, 1) > 0.5
    batch = TensorDict({("next", "done"): flags}, batch_size=[4, 7])
    expand_team_flags(batch, torch.Size([4, 7, 3, 1]))
    assert torch.equal(ex.solution("expand_flags")(flags, 3), batch["next", "agents", "done"])


def test_critic_keys_in_the_other_order_fail_and_the_hint_says_order_matters():
    def state_first(algo):
        return ["state", ("agents", "observation")] if algo == "mappo" else [("agents", "observation")]

    result = ex.assess("critic_in_keys", state_first)
    assert result.status == "failed" and "in that order" in result.message
