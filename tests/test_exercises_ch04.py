"""Chapter 4: references pass, typical mistakes fail, and the references agree with TorchRL."""

import pytest
import torch
from tensordict import TensorDict
from tensordict.nn import InteractionType, NormalParamExtractor, TensorDictModule
from torch import nn
from torchrl._utils import _standardize
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer, SamplerWithoutReplacement
from torchrl.envs.utils import ExplorationType
from torchrl.modules import MultiAgentMLP, ProbabilisticActor, TanhNormal
from torchrl.objectives import ClipPPOLoss, ValueEstimators
from torchrl.objectives.value.functional import generalized_advantage_estimate

import mingle.exercises as ex

NAMES = (
    "clipped_surrogate",
    "expand_flags",
    "critic_in_keys",
    "gae_with_truncation",
    "normalise_advantage",
    "gradient_steps",
    "make_policy",
    "make_critic",
    "make_loss",
    "value_loss",
    "entropy_loss",
    "make_buffer",
    "make_collector",
    "learn",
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


# --- the built parts: a right answer written differently passes, a typical mistake fails ------------

ch04 = ex.ch04
OBS, LOC, SCALE = ("agents", "observation"), ("agents", "loc"), ("agents", "scale")
ACTION, LOG_PROB, VALUE = ("agents", "action"), ("agents", "action_log_prob"), ("agents", "state_value")


class Split(nn.Module):  # NormalParamExtractor written by hand: the scale through its biased softplus
    def forward(self, x):
        loc, raw = x.chunk(2, -1)
        return loc, NormalParamExtractor()(torch.cat([loc, raw], -1))[1]


def policy_written_differently(obs_norm, action_spec, depth, num_cells):
    """The same actor: positional MLP sizes, the parameter extractor re-assembled by hand, copies
    of the spec's bounds, the distribution's keys given as a mapping."""
    spec = action_spec["agents", "action"]
    n_agents, n_actions = spec.shape
    mlp = MultiAgentMLP(
        obs_norm.loc.numel(),
        n_actions * 2,
        n_agents,
        centralized=False,
        share_params=True,
        depth=depth,
        num_cells=num_cells,
        activation_class=nn.Tanh,
    )
    module = TensorDictModule(nn.Sequential(obs_norm, mlp, Split()), in_keys=[OBS], out_keys=[LOC, SCALE])
    low, high = spec.space.low.clone(), spec.space.high.clone()
    return ProbabilisticActor(
        module,
        in_keys={"loc": LOC, "scale": SCALE},
        out_keys=[ACTION],
        spec=action_spec,
        distribution_class=TanhNormal,
        distribution_kwargs={"low": low, "high": high},
        return_log_prob=True,
        log_prob_key=LOG_PROB,
        default_interaction_type=InteractionType.RANDOM,
    )


def _policy_with(**change):
    def build(obs_norm, action_spec, depth, num_cells):
        actor = ch04.make_policy(obs_norm, action_spec, depth, num_cells)
        spec = action_spec["agents", "action"]
        kwargs = dict(
            in_keys=[LOC, SCALE],
            out_keys=[ACTION],
            spec=action_spec,
            distribution_class=TanhNormal,
            distribution_kwargs={"low": spec.space.low, "high": spec.space.high},
            return_log_prob=True,
            log_prob_key=LOG_PROB,
            default_interaction_type=InteractionType.RANDOM,
        )
        kwargs.update(change)
        return ProbabilisticActor(actor.module[0], **kwargs)

    return build


def policy_without_log_prob(*args):
    return _policy_with(return_log_prob=False)(*args)


def policy_taking_the_mode(*args):  # the collector's first call would then draw nothing
    return _policy_with(default_interaction_type=InteractionType.DETERMINISTIC)(*args)


def policy_unbounded(*args):  # a TanhNormal in [-1, 1], not in the robot's bounds
    return _policy_with(distribution_kwargs={})(*args)


def policy_relu(obs_norm, action_spec, depth, num_cells):
    actor = ch04.make_policy(obs_norm, action_spec, depth, num_cells)
    for m in actor.modules():
        if isinstance(m, nn.Sequential):
            for i, layer in enumerate(m):
                if isinstance(layer, nn.Tanh):
                    m[i] = nn.ReLU()
    return actor


def policy_without_standardisation(obs_norm, action_spec, depth, num_cells):
    return ch04.make_policy(ch04.Standardise.identity(obs_norm.loc.numel()), action_spec, depth, num_cells)


def critic_written_differently(algo, obs_norm, state_norm, n_agents, depth, num_cells):
    """Keys spelt out, the state joined in a module of its own."""

    class Joined(nn.Module):
        def __init__(self, mlp):
            super().__init__()
            self.mlp = mlp

        def forward(self, obs, state):
            state = state_norm(state)[..., None, :].repeat_interleave(obs.shape[-2], -2)
            return self.mlp(torch.cat((obs_norm(obs), state), dim=-1))

    width = obs_norm.loc.numel() + (state_norm.loc.numel() if algo == "mappo" else 0)
    mlp = MultiAgentMLP(
        width,
        1,
        n_agents,
        centralized=False,
        share_params=True,
        depth=depth,
        num_cells=num_cells,
        activation_class=nn.Tanh,
    )
    if algo == "mappo":
        return TensorDictModule(Joined(mlp), in_keys=[OBS, "state"], out_keys=[VALUE])
    return TensorDictModule(nn.Sequential(obs_norm, mlp), in_keys=[OBS], out_keys=[VALUE])


def critic_ippo_reading_the_state(algo, obs_norm, state_norm, n_agents, depth, num_cells):
    return ch04.make_critic("mappo", obs_norm, state_norm, n_agents, depth, num_cells)


def critic_centralised_mlp(algo, obs_norm, state_norm, n_agents, depth, num_cells):  # every robot's input to each
    keys = ch04.critic_in_keys(algo)
    width = obs_norm.loc.numel() + (state_norm.loc.numel() if "state" in keys else 0)
    mlp = MultiAgentMLP(
        width,
        1,
        n_agents,
        centralized=True,
        share_params=True,
        depth=depth,
        num_cells=num_cells,
        activation_class=nn.Tanh,
    )
    net = ch04.StateCritic(mlp, obs_norm, state_norm) if "state" in keys else nn.Sequential(obs_norm, mlp)
    return TensorDictModule(net, in_keys=keys, out_keys=[VALUE])


def loss_written_differently(actor, critic, clip_epsilon, entropy_coeff, critic_coeff, gamma, lmbda):
    loss = ClipPPOLoss(
        actor_network=actor,
        critic_network=critic,
        clip_epsilon=clip_epsilon,
        entropy_coeff=entropy_coeff,
        critic_coeff=critic_coeff,
        loss_critic_type="l2",  # ClipPPOLoss's default is smooth_l1
        normalize_advantage=True,
        normalize_advantage_exclude_dims=[-2],  # a list where the reference has a tuple
    )
    keys = {
        "reward": "reward",
        "action": "action",
        "sample_log_prob": "action_log_prob",
        "value": "state_value",
        "done": "done",
        "terminated": "terminated",
    }
    loss.set_keys(**{k: ("agents", v) for k, v in keys.items()})
    loss.make_value_estimator(ValueEstimators.GAE, gamma=gamma, lmbda=lmbda)
    return loss


def _loss_with(**change):
    def build(actor, critic, clip_epsilon, entropy_coeff, critic_coeff, gamma, lmbda):
        kwargs = dict(
            clip_epsilon=clip_epsilon,
            entropy_coeff=entropy_coeff,
            critic_coeff=critic_coeff,
            loss_critic_type="l2",
            normalize_advantage=True,
            normalize_advantage_exclude_dims=(-2,),
        )
        kwargs.update(change)
        loss = ClipPPOLoss(actor, critic, **kwargs)
        loss.set_keys(
            reward=("agents", "reward"),
            action=ACTION,
            sample_log_prob=LOG_PROB,
            value=VALUE,
            done=("agents", "done"),
            terminated=("agents", "terminated"),
        )
        loss.make_value_estimator(ValueEstimators.GAE, gamma=gamma, lmbda=lmbda)
        return loss

    return build


def loss_pooling_the_robots(*args):
    return _loss_with(normalize_advantage_exclude_dims=())(*args)


def loss_with_smooth_l1(*args):
    return _loss_with(loss_critic_type="smooth_l1")(*args)


def loss_without_its_estimator(actor, critic, clip_epsilon, entropy_coeff, critic_coeff, gamma, lmbda):
    loss = ch04.make_loss(actor, critic, clip_epsilon, entropy_coeff, critic_coeff, 0.99, 0.95)
    return loss  # TorchRL's defaults, not the chapter's gamma and lambda


def loss_without_the_terminated_key(actor, critic, clip_epsilon, entropy_coeff, critic_coeff, gamma, lmbda):
    loss = ch04.make_loss(actor, critic, clip_epsilon, entropy_coeff, critic_coeff, gamma, lmbda)
    loss.set_keys(terminated=("agents", "done"))  # every episode end a terminal: no bootstrap at the horizon
    loss.make_value_estimator(ValueEstimators.GAE, gamma=gamma, lmbda=lmbda)
    return loss


def value_loss_written_differently(value, value_target, critic_coeff):
    return torch.nn.functional.mse_loss(value_target, value) * critic_coeff


def value_loss_halved(value, value_target, critic_coeff):
    return critic_coeff * 0.5 * ((value - value_target) ** 2).mean()


def value_loss_summed(value, value_target, critic_coeff):
    return critic_coeff * ((value - value_target) ** 2).sum()


def value_loss_without_coeff(value, value_target, critic_coeff):
    return ((value - value_target) ** 2).mean()


def entropy_written_differently(dist, entropy_coeff):
    draws = dist.rsample((1,))  # TorchRL's own shape: one sample in a leading dimension
    return entropy_coeff * dist.log_prob(draws).mean(0).mean()


def entropy_closed_form(dist, entropy_coeff):
    return -entropy_coeff * dist.entropy().mean()


def entropy_sign_flipped(dist, entropy_coeff):
    return -entropy_coeff * dist.log_prob(dist.rsample()).mean()


def entropy_without_rsample(dist, entropy_coeff):  # the same number, but no gradient through the draw
    return entropy_coeff * dist.log_prob(dist.sample()).mean()


def entropy_of_the_gaussian(dist, entropy_coeff):  # the entropy before the tanh squash
    scale = dist.scale if hasattr(dist, "scale") else dist.base_dist.scale
    return -entropy_coeff * (0.5 * torch.log(2 * torch.pi * torch.e * scale**2)).sum(-1).mean()


def buffer_written_differently(frames_per_batch, minibatch_size):
    return ReplayBuffer(
        storage=LazyTensorStorage(max_size=frames_per_batch),
        batch_size=minibatch_size,
        sampler=SamplerWithoutReplacement(drop_last=True, shuffle=True),
    )


def buffer_with_replacement(frames_per_batch, minibatch_size):
    return ReplayBuffer(storage=LazyTensorStorage(frames_per_batch), batch_size=minibatch_size)


def buffer_keeping_old_batches(frames_per_batch, minibatch_size):
    return ReplayBuffer(
        storage=LazyTensorStorage(10 * frames_per_batch), sampler=SamplerWithoutReplacement(), batch_size=minibatch_size
    )


def collector_written_differently(env, policy, frames_per_batch, total_frames):
    return Collector(
        create_env_fn=env,
        policy=policy,
        frames_per_batch=frames_per_batch,
        total_frames=total_frames,
        device=torch.device("cpu"),
        exploration_type=ExplorationType.RANDOM,
        auto_register_policy_transforms=False,
    )


def collector_taking_the_mode(env, policy, frames_per_batch, total_frames):
    return Collector(
        env,
        policy,
        frames_per_batch=frames_per_batch,
        total_frames=total_frames,
        device="cpu",
        exploration_type=ExplorationType.DETERMINISTIC,
        auto_register_policy_transforms=False,
    )


def collector_without_an_end(env, policy, frames_per_batch, total_frames):
    return ch04.make_collector(env, policy, frames_per_batch, -1)


def learn_written_differently(batch, loss, optim, buffer, epochs, n_minibatches, max_grad_norm, collector):
    flags = ("done", "terminated", "truncated")
    n_agents = batch["agents", "observation"].shape[-2]
    for key in flags:
        batch["next", "agents", key] = ch04.expand_flags(batch["next", key], n_agents)
    with torch.no_grad():
        loss.value_estimator(batch, params=loss.critic_network_params, target_params=loss.target_critic_network_params)
    buffer.extend(batch.reshape(-1))
    logs = {k: [] for k in ch04.DIAGNOSTICS}
    for _epoch in range(epochs):
        for _step in range(n_minibatches):
            out = loss(buffer.sample())
            optim.zero_grad()
            total = out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]
            total.backward()
            torch.nn.utils.clip_grad_norm_(list(loss.parameters()), max_norm=max_grad_norm)
            optim.step()
            for k in logs:
                logs[k].append(out[k].detach().mean())
    collector.update_policy_weights_()
    return {k: torch.stack(v).mean().item() for k, v in logs.items()}


def _learn_without(step):
    def learn(batch, loss, optim, buffer, epochs, n_minibatches, max_grad_norm, collector):
        n_agents = batch["agents", "observation"].shape[-2]
        for key in ("done", "terminated", "truncated"):
            batch["next", "agents", key] = ch04.expand_flags(batch["next", key], n_agents)
        if step != "advantage once":
            with torch.no_grad():
                loss.value_estimator(batch, params=loss.critic_network_params)
        buffer.extend(batch.reshape(-1))
        sums = dict.fromkeys(ch04.DIAGNOSTICS, 0.0)
        for _ in range(epochs):
            for _ in range(n_minibatches):
                if step == "advantage once":  # recomputed every step, with the critic as it moves
                    with torch.no_grad():
                        loss.value_estimator(batch, params=loss.critic_network_params)
                    buffer.extend(batch.reshape(-1))
                parts = loss(buffer.sample())
                (parts["loss_objective"] + parts["loss_critic"] + parts["loss_entropy"]).backward()
                if step != "clip":
                    torch.nn.utils.clip_grad_norm_(loss.parameters(), max_grad_norm)
                optim.step()
                if step != "zero_grad":
                    optim.zero_grad()
                for key in sums:
                    sums[key] += parts[key].mean().item()
        if step != "weights":
            collector.update_policy_weights_()
        return {k: v / (epochs * n_minibatches) for k, v in sums.items()}

    return learn


RIGHT_BUT_DIFFERENT = {
    "make_policy": policy_written_differently,
    "make_critic": critic_written_differently,
    "make_loss": loss_written_differently,
    "value_loss": value_loss_written_differently,
    "entropy_loss": entropy_written_differently,
    "make_buffer": buffer_written_differently,
    "make_collector": collector_written_differently,
    "learn": learn_written_differently,
}


@pytest.mark.parametrize("name", sorted(RIGHT_BUT_DIFFERENT))
def test_a_built_part_written_differently_passes(name):
    result = ex.assess(name, RIGHT_BUT_DIFFERENT[name])
    assert result.passed, result.message


@pytest.mark.parametrize(
    ("name", "wrong", "case"),
    [
        ("make_policy", policy_without_log_prob, "case 1"),
        ("make_policy", policy_taking_the_mode, "case 1"),
        ("make_policy", policy_unbounded, "case 1"),
        ("make_policy", policy_relu, "case 1"),
        ("make_policy", policy_without_standardisation, "case 1"),
        ("make_critic", critic_ippo_reading_the_state, "case 2"),
        ("make_critic", critic_centralised_mlp, "case 1"),
        ("make_loss", loss_pooling_the_robots, "case 1"),
        ("make_loss", loss_with_smooth_l1, "case 1"),
        ("make_loss", loss_without_its_estimator, "case 1"),
        ("make_loss", loss_without_the_terminated_key, "case 1"),
        ("value_loss", value_loss_halved, "case 1"),
        ("value_loss", value_loss_summed, "case 1"),
        ("value_loss", value_loss_without_coeff, "case 2"),
        ("entropy_loss", entropy_closed_form, "case 1"),
        ("entropy_loss", entropy_sign_flipped, "case 1"),
        ("entropy_loss", entropy_without_rsample, "case 1"),
        ("entropy_loss", entropy_of_the_gaussian, "case 1"),
        ("make_buffer", buffer_with_replacement, "case 1"),
        ("make_buffer", buffer_keeping_old_batches, "case 1"),
        ("make_collector", collector_taking_the_mode, "case 1"),
        ("make_collector", collector_without_an_end, "case 1"),
        ("learn", _learn_without("zero_grad"), "case 1"),
        ("learn", _learn_without("clip"), "case 1"),
        ("learn", _learn_without("weights"), "case 1"),
        ("learn", _learn_without("advantage once"), "case 1"),
    ],
)
def test_a_wrong_built_part_fails_naming_it_and_the_case(name, wrong, case):
    result = ex.assess(name, wrong)
    assert result.status == "failed", result.message
    assert result.message.startswith(f"{name}: case") and case in result.message.splitlines()[0]


def test_the_closed_form_entropy_is_explained_not_reported_as_not_implemented():
    result = ex.assess("entropy_loss", entropy_closed_form)
    assert result.status == "failed" and "no closed-form entropy" in result.message


def test_a_built_part_check_leaves_every_random_stream_as_it_was():
    import random

    import numpy as np
    from vmas.simulator.environment.environment import Environment

    before = (torch.random.get_rng_state(), np.random.get_state()[1].copy(), random.getstate())
    shared = [s.copy() if hasattr(s, "copy") else s for s in Environment.vmas_random_state]
    for name in ("make_policy", "make_critic", "make_loss", "make_buffer", "make_collector", "learn"):
        with torch.random.fork_rng(devices=[]):  # as the chapter's check cells run them
            assert ex.assess(name, ex.solution(name)).passed
    assert torch.equal(before[0], torch.random.get_rng_state())
    assert (before[1] == np.random.get_state()[1]).all() and before[2] == random.getstate()
    assert torch.equal(shared[0], Environment.vmas_random_state[0])


def _fixture_loss_and_batch():
    actor, critic = ch04._fixture_parts()
    loss = ch04.make_loss(actor, critic, 0.2, 0.01, 1.0, 0.9, 0.8)
    batch = ch04._expanded(ch04.fixture_batch(actor))
    with torch.no_grad():
        loss.value_estimator(batch, params=loss.critic_network_params)
    return actor, critic, loss, batch


def test_value_loss_and_entropy_loss_are_clipppolosss_terms():
    actor, critic, loss, batch = _fixture_loss_and_batch()
    flat = batch.reshape(-1)
    with torch.random.fork_rng(devices=[]), torch.no_grad():
        torch.manual_seed(3)
        theirs = loss(flat)
        torch.manual_seed(3)  # the entropy's one draw is the first random number the loss takes
        ours_entropy = ex.solution("entropy_loss")(actor.get_dist(flat), 0.01)
        values = critic(flat.clone())[VALUE]
    assert torch.allclose(ours_entropy, theirs["loss_entropy"], atol=1e-6)
    assert torch.allclose(
        ex.solution("value_loss")(values, flat["value_target"], 1.0), theirs["loss_critic"], atol=1e-6
    )
    with torch.random.fork_rng(devices=[]), torch.no_grad():
        torch.manual_seed(4)
        other = loss(flat)["loss_entropy"]
    assert not torch.allclose(other, theirs["loss_entropy"]), "the estimate draws random numbers"


def test_own_parts_loss_gives_clipppolosss_numbers_and_gradients():
    from mingle.exercises.own_parts import OwnPartsLoss, trajectory_gae

    actor, critic, loss, batch = _fixture_loss_and_batch()
    torchrls = batch["advantage"].clone()
    parts = {n: ex.solution(n) for n in ("gae_with_truncation", "normalise_advantage", "clipped_surrogate")}
    assert torch.allclose(trajectory_gae(parts["gae_with_truncation"], batch, 0.9, 0.8), torchrls, atol=1e-5)
    own = OwnPartsLoss(loss, actor, parts, gamma=0.9, lmbda=0.8, clip_epsilon=0.2)
    own.value_estimator(batch, params=loss.critic_network_params)
    assert torch.allclose(batch["advantage"], torchrls, atol=1e-5)
    flat = batch.reshape(-1)
    grads = []
    for fn in (loss, own):
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(5)
            out = fn(flat)
        loss.zero_grad()
        (out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]).backward()
        grads.append(torch.cat([p.grad.flatten() for p in loss.parameters() if p.grad is not None]))
    assert grads[0].abs().sum() > 0
    assert torch.allclose(grads[0], grads[1], atol=1e-5)


def test_own_parts_loss_with_a_wrong_surrogate_moves_the_gradient():
    from mingle.exercises.own_parts import OwnPartsLoss

    actor, _, loss, batch = _fixture_loss_and_batch()
    parts = {n: ex.solution(n) for n in ("gae_with_truncation", "normalise_advantage")}
    parts["clipped_surrogate"] = unclipped
    flat = batch.reshape(-1)
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(5)
        theirs = loss(flat)["loss_objective"]
        ours = OwnPartsLoss(loss, actor, parts, 0.9, 0.8, 0.2)(flat)["loss_objective"]
    assert not torch.allclose(theirs, ours, atol=1e-5)


def test_first_difference_names_the_iteration_and_the_quantity():
    from mingle.exercises.own_parts import first_difference

    a = [{"frames": 10, "mean_episode_reward": 1.0}, {"frames": 20, "mean_episode_reward": 2.0}]
    assert first_difference(a, [dict(r) for r in a]) is None
    b = [dict(a[0]), {"frames": 20, "mean_episode_reward": 2.001}]
    assert first_difference(a, b) == "iteration 1: mean_episode_reward 2.001 where the reference has 2"
    assert "iterations" in first_difference(a, a[:1])


# --- the first six checks: a right answer written differently passes too -------------------------
def surrogate_by_cases(log_prob, old_log_prob, advantage, epsilon):  # the clip as two cases of the sign of A
    ratio = torch.exp(log_prob - old_log_prob)
    bound = torch.where(advantage >= 0, torch.clamp(ratio, max=1 + epsilon), torch.clamp(ratio, min=1 - epsilon))
    return -(bound * advantage).sum() / advantage.numel()


def flags_by_repeat(team_flags, n_agents):  # a copy instead of a view
    return team_flags[..., None, :].repeat_interleave(n_agents, dim=-2)


def keys_as_tuples(algo):  # a tuple for the nested key, spelled out
    own = tuple(["agents", "observation"])
    return {"mappo": [own, "state"], "ippo": [own]}[algo]


def gae_forward_sums(reward, value, next_value, terminated, truncated, gamma, lmbda):
    """Each advantage as an explicit discounted sum of later errors up to the episode's end."""
    delta = reward + gamma * torch.where(terminated, torch.zeros_like(next_value), next_value) - value
    ends = terminated | truncated
    out = torch.zeros_like(reward)
    for t in range(len(reward)):
        k, weight = t, 1.0
        while True:
            out[t] += weight * delta[k]
            if ends[k] or k == len(reward) - 1:
                break
            k, weight = k + 1, weight * gamma * lmbda
    return out


def normalise_by_moving_the_robots_first(adv):  # robots to the front, flatten the rest
    flat = adv.movedim(-2, 0).reshape(adv.shape[-2], -1)
    mean, std = flat.mean(1), flat.std(1)
    shape = [1] * adv.ndim
    shape[-2] = adv.shape[-2]
    return (adv - mean.view(shape)) / std.view(shape)


def steps_by_counting(frames_per_batch, minibatch_size, epochs):  # count the whole minibatches one by one
    whole = 0
    while (whole + 1) * minibatch_size <= frames_per_batch:
        whole += 1
    return sum(whole for _ in range(epochs))


FIRST_SIX_WRITTEN_DIFFERENTLY = {
    "clipped_surrogate": surrogate_by_cases,
    "expand_flags": flags_by_repeat,
    "critic_in_keys": keys_as_tuples,
    "gae_with_truncation": gae_forward_sums,
    "normalise_advantage": normalise_by_moving_the_robots_first,
    "gradient_steps": steps_by_counting,
}


@pytest.mark.parametrize("name", sorted(FIRST_SIX_WRITTEN_DIFFERENTLY))
def test_a_first_six_answer_written_differently_passes(name):
    result = ex.assess(name, FIRST_SIX_WRITTEN_DIFFERENTLY[name])
    assert result.passed, result.message
