"""Train a shipped team (``doors-4``, ``curriculum-doors-6``) and judge it on unseen seeds.

Trains MAPPO with the default configuration and any overrides on this machine, evaluates
the final policy on 200 episodes of the world it ended on, with seeds training never used,
prints frames, wall time and the evaluation table, and with ``--ship`` copies the checkpoint
to ``mingle/pretrained/<name>.pt`` (plus its evaluation card ``<name>.json``).

    python benchmarks/train_doors.py --ship                      # doors-4: 4 robots, doors
    python benchmarks/train_doors.py --name curriculum-doors-6 --ship curriculum=default train.frames=10200000
    python benchmarks/train_doors.py train.init=runs/doors-4/checkpoints/final.pt   # train on
    python benchmarks/train_doors.py --name curriculum-doors-6 --ship --reuse runs/curriculum-doors-6  # judge a run
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

import torch

import mingle
from mingle.judging import EVAL_SEED, evaluate_checkpoint, write_results

PRETRAINED = Path(__file__).resolve().parents[1] / "mingle" / "pretrained"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("overrides", nargs="*", help="config overrides, e.g. train.frames=2000000")
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument(
        "--eval-seed", type=int, default=EVAL_SEED, help="first evaluation seed (training uses cfg.seed)"
    )
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--name", default="doors-4")
    parser.add_argument("--ship", action="store_true", help="copy the checkpoint into mingle/pretrained/")
    parser.add_argument("--reuse", type=Path, help="judge this finished run folder instead of training")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)

    if args.reuse is not None:
        run_dir = args.reuse
        checkpoint = run_dir / "checkpoints" / "final.pt"
        history = mingle.load_checkpoint(checkpoint)["history"]
    else:
        result = mingle.train(mingle.config(["log.name=" + args.name, *args.overrides]))
        run_dir, checkpoint, history = result.run_dir, result.checkpoint, result.history
    kwargs = mingle.load_checkpoint(checkpoint)["env_kwargs"]
    judged = evaluate_checkpoint(checkpoint, args.episodes, args.eval_seed, world=kwargs, actions=("mode", "sampled"))
    metrics, sampled = judged["mode"], judged["sampled"]

    saved = mingle.load_checkpoint(checkpoint)
    frames, seconds = saved["frames_total"], saved["seconds_total"]
    print(f"\ntrained {frames:,.0f} frames in {seconds:.0f} s ({frames / seconds:.0f} frames/s), earlier runs included")
    collect = sum(h["collect_fps"] for h in history) / len(history)
    update = sum(h["train_fps"] for h in history) / len(history)
    print(f"throughput per iteration: collection {collect:,.0f} frames/s, update {update:,.0f} frames/s")
    print(f"evaluation on {args.episodes} episodes, seeds from {args.eval_seed}:")
    print(f"  {'':<26} {'mode':>8} {'sampled':>8}")
    for key, value in metrics.items():
        print(f"  {key:<26} {value:>8.3f} {sampled[key]:>8.3f}")
    card = {
        "env_kwargs": kwargs,
        "frames": frames,
        "train_seconds": seconds,
        "evaluation": metrics,
        "evaluation_sampled": sampled,
    }
    write_results(Path(run_dir) / "evaluation.json", card, indent=2)
    if args.ship:
        PRETRAINED.mkdir(exist_ok=True)
        shutil.copyfile(checkpoint, PRETRAINED / f"{args.name}.pt")
        write_results(PRETRAINED / f"{args.name}.json", card, indent=2)
        print(f"shipped as {PRETRAINED / (args.name + '.pt')}")


if __name__ == "__main__":
    main()
