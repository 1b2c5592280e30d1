"""Does a change of the kit's structure leave its numbers alone? Records, on this machine, what
the kit computes along every path a refactor can disturb, and compares a later run with the
record bit for bit (one machine, one thread: a move of code must not move a single float).

What it records:

- each shipped team's golden behaviour (``tests/golden.py``: 50 deterministic actions, the early
  rewards and per-episode outcomes under the team's own signal);
- short trainings (6 iterations of 240 frames) of MAPPO, IPPO and a two-stage curriculum on
  ``corridor``, ``doors`` and ``team_corridor`` with the team reward: every logged number of every
  iteration and a checksum of the final weights;
- the evaluation of each short run's final checkpoint on 40 unseen episodes, both ways of acting.

Usage (record before the change, compare after it, on the same machine)::

    python tools/refactor_check.py --record runs/refactor_before.pt
    python tools/refactor_check.py --compare runs/refactor_before.pt
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))

import mingle  # noqa: E402

from golden import TRAINED_UNDER, record  # noqa: E402

TEAMS = ("doors-4", "curriculum-doors-6", "doors-4-original")
TINY = [
    "env.num_envs=4",
    "env.max_steps=60",
    "train.frames=1440",
    "train.frames_per_batch=240",
    "train.minibatch_size=120",
    "train.epochs=2",
    "log.progress=false",
    "log.gif=false",
    "log.tensorboard=false",
]
RUNS = {
    "corridor_mappo": ["env.layout=corridor", "env.n_agents=2", "algo=mappo"],
    "corridor_ippo": ["env.layout=corridor", "env.n_agents=2", "algo=ippo"],
    "doors_mappo": ["env.layout=doors", "env.n_agents=3", "algo=mappo"],
    "team_corridor": ["+experiment=team_corridor", "env.team_reward=true", "env.num_envs=4", "env.max_steps=60"],
    "reverse_curriculum": ["env.layout=corridor", "env.n_agents=2", "curriculum=reverse_gentle"],
}
EPISODES = 40
WALL_CLOCK = {"seconds", "collect_fps", "train_fps"}  # the only logged numbers that may move


def short_run(name: str, overrides: list[str], folder: Path) -> dict:
    """Every logged number of a short training, its weights' checksum and its evaluation."""
    torch.set_num_threads(1)
    cfg = mingle.config([*overrides, *TINY, "seed=7", f"log.dir={folder}", f"log.name={name}"])
    result = mingle.train(cfg)
    rows = [{k: float(v) for k, v in row.items() if k not in WALL_CLOCK} for row in result.history]
    final = Path(result.run_dir) / "checkpoints" / "final.pt"
    weights = mingle.load_checkpoint(final)["actor"]
    checksum = sum(float(t.double().sum()) for t in weights.values() if torch.is_tensor(t))
    # through the public front door only, so the record does not depend on where the harness lives
    env = mingle.make_env(num_envs=EPISODES, seed=10_000, **mingle.load_checkpoint(final)["env_kwargs"])
    policy = mingle.load_policy(final, env=env)
    evaluation = {
        mode: mingle.evaluate(policy, env, EPISODES, seed=10_000, deterministic=deterministic)
        for mode, deterministic in (("sampled", False), ("mode", True))
    }
    return {"rows": rows, "checksum": checksum, "evaluation": evaluation}


def measure() -> dict:
    """The whole record (about 3 minutes on 2 cores)."""
    out: dict = {"golden": {}, "runs": {}}
    for team in TEAMS:
        out["golden"][team] = record(team, **TRAINED_UNDER[team])
    with tempfile.TemporaryDirectory() as tmp:
        for name, overrides in RUNS.items():
            out["runs"][name] = short_run(name, overrides, Path(tmp))
    return out


def differences(now, then, path: str = "") -> list[str]:
    """Every leaf of ``now`` not bit-for-bit equal to ``then``."""
    if isinstance(then, dict):
        keys = set(now) | set(then) if isinstance(now, dict) else set(then)
        return [
            d
            for k in sorted(keys, key=str)
            for d in differences(now.get(k) if isinstance(now, dict) else None, then.get(k), f"{path}/{k}")
        ]
    if isinstance(then, list):
        if not isinstance(now, list) or len(now) != len(then):
            return [f"{path}: length {len(now) if isinstance(now, list) else None} vs {len(then)}"]
        return [d for i, (a, b) in enumerate(zip(now, then, strict=True)) for d in differences(a, b, f"{path}[{i}]")]
    if torch.is_tensor(then):
        same = torch.is_tensor(now) and now.shape == then.shape and torch.equal(now, then)
        return [] if same else [f"{path}: tensors differ"]
    if isinstance(then, float) and isinstance(now, float) and math.isnan(then) and math.isnan(now):
        return []
    return [] if now == then else [f"{path}: {now!r} now, {then!r} recorded"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--record", type=Path, help="write the record here")
    group.add_argument("--compare", type=Path, help="compare with this record")
    args = parser.parse_args(argv)
    now = measure()
    if args.record:
        args.record.parent.mkdir(parents=True, exist_ok=True)
        torch.save(now, args.record)
        print(f"recorded {len(now['golden'])} teams and {len(now['runs'])} short runs into {args.record}")
        return 0
    diffs = differences(now, torch.load(args.compare, weights_only=False))
    for line in diffs[:40]:
        print(line)
    print("bit for bit equal" if not diffs else f"{len(diffs)} differences")
    return 0 if not diffs else 1


if __name__ == "__main__":
    sys.exit(main())
