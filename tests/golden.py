"""The shipped teams' behaviour, recorded once so that a change of the kit can be checked
against it (to the tolerances in ``tests/test_golden.py``: records travel between CPUs).

``python tests/golden.py NAME ...`` records into ``tests/data/golden.pt``, for each named team
(a shipped checkpoint, or ``doors-4-original``: the team shipped as ``doors-4`` until the
signal was fixed, kept under ``benchmarks/checkpoints/teams/``), on a fixed world (its
options, 8 environments, seed 123, one thread, CPU): the first 50 deterministic actions, each
robot's reward summed over those 50 steps, and per episode the success flag, the contacts begun
and each robot's return under the signal the team was trained with. Success, contacts and
actions depend only on the world and the actor. Record a team once, when it is shipped:
re-recording an old one would only compare the code with itself. (``early_returns`` was added
to the three teams' records on an AMD EPYC at a commit whose actions, success, contacts and
returns matched their Intel Xeon records to the tolerances of ``tests/test_golden.py``.)
"""

from __future__ import annotations

from pathlib import Path

import torch

import mingle

PATH = Path(__file__).parent / "data" / "golden.pt"
SEED, NUM_ENVS, ACTION_STEPS = 123, 8, 50
KEPT = {
    "doors-4-original": Path(__file__).parents[1]
    / "benchmarks/checkpoints/teams/doors-4-original/seed0/stage2/checkpoints/final.pt"
}
# The earlier reward (``progress`` was ``w (d_prev - d)``, now ``distance_progress``)
OLD_SIGNAL = {"reward": {"progress": 0.0, "distance": 0.0, "distance_progress": 10.0}}
TRAINED_UNDER = {"doors-4-original": OLD_SIGNAL, "curriculum-doors-6": OLD_SIGNAL, "doors-4": {}}


def record(name: str, **env_overrides) -> dict[str, torch.Tensor]:
    """Actions [ACTION_STEPS, NUM_ENVS, N, 2] and per-episode outcomes of one team."""
    torch.set_num_threads(1)
    checkpoint = KEPT.get(name, name)
    kwargs = {**mingle.load_checkpoint(checkpoint)["env_kwargs"], **env_overrides}
    env = mingle.make_env(num_envs=NUM_ENVS, seed=SEED, **kwargs)
    policy = mingle.load_policy(checkpoint, env=env)
    episodes = mingle.training.evaluation.rollout_episodes(policy, env, NUM_ENVS, seed=SEED)
    per = mingle.episode_metrics(episodes, dt=mingle.scenario_of(env).cfg.dt)
    contacts = sum(per[k] for k in ("collisions_agent_agent", "collisions_agent_wall", "collisions_agent_obstacle"))
    return {
        "actions": episodes["agents", "action"][:, :ACTION_STEPS].transpose(0, 1).clone(),
        "success": per["success_rate"].clone(),
        "contacts": contacts.clone(),
        "returns": episodes["next", "agents", "reward"].squeeze(-1).sum(1).clone(),
        "early_returns": episodes["next", "agents", "reward"][:, :ACTION_STEPS].squeeze(-1).sum(1).clone(),
    }


if __name__ == "__main__":
    import sys

    data = torch.load(PATH, weights_only=True) if PATH.is_file() else {}
    names = sys.argv[1:]
    if names[:1] == ["--add-early-returns"]:  # a new field for records that still hold (see above)
        for name in names[1:]:
            data[name]["early_returns"] = record(name, **TRAINED_UNDER[name])["early_returns"]
        names = []
    for name in names:
        data[name] = record(name, **TRAINED_UNDER[name])
        print(name, "success", data[name]["success"].tolist(), "contacts", data[name]["contacts"].tolist())
    PATH.parent.mkdir(parents=True, exist_ok=True)
    torch.save(data, PATH)
