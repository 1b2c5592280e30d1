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

import torch
from tensordict.nn import InteractionType, NormalParamExtractor, TensorDictModule
from torch import Tensor, nn
from torchrl.envs import EnvBase
from torchrl.modules import MLP, MultiAgentMLP, ProbabilisticActor, TanhNormal

OBS_KEY = ("agents", "observation")
ACTION_KEY = ("agents", "action")
LOG_PROB_KEY = ("agents", "action_log_prob")
VALUE_KEY = ("agents", "state_value")
STATE_KEY = "state"

ACTIVATIONS = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU}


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


def _mlp(n_in: int, n_out: int, n_agents: int, centralised: bool, share: bool, algo, device) -> MultiAgentMLP:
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
    env: EnvBase, algo, obs_norm: Standardise | None = None, deterministic: bool = False
) -> ProbabilisticActor:
    """The decentralised stochastic policy; ``obs_norm`` standardises its input.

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
        _mlp(obs_dim, 2 * spec.shape[-1], n_agents, False, bool(algo.share_actor), algo, device),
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
    """Value of each robot from its own observation and a pooled summary of the team's.

    ``V_i = head([o_i, e_i, mean_j e_j, max_j e_j])`` with ``e_j = encoder(o_j)``: the
    Deep Sets form. Its weights do not depend on the number of robots, so one critic
    serves a team of 2 and, after a curriculum promotion, a team of 6. The global
    ``"state"`` vector cannot: its length grows with robots and obstacles.
    """

    def __init__(self, obs_dim: int, algo, obs_norm: Standardise, device) -> None:
        super().__init__()
        if algo.activation not in ACTIVATIONS:
            raise ValueError(f"algo.activation must be one of {sorted(ACTIVATIONS)}, got {algo.activation!r}")
        act, cells = ACTIVATIONS[algo.activation], int(algo.num_cells)
        self.obs_norm = obs_norm
        self.encoder = MLP(
            in_features=obs_dim, out_features=cells, depth=1, num_cells=cells, activation_class=act, device=device
        )
        self.head = MLP(
            in_features=obs_dim + 3 * cells,
            out_features=1,
            depth=int(algo.depth),
            num_cells=cells,
            activation_class=act,
            device=device,
        )

    def forward(self, obs: Tensor) -> Tensor:
        x = self.obs_norm(obs)
        e = torch.tanh(self.encoder(x))  # [..., N, cells]
        pooled = torch.cat([e.mean(-2), e.amax(-2)], -1).unsqueeze(-2).expand(*e.shape[:-1], -1)
        return self.head(torch.cat([x, e, pooled], -1))


def make_critic(
    env: EnvBase, algo, obs_norm: Standardise | None = None, state_norm: Standardise | None = None
) -> TensorDictModule:
    """The value network writing ``("agents", "state_value")`` [..., n_agents, 1]."""
    obs_dim = env.observation_spec[OBS_KEY].shape[-1]
    n_agents = env.full_action_spec_unbatched[ACTION_KEY].shape[0]
    device = env.device
    share = bool(algo.share_critic)
    obs_norm = (obs_norm if obs_norm is not None else Standardise.identity(obs_dim, device)).to(device)
    if algo.critic == "local":
        net = nn.Sequential(obs_norm, _mlp(obs_dim, 1, n_agents, False, share, algo, device))
        return TensorDictModule(net, in_keys=[OBS_KEY], out_keys=[VALUE_KEY])
    if algo.critic != "centralised":
        raise ValueError(f"algo.critic must be 'centralised' or 'local', got {algo.critic!r}")
    if algo.critic_input == "pooled":
        return TensorDictModule(PooledCritic(obs_dim, algo, obs_norm, device), in_keys=[OBS_KEY], out_keys=[VALUE_KEY])
    if algo.critic_input == "observations":
        net = nn.Sequential(obs_norm, _mlp(obs_dim, 1, n_agents, True, share, algo, device))
        return TensorDictModule(net, in_keys=[OBS_KEY], out_keys=[VALUE_KEY])
    if algo.critic_input != "state":
        raise ValueError(f"algo.critic_input must be 'state', 'observations' or 'pooled', got {algo.critic_input!r}")
    if STATE_KEY not in env.observation_spec.keys():
        raise ValueError("algo.critic_input='state' needs an env with a global 'state'; use 'observations'")
    state_dim = env.observation_spec[STATE_KEY].shape[-1]
    state_norm = (state_norm if state_norm is not None else Standardise.identity(state_dim, device)).to(device)
    mlp = _mlp(obs_dim + state_dim, 1, n_agents, False, share, algo, device)
    return TensorDictModule(StateCritic(mlp, obs_norm, state_norm), in_keys=[OBS_KEY, STATE_KEY], out_keys=[VALUE_KEY])
