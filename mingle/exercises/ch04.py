"""Chapter 4 exercises: the parts of the MAPPO training loop, one function each, and the parts
the student builds (the policy, the critics, the loss, the buffer, the collector, the loop body),
checked by their outputs on fixed inputs with fixed weights."""

from __future__ import annotations

import contextlib
import copy
import linecache
from collections.abc import Callable, Iterator

import torch
from tensordict import TensorDict
from tensordict.nn import InteractionType, NormalParamExtractor, TensorDictModule
from torch import Tensor, nn
from torchrl.collectors import Collector
from torchrl.data import Bounded, Composite, LazyTensorStorage, ReplayBuffer, SamplerWithoutReplacement
from torchrl.envs import EnvBase
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.modules import MultiAgentMLP, ProbabilisticActor, TanhNormal
from torchrl.objectives import ClipPPOLoss, ValueEstimators

from ..env import make_env
from ..training.models import Standardise, StateCritic
from .core import Case, Exercise, register

OBS_KEY = ("agents", "observation")
STATE_KEY = "state"


def clipped_surrogate(log_prob: Tensor, old_log_prob: Tensor, advantage: Tensor, epsilon: float) -> Tensor:
    """PPO-Clip's policy loss (a scalar): ``-mean(min(r A, clip(r, 1 - eps, 1 + eps) A))`` with
    ``r = exp(log_prob - old_log_prob)``; all three tensors share one shape."""
    ratio = (log_prob - old_log_prob).exp()
    clipped = ratio.clamp(1.0 - epsilon, 1.0 + epsilon)
    return -torch.minimum(ratio * advantage, clipped * advantage).mean()


def expand_flags(team_flags: Tensor, n_agents: int) -> Tensor:
    """A team's flags [..., 1] copied to each robot, [..., n_agents, 1] (a view, no copy)."""
    return team_flags.unsqueeze(-2).expand(*team_flags.shape[:-1], n_agents, 1)


def critic_in_keys(algo: str) -> list:
    """What the critic reads: MAPPO the robot's observation and the global state, IPPO only
    the observation (the actor's own input)."""
    if algo == "mappo":
        return [OBS_KEY, STATE_KEY]
    if algo == "ippo":
        return [OBS_KEY]
    raise ValueError(f"algo must be 'mappo' or 'ippo', got {algo!r}")


def gae_with_truncation(
    reward: Tensor,
    value: Tensor,
    next_value: Tensor,
    terminated: Tensor,
    truncated: Tensor,
    gamma: float,
    lmbda: float,
) -> Tensor:
    """Advantages [T] of one robot's trajectory. The error bootstraps from ``V(s')`` unless the
    step terminated; the recursion stops at any episode end (terminated or truncated)."""
    done = (terminated | truncated).float()
    delta = reward + gamma * (1.0 - terminated.float()) * next_value - value
    adv = torch.zeros_like(reward)
    running = torch.zeros((), dtype=reward.dtype)
    for t in reversed(range(reward.shape[0])):
        running = delta[t] + gamma * lmbda * (1.0 - done[t]) * running
        adv[t] = running
    return adv


def normalise_advantage(adv: Tensor) -> Tensor:
    """Advantages [..., n_agents, 1] standardised over every dimension but the robots' (-2):
    each robot's column gets mean 0 and (unbiased) standard deviation 1."""
    dims = tuple(d for d in range(adv.ndim) if d != adv.ndim - 2)
    std = adv.std(dim=dims, keepdim=True).clamp_min(torch.finfo(torch.float).resolution)
    return (adv - adv.mean(dim=dims, keepdim=True)) / std


def gradient_steps(frames_per_batch: int, minibatch_size: int, epochs: int) -> int:
    """Optimiser steps per PPO iteration: ``epochs`` passes of whole minibatches (a remainder
    smaller than a minibatch is left out)."""
    return epochs * (frames_per_batch // minibatch_size)


_T = torch.tensor
_g = torch.Generator().manual_seed(4)
_LP, _OLD = torch.randn(6, 2, generator=_g) * 0.3, torch.randn(6, 2, generator=_g) * 0.3
_ADV = torch.randn(6, 2, generator=_g)

register(
    Exercise(
        "clipped_surrogate",
        clipped_surrogate,
        (
            Case((_T([0.5]), _T([0.0]), _T([2.0]), 0.2), "r = 1.65 > 1 + eps, A > 0: the gain is clipped"),
            Case((_T([-0.5]), _T([0.0]), _T([-1.0]), 0.2), "r = 0.61 < 1 - eps, A < 0: clipped too"),
            Case((_T([0.5]), _T([0.0]), _T([-1.0]), 0.2), "r > 1 + eps, A < 0: the min keeps the unclipped loss"),
            Case((_LP, _OLD, _ADV, 0.1), "a batch of 6 steps x 2 robots"),
        ),
        hint="r = exp(log_prob - old_log_prob); take the elementwise min of r*A and clamp(r)*A, then minus the mean",
    )
)
register(
    Exercise(
        "expand_flags",
        expand_flags,
        (
            Case((_T([[True], [False]]), 3), "2 environments, 3 robots"),
            Case((_T([[[False], [True]], [[True], [False]]]), 2), "[envs, time, 1]"),
        ),
        hint="add the robots' dimension in front of the last one, then expand it to n_agents",
    )
)
register(
    Exercise(
        "critic_in_keys",
        critic_in_keys,
        (Case(("ippo",), "IPPO"), Case(("mappo",), "MAPPO")),
        hint="keys are ('agents', 'observation') and 'state', in that order (the critic's network reads "
        "its inputs concatenated in the order of its in_keys); only the centralised critic may read the state",
    )
)
_F, _TR = False, True
register(
    Exercise(
        "gae_with_truncation",
        gae_with_truncation,
        (
            Case(
                (_T([1.0, 1.0]), _T([0.0, 0.0]), _T([0.0, 5.0]), _T([_F, _F]), _T([_F, _TR]), 1.0, 1.0),
                "a truncation at the end: bootstrap from V(s') = 5",
            ),
            Case(
                (_T([1.0, 1.0]), _T([0.0, 0.0]), _T([0.0, 5.0]), _T([_F, _TR]), _T([_F, _F]), 1.0, 1.0),
                "a termination at the end: nothing after it",
            ),
            Case(
                (
                    _T([0.5, 0.0, 1.0, 0.2]),
                    _T([0.3, 0.1, 0.4, 0.2]),
                    _T([0.1, 0.6, 0.7, 0.9]),
                    _T([_F, _F, _F, _F]),
                    _T([_F, _TR, _F, _F]),
                    0.9,
                    0.8,
                ),
                "truncated midway, then a new episode",
            ),
        ),
        hint="delta uses (1 - terminated) for V(s'); the recursion uses (1 - done), done = terminated or truncated",
    )
)
register(
    Exercise(
        "normalise_advantage",
        normalise_advantage,
        (
            Case((_T([[[1.0], [10.0]], [[3.0], [30.0]], [[2.0], [50.0]]]),), "3 steps, 2 robots of different scales"),
            Case((torch.randn(4, 5, 3, 1, generator=_g) * _T([1.0, 4.0, 0.5]).view(3, 1),), "[envs, time, robots, 1]"),
        ),
        hint="reduce over every dimension except -2 (the robots), with Tensor.std's default (unbiased) estimate",
    )
)
register(
    Exercise(
        "gradient_steps",
        gradient_steps,
        (
            Case((30_000, 3_000, 5), "the chapter's batch"),
            Case((6_000, 400, 30), "the TorchRL tutorial's"),
            Case((1_000, 300, 2), "a remainder is left out"),
        ),
        hint="each epoch takes frames_per_batch // minibatch_size minibatches",
    )
)


# --- The built parts (section 1 of the chapter: the student builds the pipeline) -------------------
# A built part is checked by its outputs: each case builds it with the learner's function from
# plain settings, gives it fixed weights (:func:`fill_weights`) and a fixed input, and returns
# tensors, so that a right answer written differently passes and the grader can compare the data.

# Creating a seeded VMAS world calls torch.manual_seed, which reads the source lines of every
# frame on the stack (this module's among them, in the collector's check): read them now, at
# import, so that the grader does not see an answer reading this module while it runs.
linecache.getlines(__file__)

LOC_KEY, SCALE_KEY = ("agents", "loc"), ("agents", "scale")
ACTION_KEY, LOG_PROB_KEY, VALUE_KEY = ("agents", "action"), ("agents", "action_log_prob"), ("agents", "state_value")
_OBS_DIM, _STATE_DIM, _ENVS, _STEPS = 5, 4, 2, 4  # the fixtures' sizes: small enough to print
_LOW, _HIGH = torch.tensor([-0.22, -2.84]), torch.tensor([0.22, 2.84])  # a TurtleBot's bounds (m/s, rad/s)


def _seed(seed: int) -> None:
    """Seed torch's CPU generator. Not ``torch.manual_seed``: that also queues a CUDA seed with
    the caller's stack, whose source lines it reads, which the grader would see as the answer
    reading this module."""
    torch.random.default_generator.manual_seed(seed)


def fill_weights(module: nn.Module, seed: int) -> nn.Module:
    """Overwrite every parameter of ``module``, in order, with seeded draws (std 0.5): the same
    weights for any module of the same architecture, however it was assembled."""
    g = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for p in module.parameters():
            p.copy_(torch.randn(p.shape, generator=g, dtype=p.dtype) * 0.5)
    return module


def _norms() -> tuple[Standardise, Standardise]:
    """Fixed observation and state standardisers for the fixtures."""
    obs = Standardise(torch.linspace(-0.5, 0.5, _OBS_DIM), torch.linspace(0.5, 2.0, _OBS_DIM))
    state = Standardise(torch.linspace(0.2, -0.2, _STATE_DIM), torch.linspace(1.0, 3.0, _STATE_DIM))
    return obs, state


def action_spec(n_agents: int) -> Composite:
    """An action spec as ``env.full_action_spec_unbatched`` has it: ("agents", "action") [n_agents, 2]."""
    action = Bounded(_LOW.expand(n_agents, 2), _HIGH.expand(n_agents, 2), shape=(n_agents, 2))
    return Composite({"agents": Composite({"action": action}, shape=(n_agents,))})


def make_policy(obs_norm: Standardise, action_spec: Composite, depth: int, num_cells: int) -> ProbabilisticActor:
    """The decentralised actor: a shared ``MultiAgentMLP`` from each robot's standardised
    observation to a location and a scale per action dimension (``NormalParamExtractor``), and a
    ``ProbabilisticActor`` that samples a ``TanhNormal`` squashed into the spec's bounds and
    writes ("agents", "action") and its log-probability ("agents", "action_log_prob")."""
    spec = action_spec["agents", "action"]
    n_agents, n_actions = spec.shape
    mlp = MultiAgentMLP(
        n_agent_inputs=obs_norm.loc.shape[-1],
        n_agent_outputs=2 * n_actions,
        n_agents=n_agents,
        centralized=False,
        share_params=True,
        depth=depth,
        num_cells=num_cells,
        activation_class=nn.Tanh,
    )
    module = TensorDictModule(
        nn.Sequential(obs_norm, mlp, NormalParamExtractor()), in_keys=[OBS_KEY], out_keys=[LOC_KEY, SCALE_KEY]
    )
    return ProbabilisticActor(
        module,
        spec=action_spec,
        in_keys=[LOC_KEY, SCALE_KEY],
        out_keys=[ACTION_KEY],
        distribution_class=TanhNormal,
        distribution_kwargs={"low": spec.space.low, "high": spec.space.high},
        return_log_prob=True,
        log_prob_key=LOG_PROB_KEY,
        default_interaction_type=InteractionType.RANDOM,
    )


def _fixture_obs(n_agents: int) -> TensorDict:
    g = torch.Generator().manual_seed(11)
    obs = torch.randn(3, n_agents, _OBS_DIM, generator=g)
    state = torch.randn(3, _STATE_DIM, generator=g)
    return TensorDict({OBS_KEY: obs, STATE_KEY: state}, batch_size=[3])


def try_policy(fn: Callable, args: tuple) -> tuple:
    """Build the actor with ``fn`` for ``args = (n_agents, depth, num_cells)``, fix its weights
    and return, on a fixed input: loc, scale, a sampled action and its log-probability (seeded),
    and the log-probability of a fixed action under the actor's distribution."""
    n_agents, depth, num_cells = args
    with torch.random.fork_rng(devices=[]):
        actor = fill_weights(fn(_norms()[0], action_spec(n_agents), depth, num_cells), seed=1)
        td = _fixture_obs(n_agents)
        _seed(2)
        with torch.no_grad():
            out = actor(td.clone())
            fixed = torch.stack([_HIGH * 0.5, _LOW * 0.3])[torch.arange(n_agents) % 2].expand(3, n_agents, 2)
            log_prob = actor.get_dist(td.clone()).log_prob(fixed)
    return tuple(out.get(k, None) for k in (LOC_KEY, SCALE_KEY, ACTION_KEY, LOG_PROB_KEY)) + (log_prob,)


def make_critic(
    algo: str, obs_norm: Standardise, state_norm: Standardise, n_agents: int, depth: int, num_cells: int
) -> TensorDictModule:
    """MAPPO's centralised critic (the kit's ``StateCritic`` around a shared ``MultiAgentMLP`` over
    the state joined to each robot's observation) or IPPO's (the actor's recipe with one output),
    reading ``critic_in_keys(algo)`` and writing ("agents", "state_value") [..., n_agents, 1]."""
    keys = _critic_in_keys(algo)
    obs_dim = obs_norm.loc.shape[-1]
    n_in = obs_dim + state_norm.loc.shape[-1] if STATE_KEY in keys else obs_dim
    mlp = MultiAgentMLP(
        n_agent_inputs=n_in,
        n_agent_outputs=1,
        n_agents=n_agents,
        centralized=False,
        share_params=True,
        depth=depth,
        num_cells=num_cells,
        activation_class=nn.Tanh,
    )
    net = StateCritic(mlp, obs_norm, state_norm) if STATE_KEY in keys else nn.Sequential(obs_norm, mlp)
    return TensorDictModule(net, in_keys=keys, out_keys=[VALUE_KEY])


def try_critic(fn: Callable, args: tuple) -> tuple:
    """Build the critic with ``fn`` for ``args = (algo, n_agents, depth, num_cells)``, fix its
    weights and return its values on a fixed input and the keys it reads."""
    algo, n_agents, depth, num_cells = args
    with torch.random.fork_rng(devices=[]):
        critic = fill_weights(fn(algo, *_norms(), n_agents, depth, num_cells), seed=3)
        with torch.no_grad():
            out = critic(_fixture_obs(n_agents))
    return out.get(VALUE_KEY, None), [tuple(k) if isinstance(k, tuple) else k for k in critic.in_keys]


def make_loss(
    actor: ProbabilisticActor,
    critic: TensorDictModule,
    clip_epsilon: float,
    entropy_coeff: float,
    critic_coeff: float,
    gamma: float,
    lmbda: float,
) -> ClipPPOLoss:
    """``ClipPPOLoss`` over the actor and the critic, advantages standardised per robot, its keys
    set where the multi-agent batch holds them, and TorchRL's GAE as its value estimator."""
    loss = ClipPPOLoss(
        actor,
        critic,
        clip_epsilon=clip_epsilon,
        entropy_coeff=entropy_coeff,
        critic_coeff=critic_coeff,
        loss_critic_type="l2",
        normalize_advantage=True,
        normalize_advantage_exclude_dims=(-2,),
    )
    loss.set_keys(
        reward=("agents", "reward"),
        action=ACTION_KEY,
        sample_log_prob=LOG_PROB_KEY,
        value=VALUE_KEY,
        done=("agents", "done"),
        terminated=("agents", "terminated"),
    )
    loss.make_value_estimator(ValueEstimators.GAE, gamma=gamma, lmbda=lmbda)
    return loss


def _fixture_parts(n_agents: int = 2) -> tuple[ProbabilisticActor, TensorDictModule]:
    """A small actor and MAPPO critic with fixed weights (built in a fork of the generator)."""
    obs_norm, state_norm = _norms()
    with torch.random.fork_rng(devices=[]):
        actor = fill_weights(_make_policy(obs_norm, action_spec(n_agents), 1, 16), seed=5)
        critic = fill_weights(_make_critic("mappo", obs_norm, state_norm, n_agents, 1, 16), seed=6)
    return actor, critic


def fixture_batch(actor: ProbabilisticActor, n_agents: int = 2) -> TensorDict:
    """A batch [2 worlds, 4 steps] as the collector writes it, the team's flags at the root: world 0
    is truncated at the last step, world 1 terminates at step 1 and is truncated at the last."""
    g = torch.Generator().manual_seed(12)
    shape = (_ENVS, _STEPS)
    obs = torch.randn(*shape, n_agents, _OBS_DIM, generator=g)
    state = torch.randn(*shape, _STATE_DIM, generator=g)
    reward = torch.randn(*shape, n_agents, 1, generator=g) * torch.linspace(1.0, 10.0, n_agents).view(n_agents, 1)
    terminated = torch.zeros(*shape, 1, dtype=torch.bool)
    terminated[1, 1] = True
    truncated = torch.zeros(*shape, 1, dtype=torch.bool)
    truncated[:, -1] = True
    nxt = {
        OBS_KEY: torch.randn(*shape, n_agents, _OBS_DIM, generator=g),
        STATE_KEY: torch.randn(*shape, _STATE_DIM, generator=g),
        ("agents", "reward"): reward,
        "done": terminated | truncated,
        "terminated": terminated,
        "truncated": truncated,
    }
    batch = TensorDict({OBS_KEY: obs, STATE_KEY: state, "next": TensorDict(nxt, shape)}, shape)
    behaviour = fill_weights(copy.deepcopy(actor), seed=7)  # the policy that collected it, not the current one
    with torch.random.fork_rng(devices=[]), torch.no_grad():
        _seed(8)
        behaviour(batch)
    return batch.exclude(LOC_KEY, SCALE_KEY)


def _expanded(batch: TensorDict) -> TensorDict:
    for key in ("done", "terminated", "truncated"):
        batch.set(("next", "agents", key), _expand_flags(batch.get(("next", key)), batch.get(OBS_KEY).shape[-2]))
    return batch


def try_loss(fn: Callable, args: tuple) -> tuple:
    """Build the loss with ``fn(actor, critic, *args)`` on fixed networks; return, on a fixed batch,
    the advantages and value targets its estimator writes and its three losses (entropy seeded)."""
    actor, critic = _fixture_parts()
    loss = fn(actor, critic, *args)
    batch = _expanded(fixture_batch(actor))
    with torch.random.fork_rng(devices=[]), torch.no_grad():
        loss.value_estimator(batch, params=loss.critic_network_params, target_params=loss.target_critic_network_params)
        _seed(9)
        parts = loss(batch.reshape(-1))
    terms = tuple(parts.get(k, None) for k in ("loss_objective", "loss_critic", "loss_entropy"))
    return (batch.get("advantage", None), batch.get("value_target", None)) + terms


def value_loss(value: Tensor, value_target: Tensor, critic_coeff: float) -> Tensor:
    """``ClipPPOLoss``'s ``loss_critic`` with ``loss_critic_type="l2"``: ``critic_coeff`` times the
    mean squared difference between the critic's values and the targets (a scalar)."""
    return critic_coeff * (value - value_target).pow(2).mean()


def entropy_loss(dist: TanhNormal, entropy_coeff: float) -> Tensor:
    """``ClipPPOLoss``'s ``loss_entropy`` for a ``TanhNormal``, which has no closed-form entropy:
    minus ``entropy_coeff`` times TorchRL's one-sample estimate ``-log pi(a~)``, with ``a~`` one
    reparameterised draw (``dist.rsample()``), averaged over all entries (a scalar)."""
    sample = dist.rsample()
    return -entropy_coeff * (-dist.log_prob(sample)).mean()


def try_entropy(fn: Callable, args: tuple) -> tuple:
    """The learner's entropy loss on a fixed ``TanhNormal`` (``args = (scale, entropy_coeff)``), with
    the random stream seeded, and its gradient with respect to the distribution's location."""
    scale, entropy_coeff = args
    loc = torch.linspace(-1.0, 1.0, 12).view(3, 2, 2).requires_grad_()
    dist = TanhNormal(loc, torch.full((3, 2, 2), scale), low=_LOW, high=_HIGH)
    with torch.random.fork_rng(devices=[]):
        _seed(10)
        try:
            value = fn(dist, entropy_coeff)
        except NotImplementedError as err:
            if str(err).startswith("exercise"):  # the student copy's placeholder: not implemented yet
                raise
            raise RuntimeError(
                "TanhNormal has no closed-form entropy (dist.entropy() is not implemented): "
                "estimate it from one sample, as TorchRL does"
            ) from err
    (grad,) = torch.autograd.grad(value, loc, allow_unused=True)
    return value.detach(), grad


def make_buffer(frames_per_batch: int, minibatch_size: int) -> ReplayBuffer:
    """A replay buffer that holds one batch (``LazyTensorStorage(frames_per_batch)``) and hands out
    minibatches of ``minibatch_size`` frames without replacement (``SamplerWithoutReplacement``)."""
    return ReplayBuffer(
        storage=LazyTensorStorage(frames_per_batch),
        sampler=SamplerWithoutReplacement(),
        batch_size=minibatch_size,
    )


def try_buffer(fn: Callable, args: tuple) -> tuple:
    """Fill the learner's buffer with two batches in turn, frames numbered (the second from 1000),
    and draw one epoch of minibatches (seeded): their sizes and the frames drawn, sorted."""
    frames_per_batch, minibatch_size = args
    buffer = fn(frames_per_batch, minibatch_size)
    with torch.random.fork_rng(devices=[]):
        _seed(13)
        for start in (0, 1000):
            buffer.extend(TensorDict({"frame": torch.arange(start, start + frames_per_batch)}, [frames_per_batch]))
        drawn = [buffer.sample()["frame"] for _ in range(frames_per_batch // minibatch_size)]
    return [len(d) for d in drawn], torch.cat(drawn).sort().values


def make_collector(env: EnvBase, policy: ProbabilisticActor, frames_per_batch: int, total_frames: int) -> Collector:
    """A ``Collector`` that runs ``policy`` in ``env``, sampling actions, and yields batches of
    ``frames_per_batch`` team frames on the CPU until ``total_frames``."""
    return Collector(
        env,
        policy,
        frames_per_batch=frames_per_batch,
        total_frames=total_frames,
        device="cpu",
        storing_device="cpu",
        exploration_type=ExplorationType.RANDOM,
        auto_register_policy_transforms=False,
    )


@contextlib.contextmanager
def _untouched_streams() -> Iterator[None]:
    """Leave every random stream as it was: torch's, numpy's, Python's and the one VMAS shares
    between all its worlds (creating a seeded world re-seeds it, which would move the spawns of
    the chapter's own world)."""
    import random

    import numpy as np
    from vmas.simulator.environment import environment as vmas_environment

    shared = vmas_environment.Environment.vmas_random_state  # a class attribute: one for every world
    saved = (copy.deepcopy(list(shared)), np.random.get_state(), random.getstate())
    try:
        with torch.random.fork_rng(devices=[]):
            yield
    finally:
        shared[:] = saved[0]
        np.random.set_state(saved[1])
        random.setstate(saved[2])


def try_collector(fn: Callable, args: tuple) -> tuple:
    """Collect with the learner's collector in a small corridor world (2 worlds, 2 robots,
    seeded): how many batches it yields, each batch's shape, and the first batch's actions."""
    frames_per_batch, total_frames = args
    with _untouched_streams():
        env = make_env(layout="corridor", n_agents=2, num_envs=2, seed=0, max_steps=5)
        _seed(14)
        obs_norm = Standardise.identity(env.observation_spec[OBS_KEY].shape[-1])
        policy = fill_weights(_make_policy(obs_norm, env.full_action_spec_unbatched, 1, 8), seed=17)
        collector = fn(env, policy, frames_per_batch, total_frames)
        shapes, first = [], None
        try:
            with set_exploration_type(ExplorationType.DETERMINISTIC):  # a collector must still sample
                for batch in collector:
                    shapes.append(list(batch.batch_size))
                    first = batch.get(ACTION_KEY) if first is None else first
                    if len(shapes) > 10:
                        break
        finally:
            collector.shutdown()
    return len(shapes), shapes, first


DIAGNOSTICS = ("kl_approx", "clip_fraction", "explained_variance")


def learn(
    batch: TensorDict,
    loss: ClipPPOLoss,
    optim: torch.optim.Optimizer,
    buffer: ReplayBuffer,
    epochs: int,
    n_minibatches: int,
    max_grad_norm: float,
    collector: Collector,
) -> dict[str, float]:
    """The learning phase of one iteration (steps 2 to 6): the team's flags copied to every robot,
    advantages with the critic as it is now, the flattened batch into the buffer, ``epochs`` passes
    of ``n_minibatches`` steps (the three losses summed, the gradient norm clipped to
    ``max_grad_norm``, one optimiser step), the new weights to the collector. Returns the mean of
    each of :data:`DIAGNOSTICS` over the steps."""
    n_agents = batch.get(("next", "agents", "reward")).shape[-2]
    for key in ("done", "terminated", "truncated"):
        batch.set(("next", "agents", key), expand_flags(batch.get(("next", key)), n_agents))
    with torch.no_grad():
        loss.value_estimator(batch, params=loss.critic_network_params, target_params=loss.target_critic_network_params)
    buffer.extend(batch.reshape(-1))
    sums = dict.fromkeys(DIAGNOSTICS, 0.0)
    for _ in range(epochs):
        for _ in range(n_minibatches):
            parts = loss(buffer.sample())
            (parts["loss_objective"] + parts["loss_critic"] + parts["loss_entropy"]).backward()
            torch.nn.utils.clip_grad_norm_(loss.parameters(), max_grad_norm)
            optim.step()
            optim.zero_grad()
            for key in DIAGNOSTICS:
                sums[key] += parts[key].mean().item()  # the explained variance comes per robot
    collector.update_policy_weights_()
    return {key: value / (epochs * n_minibatches) for key, value in sums.items()}


class _Collector:
    """A stand-in collector that counts the weight updates it is asked for."""

    def __init__(self) -> None:
        self.updates = 0

    def update_policy_weights_(self, *args: object, **kwargs: object) -> None:
        self.updates += 1


def try_learn(fn: Callable, args: tuple) -> tuple:
    """One learning phase with the learner's ``fn`` on fixed networks, loss, Adam and a fixed batch
    (``args = (epochs, n_minibatches, max_grad_norm)``, seeded): the actor's and the critic's
    weights after it, the weight updates the collector was asked for, and the diagnostics."""
    epochs, n_minibatches, max_grad_norm = args
    actor, critic = _fixture_parts()
    loss = _make_loss(actor, critic, 0.2, 0.01, 1.0, 0.9, 0.8)
    optim = torch.optim.Adam(loss.parameters(), lr=0.01)
    frames = _ENVS * _STEPS
    buffer = ReplayBuffer(
        storage=LazyTensorStorage(frames), sampler=SamplerWithoutReplacement(), batch_size=frames // n_minibatches
    )
    collector, batch = _Collector(), fixture_batch(actor)
    with torch.random.fork_rng(devices=[]):
        _seed(15)
        out = fn(batch, loss, optim, buffer, epochs, n_minibatches, max_grad_norm, collector)
    weights = [torch.cat([p.detach().flatten() for p in net.parameters()]) for net in (actor, critic)]
    diagnostics = [float(out.get(k, float("nan"))) if isinstance(out, dict) else None for k in DIAGNOSTICS]
    return (*weights, collector.updates, diagnostics)


# The fixtures call these: the grader swaps the module's names of the reference solutions for
# stand-ins that refuse, so that an answer cannot hand them in; the fixtures keep the originals.
_critic_in_keys, _expand_flags = critic_in_keys, expand_flags
_make_policy, _make_critic, _make_loss = make_policy, make_critic, make_loss

register(
    Exercise(
        "make_policy",
        make_policy,
        (
            Case((2, 1, 16), "2 robots, 1 hidden layer of 16 units"),
            Case((3, 2, 8), "3 robots, 2 hidden layers of 8"),
        ),
        atol=1e-5,
        where="the three layers of the policy section: MultiAgentMLP, NormalParamExtractor, ProbabilisticActor, "
        "and the keys each reads and writes; the outputs compared are (loc, scale, sampled action, its "
        "log-probability, the log-probability of a fixed action)",
        hint="MultiAgentMLP(n_agent_inputs=obs_norm.loc.shape[-1], n_agent_outputs=2 * n_actions, "
        "centralized=False, share_params=True, activation_class=nn.Tanh) after obs_norm, then "
        "NormalParamExtractor(); ProbabilisticActor with TanhNormal, low/high from the spec, "
        "return_log_prob=True, log_prob_key=('agents', 'action_log_prob'), default_interaction_type=RANDOM",
        run=try_policy,
    )
)
register(
    Exercise(
        "make_critic",
        make_critic,
        (
            Case(("mappo", 2, 1, 16), "MAPPO, 2 robots"),
            Case(("ippo", 2, 1, 16), "IPPO, 2 robots"),
            Case(("mappo", 3, 2, 8), "MAPPO, 3 robots, 2 hidden layers"),
        ),
        atol=1e-5,
        where="the two critics' inputs: critic_in_keys(algo), and how many numbers each robot's MLP reads; "
        "the outputs compared are (state values, the keys read)",
        hint="MAPPO: StateCritic(MultiAgentMLP(obs_dim + state_dim, 1, ...), obs_norm, state_norm); IPPO: "
        "nn.Sequential(obs_norm, MultiAgentMLP(obs_dim, 1, ...)); both centralized=False, share_params=True, "
        "nn.Tanh, wrapped in TensorDictModule(in_keys=critic_in_keys(algo), out_keys=[('agents', 'state_value')])",
        run=try_critic,
    )
)
register(
    Exercise(
        "make_loss",
        make_loss,
        (
            Case((0.2, 0.01, 1.0, 0.9, 0.8), "the chapter's coefficients, gamma 0.9, lambda 0.8"),
            Case((0.1, 0.05, 0.5, 0.95, 0.5), "other coefficients"),
        ),
        atol=1e-5,
        where="set_keys (reward, action, sample_log_prob, value, done, terminated, all under 'agents'), the "
        "advantage normalisation per robot, and make_value_estimator; the outputs compared are (advantage, "
        "value_target, loss_objective, loss_critic, loss_entropy)",
        hint="ClipPPOLoss(actor, critic, clip_epsilon=..., entropy_coeff=..., critic_coeff=..., "
        "loss_critic_type='l2', normalize_advantage=True, normalize_advantage_exclude_dims=(-2,)), then "
        "loss.set_keys(...) and loss.make_value_estimator(ValueEstimators.GAE, gamma=gamma, lmbda=lmbda)",
        run=try_loss,
    )
)
_g2 = torch.Generator().manual_seed(16)
_V, _VT = torch.randn(8, 2, 1, generator=_g2), torch.randn(8, 2, 1, generator=_g2) * 3.0
register(
    Exercise(
        "value_loss",
        value_loss,
        (
            Case((_T([1.0, 2.0]), _T([0.0, 4.0]), 1.0), "two values, coefficient 1"),
            Case((_V, _VT, 0.5), "8 frames x 2 robots, coefficient 0.5"),
        ),
        where="the value loss of the key equations: a mean over every entry, scaled by c_V",
        hint="critic_coeff * ((value - value_target) ** 2).mean(): no 1/2, no sum",
    )
)
register(
    Exercise(
        "entropy_loss",
        entropy_loss,
        (
            Case((0.5, 0.01), "scale 0.5, coefficient 0.01"),
            Case((2.0, 0.1), "scale 2 (squashed hard against the bounds), coefficient 0.1"),
        ),
        atol=1e-5,
        where="the entropy line of the key equations: TanhNormal has no closed-form entropy; the estimate is "
        "minus the log-probability of one fresh draw; the outputs compared are (the loss, its gradient "
        "with respect to the location)",
        hint="a = dist.rsample() (one draw, with its gradient), then -entropy_coeff * (-dist.log_prob(a)).mean()",
        run=try_entropy,
    )
)
register(
    Exercise(
        "make_buffer",
        make_buffer,
        (Case((8, 4), "8 frames, minibatches of 4"), Case((12, 3), "12 frames, minibatches of 3")),
        where="what the buffer holds (one batch: the storage's size) and how it samples (each frame once per "
        "epoch); the outputs compared are (the minibatches' sizes, the frames of one epoch, sorted)",
        hint="ReplayBuffer(storage=LazyTensorStorage(frames_per_batch), sampler=SamplerWithoutReplacement(), "
        "batch_size=minibatch_size)",
        run=try_buffer,
    )
)
register(
    Exercise(
        "make_collector",
        make_collector,
        (Case((4, 12), "batches of 4 frames, 12 in all"), Case((6, 6), "a single batch")),
        atol=1e-5,
        where="Collector's frames_per_batch, total_frames and exploration_type; the outputs compared are (the "
        "number of batches, their shapes [worlds, steps], the first batch's actions)",
        hint="Collector(env, policy, frames_per_batch=..., total_frames=..., device='cpu', storing_device='cpu', "
        "exploration_type=ExplorationType.RANDOM, auto_register_policy_transforms=False)",
        run=try_collector,
    )
)
register(
    Exercise(
        "learn",
        learn,
        (
            Case((2, 2, 0.5), "2 epochs of 2 minibatches, gradient norm clipped to 0.5"),
            Case((3, 4, 0.05), "3 epochs of 4 minibatches, a tight clip"),
        ),
        atol=1e-5,
        where="steps 2 to 6 of the pipeline, in that order: the flags, the advantages once per batch, the "
        "buffer, the epochs (backward, clip, step, zero_grad), the collector; the outputs compared are (the "
        "actor's weights, the critic's weights, the collector's weight updates, the mean diagnostics)",
        hint="expand the three flags with expand_flags; loss.value_estimator(batch, params=loss.critic_network_params,"
        " target_params=loss.target_critic_network_params) under no_grad, once; buffer.extend(batch.reshape(-1)); "
        "per step: sum the three losses, backward, clip_grad_norm_(loss.parameters(), max_grad_norm), step, "
        "zero_grad; collector.update_policy_weights_() at the end",
        run=try_learn,
    )
)
