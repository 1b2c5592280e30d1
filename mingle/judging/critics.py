"""What a critic can know: how much of the return's variance a centralised and a local critic
explain on the same episodes (chapter 5's "why").

Both critics are fitted fresh, by regression to the discounted return, on half of one batch
of episodes that a trained team played; both are then scored on the other half. The batch,
the targets and the fitting budget are the same for both, so the only difference is the input:
the global state (MAPPO's critic) against the robot's own observation (IPPO's). The share of
the return's variance a critic leaves unexplained is the noise left in its advantages.
"""

from __future__ import annotations

from pathlib import Path

import torch
from tensordict import TensorDictBase
from torchrl.envs import EnvBase
from torchrl.envs.utils import ExplorationType, set_exploration_type

from ..env import STATE_KEY, make_env
from ..training.checkpoints import load_checkpoint, load_policy
from ..training.config import config
from ..training.evaluation import EVAL_SEED, horizon_of
from ..training.models import OBS_KEY, VALUE_KEY, input_statistics, make_critic

#: The two critics compared: MAPPO's (the global state) and IPPO's (the robot's observation).
CRITICS = {"centralised": "algo=mappo", "local": "algo=ippo"}


def discounted_returns(reward: torch.Tensor, gamma: float) -> torch.Tensor:
    """Each step's discounted return to the end of the batch, [B, T, ...] -> [B, T, ...].

    >>> discounted_returns(torch.tensor([[1.0, 0.0, 2.0]]), 0.5).tolist()
    [[1.5, 1.0, 2.0]]
    """
    out, running = torch.empty_like(reward), torch.zeros_like(reward[:, 0])
    for t in range(reward.shape[1] - 1, -1, -1):  # backwards over time, vectorised over episodes
        running = reward[:, t] + gamma * running
        out[:, t] = running
    return out


def explained_variance(target: torch.Tensor, prediction: torch.Tensor) -> float:
    """``1 - Var(target - prediction) / Var(target)``: 1 is perfect, 0 is no better than the mean."""
    return float(1.0 - (target - prediction).var() / target.var().clamp_min(1e-12))


def team_batch(checkpoint: str | Path, episodes: int = 200, seed: int = EVAL_SEED) -> TensorDictBase:
    """One whole episode per environment [episodes, T] of the checkpoint's team, acting by sampling,
    with the global state kept (the critics' input) and the discounted return at ``"return"``."""
    saved = load_checkpoint(checkpoint)
    env = make_env(num_envs=episodes, seed=seed, **saved["env_kwargs"])
    policy = load_policy(checkpoint, env=env)
    torch.manual_seed(seed)
    with torch.no_grad(), set_exploration_type(ExplorationType.RANDOM):
        td = env.rollout(horizon_of(env), policy=policy, break_when_any_done=False)
    gamma = float(saved["config"]["train"]["gamma"])
    td["return"] = discounted_returns(td["next", "agents", "reward"], gamma)
    return td


def fit_critic(td: TensorDictBase, env: EnvBase, kind: str, steps: int = 1500, seed: int = 0) -> tuple[float, float]:
    """Fit a fresh ``kind`` critic (a key of :data:`CRITICS`, the kit's default network) for the
    batch's world ``env`` to the return on the batch's first half of episodes; its (train,
    held-out) explained variance."""
    algo = config([CRITICS[kind]]).algo
    torch.manual_seed(seed)
    obs_norm, state_norm = input_statistics(env, seed=seed)
    critic = make_critic(env, algo, obs_norm, state_norm)
    half = td.shape[0] // 2
    train, test = td[:half].reshape(-1), td[half:].reshape(-1)
    optim = torch.optim.Adam(critic.parameters(), lr=1e-3)
    for _ in range(steps):
        mb = train[torch.randint(len(train), (2048,))]
        loss = (critic(mb.select(OBS_KEY, STATE_KEY).clone())[VALUE_KEY] - mb["return"]).pow(2).mean()
        optim.zero_grad()
        loss.backward()
        optim.step()
    with torch.no_grad():
        scores = [
            explained_variance(d["return"], critic(d.select(OBS_KEY, STATE_KEY))[VALUE_KEY]) for d in (train, test)
        ]
    return scores[0], scores[1]


def critic_information(checkpoint: str | Path, episodes: int = 200, steps: int = 1500, seed: int = EVAL_SEED) -> dict:
    """Held-out explained variance of a fresh centralised and a fresh local critic fitted on the
    same batch of the checkpoint's team: ``{"centralised": ev, "local": ev, "gap": c - l, ...}``."""
    env = make_env(num_envs=8, seed=seed, **load_checkpoint(checkpoint)["env_kwargs"])  # shapes, input statistics
    td = team_batch(checkpoint, episodes, seed)
    out: dict = {"episodes": episodes, "fit_steps": steps}
    for kind in CRITICS:
        out[f"{kind}_train"], out[kind] = fit_critic(td, env, kind, steps, seed=0)
    out["gap"] = out["centralised"] - out["local"]
    return out
