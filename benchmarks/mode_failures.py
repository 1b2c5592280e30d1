"""Why a policy's mode fails where its samples succeed: each failed episode, by the mode, sorted
into a kind from what the robots saw and did over its last seconds (issue 30's diagnosis; the
kinds are defined in ``mingle/judging/failures.py``). The same unseen episodes are classified
with sampled actions for comparison. Several checkpoints (e.g. five seeds of one arm) are
classified one by one, kept per run under ``runs`` and added up. Writes
``mingle/results/mode_failures.json``::

    python benchmarks/mode_failures.py runs/learning_per_frame/default/seed100/checkpoints/final.pt
"""

from __future__ import annotations

import argparse

import torch

import mingle
from mingle.judging import ACTIONS, EVAL_SEED, provenance, write_results
from mingle.judging.failures import AHEAD_RAD, NEAR_M, PUSH_MPS, WINDOW_S, classify, combine, tally
from mingle.training.evaluation import rollout_episodes


def judge(checkpoint: str, episodes: int, eval_seed: int) -> dict:
    """One checkpoint's failed episodes by kind, by the mode and sampled."""
    kwargs = mingle.load_checkpoint(checkpoint)["env_kwargs"]
    env = mingle.make_env(num_envs=min(100, episodes), seed=eval_seed, **kwargs)
    policy, scenario = mingle.load_policy(checkpoint, env=env), mingle.scenario_of(env)
    out = {}
    for actions in ("mode", "sampled"):
        r = rollout_episodes(policy, env, episodes, eval_seed, deterministic=ACTIONS[actions])
        out[actions] = tally(classify(r, scenario.observation_layout(), scenario.cfg.dt))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", nargs="+")
    parser.add_argument("--episodes", type=int, default=500)
    parser.add_argument("--eval-seed", type=int, default=EVAL_SEED)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--tag", default=None, help="write mode_failures_<tag>.json")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    result = {
        **provenance(
            "python benchmarks/mode_failures.py "
            + f"{' '.join(args.checkpoint)} --episodes {args.episodes} --eval-seed {args.eval_seed} "
            + f"--threads {args.threads}"
            + (f" --tag {args.tag}" if args.tag else "")
        ),
        "rule": {"window_s": WINDOW_S, "near_m": NEAR_M, "ahead_rad": AHEAD_RAD, "push_mps": PUSH_MPS},
    }
    runs = [{"checkpoint": path, **judge(path, args.episodes, args.eval_seed)} for path in args.checkpoint]
    for actions in ("mode", "sampled"):
        result[actions] = combine([run[actions] for run in runs])
        print(actions, result[actions])
    if len(runs) > 1:
        result["runs"] = runs
    print(f"wrote {write_results('mode_failures' + ('_' + args.tag if args.tag else ''), result)}")


if __name__ == "__main__":
    main()
