"""Actor and critic builders for CTDE, from TorchRL's parts.

* The actor is decentralised: it reads only ``("agents", "observation")`` and outputs a
  ``TanhNormal`` over each robot's ``(v, w)`` bounds (``ProbabilisticActor``).
* The critic is either **local** (IPPO: each robot's own observation) or **centralised**
  (MAPPO): the global ``"state"`` together with the robot's own observation (the MAPPO
  paper's "agent-specific global state"), all robots' observations concatenated, or
  ``pooled``: each robot's observation next to a permutation-invariant summary (mean and
  max of a shared encoding) of every robot's observation. Only ``pooled`` and ``local``
  accept any number of robots, which a curriculum that grows the team needs.
* Parameter sharing is a switch for each (``MultiAgentMLP(share_params=...)``).
"""

from __future__ import annotations

from typing import Protocol

import torch
from tensordict.nn import InteractionType, NormalParamExtractor, TensorDictModule
from torch import Tensor, nn
from torchrl.envs import EnvBase
from torchrl.modules import MLP, MultiAgentMLP, ProbabilisticActor, TanhNormal

from ..adapter import kind_of
from ..env import STATE_KEY
from ..world.vectors import slices, split

OBS_KEY = ("agents", "observation")
ACTION_KEY = ("agents", "action")
LOG_PROB_KEY = ("agents", "action_log_prob")
VALUE_KEY = ("agents", "state_value")

ACTIVATIONS = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU}  # the schema's rule for algo.activation reads it


class NetworkOptions(Protocol):
    """What the networks read of the ``algo`` part: ``cfg.algo`` or its
    :class:`~mingle.training.schema.AlgoConfig` (a plain protocol here, since the schema
    imports this module for :data:`ACTIVATIONS`)."""

    critic: str  # "centralised" or "local"
    critic_input: str  # "state", "observations" or "pooled"
    share_actor: bool
    share_critic: bool
    depth: int  # hidden layers
    num_cells: int  # units per hidden layer
    activation: str  # a key of ACTIVATIONS


class Standardise(nn.Module):
    """``(x - loc) / scale`` with fixed statistics, stored with the weights in checkpoints."""

    def __init__(self, loc: Tensor, scale: Tensor) -> None:
        super().__init__()
        self.register_buffer("loc", loc.clone())
        self.register_buffer("scale", scale.clone())

    def forward(self, x: Tensor) -> Tensor:
        return (x - self.loc) / self.scale

    @classmethod
    def identity(cls, size: int, device: torch.device | str = "cpu") -> Standardise:
        return cls(torch.zeros(size, device=device), torch.ones(size, device=device))

    @classmethod
    def fit(cls, x: Tensor, min_scale: float = 1e-2) -> Standardise:
        """Statistics of samples ``x`` [..., size]; near-constant inputs keep scale ``min_scale``
        so that, say, an always-zero door beacon in a door-free layout is not blown up."""
        flat = x.reshape(-1, x.shape[-1])
        return cls(flat.mean(0), flat.std(0).clamp_min(min_scale))


def input_statistics(env: EnvBase, steps: int = 50, seed: int = 0) -> tuple[Standardise, Standardise | None]:
    """Observation (and global-state) standardisers fitted to a random-action rollout."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        td = env.rollout(steps, break_when_any_done=False)
    obs = Standardise.fit(td["next"][OBS_KEY])
    state = Standardise.fit(td["next", STATE_KEY]) if STATE_KEY in td["next"].keys() else None
    return obs, state


def _mlp(n_in: int, n_out: int, n_agents: int, *, centralised: bool, share: bool, algo, device) -> MultiAgentMLP:
    if algo.activation not in ACTIVATIONS:
        raise ValueError(f"algo.activation must be one of {sorted(ACTIVATIONS)}, got {algo.activation!r}")
    return MultiAgentMLP(
        n_agent_inputs=n_in,
        n_agent_outputs=n_out,
        n_agents=n_agents,
        centralized=centralised,
        share_params=share,
        device=device,
        depth=int(algo.depth),
        num_cells=int(algo.num_cells),
        activation_class=ACTIVATIONS[algo.activation],
    )


def make_actor(
    env: EnvBase, algo: NetworkOptions, obs_norm: Standardise | None = None, deterministic: bool = False
) -> ProbabilisticActor:
    """The decentralised stochastic policy of the ``algo`` part (``cfg.algo``, or its
    :class:`~mingle.training.schema.AlgoConfig`); ``obs_norm`` standardises its input.

    It samples its actions unless ``deterministic`` (then it takes the distribution's mode);
    an exploration type set around a call (``set_exploration_type``) overrides either.
    """
    spec = env.full_action_spec_unbatched[ACTION_KEY]
    obs_dim = env.observation_spec[OBS_KEY].shape[-1]
    n_agents = spec.shape[0]
    device = env.device
    norm = obs_norm if obs_norm is not None else Standardise.identity(obs_dim, device)
    net = nn.Sequential(
        norm.to(device),
        _mlp(
            obs_dim,
            2 * spec.shape[-1],
            n_agents,
            centralised=False,
            share=bool(algo.share_actor),
            algo=algo,
            device=device,
        ),
        NormalParamExtractor(),
    )
    module = TensorDictModule(net, in_keys=[OBS_KEY], out_keys=[("agents", "loc"), ("agents", "scale")])
    return ProbabilisticActor(
        module=module,
        spec=env.full_action_spec_unbatched,
        in_keys=[("agents", "loc"), ("agents", "scale")],
        out_keys=[ACTION_KEY],
        distribution_class=TanhNormal,
        distribution_kwargs={"low": spec.space.low.to(device), "high": spec.space.high.to(device)},
        return_log_prob=True,
        log_prob_key=LOG_PROB_KEY,
        default_interaction_type=InteractionType.DETERMINISTIC if deterministic else InteractionType.RANDOM,
    )


class StateCritic(nn.Module):
    """Value of each robot from the global state joined to the robot's own observation."""

    def __init__(self, mlp: MultiAgentMLP, obs_norm: Standardise, state_norm: Standardise) -> None:
        super().__init__()
        self.mlp, self.obs_norm, self.state_norm = mlp, obs_norm, state_norm

    def forward(self, obs: Tensor, state: Tensor) -> Tensor:
        state = self.state_norm(state).unsqueeze(-2).expand(*obs.shape[:-1], state.shape[-1])
        return self.mlp(torch.cat([self.obs_norm(obs), state], -1))


class PooledCritic(nn.Module):
    """Value of each robot from its own observation and the global state read as sets.

    The state's parts are sets of entities of a kind (robots, doors, barriers, obstacles;
    see ``MingleScenario.state_parts``). Each kind has its own small encoder, applied to
    every entity of that kind, and is pooled by mean and max (Deep Sets), so

    ``V_i = head([o_i, r_i, mean_j r_j, max_j r_j, pool(doors), pool(barriers), pool(obstacles), time_left])``

    with ``r_j`` robot j's encoding. No weight depends on how many entities there are, so
    one critic serves a team of 2 and, after a curriculum promotion, a team of 6 with more
    obstacles. A door entity is its centre (constant, m) and open flag, a barrier its
    centre and offset (m). The encoders are narrow (16 and 8 units) so that the critic
    costs about what the state critic does.
    """

    ROBOT_WIDTH, OTHER_WIDTH = 16, 8
    KINDS = {"door": 3, "barrier": 3, "obstacle": 2}  # numbers per entity as encoded

    def __init__(self, obs_dim: int, parts, algo, obs_norm: Standardise, state_norm: Standardise | None, world, device):
        super().__init__()
        if algo.activation not in ACTIVATIONS:
            raise ValueError(f"algo.activation must be one of {sorted(ACTIVATIONS)}, got {algo.activation!r}")
        act, cells = ACTIVATIONS[algo.activation], int(algo.num_cells)
        self.obs_norm, self.parts = obs_norm, list(parts)
        self.robot_norm = _entity_norm(state_norm, self.parts, "robots", 8, device)
        self.register_buffer("door_centres", world["door_centres"].to(device), persistent=False)
        self.register_buffer("barrier_centres", world["barrier_centres"].to(device), persistent=False)
        self.register_buffer("scale", torch.tensor(world["half_size"], device=device).norm(), persistent=False)
        self.robot = nn.Linear(8, self.ROBOT_WIDTH, device=device)
        self.others = nn.ModuleDict({k: nn.Linear(n, self.OTHER_WIDTH, device=device) for k, n in self.KINDS.items()})
        width = obs_dim + 3 * self.ROBOT_WIDTH + 2 * self.OTHER_WIDTH * len(self.KINDS) + 1
        self.head = MLP(
            in_features=width,
            out_features=1,
            depth=int(algo.depth),
            num_cells=cells,
            activation_class=act,
            device=device,
        )

    @staticmethod
    def _pool(e: Tensor, width: int) -> Tensor:
        """Mean and max over the entity dimension (-2); zeros for an empty set."""
        if e.shape[-2] == 0:
            return e.new_zeros(*e.shape[:-2], 2 * width)
        return torch.cat([e.mean(-2), e.amax(-2)], -1)

    def forward(self, obs: Tensor, state: Tensor) -> Tensor:
        sets = split(self.parts, state)
        r = torch.tanh(self.robot(self.robot_norm(sets["robots"])))  # [..., N, w]
        batch = r.shape[:-2]
        door = torch.cat([self.door_centres.expand(*batch, -1, -1) / self.scale, sets["door_open"]], -1)
        barrier = torch.cat([self.barrier_centres.expand(*batch, -1, -1) / self.scale, sets["barrier_offset"]], -1)
        entities = {"door": door, "barrier": barrier, "obstacle": sets["obstacles"] / self.scale}
        pooled = [self._pool(torch.tanh(self.others[k](x)), self.OTHER_WIDTH) for k, x in entities.items()]
        time_left = sets["time_left"][..., 0] if "time_left" in sets else r.new_zeros(*batch, 1)
        team = torch.cat([self._pool(r, self.ROBOT_WIDTH), *pooled, time_left], -1)
        team = team.unsqueeze(-2).expand(*batch, r.shape[-2], -1)
        return self.head(torch.cat([self.obs_norm(obs), r, team], -1))


def _entity_norm(state_norm: Standardise | None, parts, name: str, size: int, device) -> Standardise:
    """A per-entity standardiser for one part of the state, averaged over its entities, so
    that it fits any number of them."""
    where = slices(parts).get(name)
    if state_norm is None or where is None or where.stop > state_norm.loc.shape[0] or where.stop == where.start:
        return Standardise.identity(size, device)
    loc = state_norm.loc[where].view(-1, size).mean(0)
    scale = state_norm.scale[where].view(-1, size).mean(0)
    return Standardise(loc, scale).to(device)


def make_critic(
    env: EnvBase, algo: NetworkOptions, obs_norm: Standardise | None = None, state_norm: Standardise | None = None
) -> TensorDictModule:
    """The value network of the ``algo`` part (``cfg.algo``, or its
    :class:`~mingle.training.schema.AlgoConfig`), writing ``("agents", "state_value")`` [..., n_agents, 1]."""
    obs_dim = env.observation_spec[OBS_KEY].shape[-1]
    n_agents = env.full_action_spec_unbatched[ACTION_KEY].shape[0]
    device = env.device
    share = bool(algo.share_critic)
    obs_norm = (obs_norm if obs_norm is not None else Standardise.identity(obs_dim, device)).to(device)
    if algo.critic == "local":
        net = nn.Sequential(
            obs_norm, _mlp(obs_dim, 1, n_agents, centralised=False, share=share, algo=algo, device=device)
        )
        return TensorDictModule(net, in_keys=[OBS_KEY], out_keys=[VALUE_KEY])
    if algo.critic != "centralised":
        raise ValueError(f"algo.critic must be 'centralised' or 'local', got {algo.critic!r}")
    if algo.critic_input == "pooled":
        return _pooled_critic(env, algo, obs_dim, obs_norm, state_norm, device)
    if algo.critic_input == "observations":
        net = nn.Sequential(
            obs_norm, _mlp(obs_dim, 1, n_agents, centralised=True, share=share, algo=algo, device=device)
        )
        return TensorDictModule(net, in_keys=[OBS_KEY], out_keys=[VALUE_KEY])
    if algo.critic_input != "state":
        raise ValueError(f"algo.critic_input must be 'state', 'observations' or 'pooled', got {algo.critic_input!r}")
    if STATE_KEY not in env.observation_spec.keys():
        raise ValueError("algo.critic_input='state' needs an env with a global 'state'; use 'observations'")
    state_dim = env.observation_spec[STATE_KEY].shape[-1]
    state_norm = (state_norm if state_norm is not None else Standardise.identity(state_dim, device)).to(device)
    mlp = _mlp(obs_dim + state_dim, 1, n_agents, centralised=False, share=share, algo=algo, device=device)
    return TensorDictModule(StateCritic(mlp, obs_norm, state_norm), in_keys=[OBS_KEY, STATE_KEY], out_keys=[VALUE_KEY])


def _pooled_critic(env: EnvBase, algo, obs_dim: int, obs_norm: Standardise, state_norm, device) -> TensorDictModule:
    sets = kind_of(env).entity_sets(env)  # the world's adapter: the state's parts and its constant entities
    critic = PooledCritic(obs_dim, sets["parts"], algo, obs_norm, state_norm, sets, device)
    return TensorDictModule(critic, in_keys=[OBS_KEY, STATE_KEY], out_keys=[VALUE_KEY])
