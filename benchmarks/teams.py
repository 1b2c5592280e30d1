"""The shipped teams' recipes, one command each: train a seed, or write a team's card.

The recipes (chains of runs, each continuing the last one's checkpoint) are declared in
``mingle/judging/teams.py``.

    python benchmarks/teams.py train doors-4 --seed 1        # benchmarks/checkpoints/teams/doors-4/seed1/<step>
    python benchmarks/teams.py card doors-4 --seeds 0 1 2    # 600 unseen episodes per seed
    python benchmarks/teams.py candidate curriculum-doors-6-fixed --against curriculum-doors-6 --seeds 0

``train`` skips the steps whose run has finished (``checkpoints/final.pt``) and resumes an
interrupted one from its ``checkpoints/latest.pt`` (``mingle.resume``), so an interrupted
recipe loses at most the iterations since that step's last checkpoint.
``card`` evaluates the shipped team on ``--episodes`` episodes with seeds training never used
(10,000 onwards; sampled actions and the mode; success with its 95% Wilson interval) and each
listed recipe seed's final policy on the same episodes, and writes the seed-to-seed spread
(mean, standard deviation and t-interval over seeds) into ``mingle/pretrained/<team>.json``.
Seed 0 of a recipe is the shipped team itself unless ``<runs>/<team>/seed0`` exists.
``candidate`` judges a recipe that is not shipped on the episodes of a shipped team's card and
compares its seeds with the card's recipe seeds (``mingle/results/<recipe>.json``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import torch

from mingle.judging import EVAL_SEED, command_line
from mingle.judging.teams import RECIPES, candidate, card, train


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("what", choices=["train", "card", "candidate"])
    parser.add_argument("team", choices=list(RECIPES))
    parser.add_argument("--seed", type=int, default=0, help="train: the recipe's seed")
    parser.add_argument("--until", default=None, help="train: stop after this step (default: the last)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2], help="card: the recipe seeds judged")
    parser.add_argument(
        "--episodes", type=int, default=600, help="card: >= 500; 600 keeps the Wilson half-width <= 0.04"
    )
    parser.add_argument("--eval-seed", type=int, default=EVAL_SEED)
    parser.add_argument("--against", default="doors-4", help="candidate: the shipped team whose card it is judged by")
    parser.add_argument(
        "--conditions", default="not stated", help="candidate: what else ran while its seeds trained (for wall times)"
    )
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--runs", type=Path, default=Path("benchmarks/checkpoints/teams"))
    args = parser.parse_args(argv)
    torch.set_num_threads(args.threads)
    if args.what == "train":
        print(train(args.team, args.seed, args.runs, args.until))
    elif args.what == "candidate":
        # --conditions describes how the seeds ran; it is recorded on its own, not as part of the command
        command = command_line("benchmarks/teams.py", argv, drop=("--conditions",))
        candidate(args.team, args.against, args.seeds, args.runs, command, args.conditions)
    else:
        if args.episodes < 500:
            parser.error(f"--episodes must be >= 500 for a card, got {args.episodes}")
        command = command_line("benchmarks/teams.py", argv)
        card(args.team, args.seeds, args.runs, args.episodes, args.eval_seed, command)


if __name__ == "__main__":
    main()
