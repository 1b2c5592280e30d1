"""Why a policy's mode fails where its samples succeed: each failed episode, by the mode, sorted
into a kind from what the robots saw and did over its last seconds (issue 30's diagnosis; the
kinds are defined in ``mingle/judging/failures.py``). The same unseen episodes are classified
with sampled actions for comparison. Writes ``mingle/results/mode_failures.json``::

    python benchmarks/mode_failures.py runs/learning_per_frame/default/seed100/checkpoints/final.pt
"""

from __future__ import annotations

import argparse

import torch

import mingle
from mingle.judging import ACTIONS, EVAL_SEED, provenance, write_results
from mingle.judging.failures import AHEAD_RAD, NEAR_M, PUSH_MPS, WINDOW_S, classify, tally
from mingle.training.evaluation import rollout_episodes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint")
    parser.add_argument("--episodes", type=int, default=500)
    parser.add_argument("--eval-seed", type=int, default=EVAL_SEED)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--tag", default=None, help="write mode_failures_<tag>.json")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    kwargs = mingle.load_checkpoint(args.checkpoint)["env_kwargs"]
    env = mingle.make_env(num_envs=min(100, args.episodes), seed=args.eval_seed, **kwargs)
    policy = mingle.load_policy(args.checkpoint, env=env)
    scenario = mingle.scenario_of(env)
    result = {
        **provenance(
            "python benchmarks/mode_failures.py "
            + f"{args.checkpoint} --episodes {args.episodes} --eval-seed {args.eval_seed} --threads {args.threads}"
            + (f" --tag {args.tag}" if args.tag else "")
        ),
        "rule": {"window_s": WINDOW_S, "near_m": NEAR_M, "ahead_rad": AHEAD_RAD, "push_mps": PUSH_MPS},
    }
    for actions in ("mode", "sampled"):
        r = rollout_episodes(policy, env, args.episodes, args.eval_seed, deterministic=ACTIONS[actions])
        result[actions] = tally(classify(r, scenario.observation_layout(), scenario.cfg.dt))
        print(actions, result[actions])
    print(f"wrote {write_results('mode_failures' + ('_' + args.tag if args.tag else ''), result)}")


if __name__ == "__main__":
    main()
