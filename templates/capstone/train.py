"""Train and evaluate the capstone team.

    python train.py                                   # config.yaml as it is
    python train.py seed=1                            # any Hydra override on top of it
    python train.py seed=1 arm=baseline env.reward.smooth=0

Registers my_layout.yaml, composes config.yaml's overrides with the command line's (later
ones win), trains, then evaluates the final team on seeds training never used and writes
``evaluation.json`` and ``evaluation.gif`` into the run folder.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import yaml

import mingle
from mingle.training import env_kwargs

HERE = Path(__file__).resolve().parent
EVAL_SEED = 10_000  # training uses seeds 0, 1, ...; evaluation starts well clear of them


def overrides() -> list[str]:
    """config.yaml's overrides."""
    return list(yaml.safe_load((HERE / "config.yaml").read_text())["overrides"])


def register() -> mingle.Layout:
    """Make my_layout.yaml's layout, and my_terms.py's import path, known to this process."""
    if str(HERE) not in sys.path:
        sys.path.insert(0, str(HERE))
    return mingle.register_layout(yaml.safe_load((HERE / "my_layout.yaml").read_text()))


def main(argv: list[str], episodes: int = 200) -> dict:
    register()
    cfg = mingle.config([*overrides(), *argv])
    result = mingle.train(cfg)
    kwargs = env_kwargs(cfg)
    env = mingle.make_env(num_envs=min(episodes, 100), seed=EVAL_SEED, **kwargs)
    policy = mingle.load_policy(result.checkpoint, env=env)
    report = {"run": str(result.run_dir), "episodes": episodes, "seed": EVAL_SEED}
    for mode, deterministic in (("mode", True), ("sampled", False)):
        report[mode] = mingle.evaluate(policy, env, n_episodes=episodes, seed=EVAL_SEED, deterministic=deterministic)
    (result.run_dir / "evaluation.json").write_text(json.dumps(report, indent=2))
    one = mingle.make_env(num_envs=1, seed=EVAL_SEED, **kwargs)
    mingle.render_rollout(one, policy=policy, path=result.run_dir / "evaluation.gif", show_lidar=False)
    for mode in ("mode", "sampled"):
        m = report[mode]
        print(f"{mode:>8}: success {m['success_rate']:.3f}, collision-free {m['collision_free_rate']:.3f}")
    print(f"run folder: {result.run_dir}")
    return report


if __name__ == "__main__":
    main(sys.argv[1:])
