"""Command line.

python -m mingle demo --layout doors --n-agents 4 --out runs/demo
    roll out the scripted go-to-goal team, write a GIF and the episode metrics
python -m mingle train env.layout=intersection algo=ippo train.frames=300000 seed=3
    train with Hydra-style overrides of mingle/configs/config.yaml; writes a run folder
python -m mingle train --multirun seed=0,1,2 algo=mappo,ippo
    a sweep through Hydra's launcher (basic: one job after another), one run folder per job
    under runs/sweeps/<time>/<overrides>; a cluster launcher is one more override
python -m mingle train --resume RUN_DIR
    continue an interrupted run from its checkpoints/latest.pt to its train.frames
python -m mingle aggregate runs/sweeps/<time> --by algo.name --metric success_rate --out sweep.png
    mean-and-spread learning curves of every run folder found, grouped by a config key
python -m mingle evaluate CHECKPOINT [env.layout=...] [--episodes 200] [--seed 10000]
    evaluate a checkpoint (a file or a shipped name) with decentralised execution
python -m mingle grade SUBMISSIONS --out grades/grades.csv [--jobs 2] [--timeout 600] [--recheck]
    run every student's notebook and re-check each exercise in a clean process (mingle.grading);
    --recheck only re-checks the answers, without running the notebooks
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import torch

from .training.evaluation import EVAL_SEED  # the package is imported before this module anyway


def _write_json(path: Path, data: dict) -> None:
    """Write atomically: a half-written summary never replaces a good one."""
    from .files import write_text
    from .training.evaluation import json_safe

    write_text(path, json.dumps(json_safe(data), indent=2))  # a NaN metric as null: strict JSON


def demo(args: argparse.Namespace) -> dict:
    from . import go_to_goal, make_env, render_rollout, summarize
    from .adapter import kind_of

    torch.manual_seed(args.seed)
    env = make_env(layout=args.layout, n_agents=args.n_agents, num_envs=args.num_envs, seed=args.seed)
    policy = None if args.policy == "random" else go_to_goal(env)
    out = Path(args.out)
    gif = out / f"{args.layout}-{args.policy}.gif"
    rollout = render_rollout(env, policy=policy, steps=args.steps, path=gif)
    metrics = summarize(rollout, **kind_of(env).metric_options(env))  # the world's own thresholds
    summary = {"layout": args.layout, "n_agents": args.n_agents, "policy": args.policy, "seed": args.seed, **metrics}
    _write_json(out / "metrics.json", summary)
    width = max(len(k) for k in metrics)
    print(f"{args.policy} team on {args.layout!r}, {args.n_agents} robots, {metrics['episodes']:.0f} episodes")
    for key, value in metrics.items():
        print(f"  {key:<{width}}  {value:.3f}")
    print(f"GIF: {gif}\nmetrics: {out / 'metrics.json'}")
    return summary


def multirun(overrides: list[str]) -> None:
    """Hand the sweep to Hydra's own entry point, so its launchers and sweepers all work."""
    import hydra
    from hydra.core.hydra_config import HydraConfig

    from . import train
    from .training import check_config

    @hydra.main(config_path="pkg://mingle.configs", config_name="config", version_base="1.3")
    def job(cfg) -> None:
        cfg.log.dir = HydraConfig.get().runtime.output_dir  # each job's own folder is its run folder
        cfg.log.name = "."
        check_config(cfg)
        train(cfg)

    from hydra.core.global_hydra import GlobalHydra

    GlobalHydra.instance().clear()  # mingle.config() may have initialised it in this process
    argv = sys.argv
    sys.argv = ["mingle", "--multirun", *overrides]
    try:
        job()
    finally:
        sys.argv = argv


def aggregate_command(args: argparse.Namespace) -> None:
    from .judging import aggregate, find_runs, plot_aggregate

    runs = find_runs(*args.folders)
    curves = aggregate(runs, by=args.by, metric=args.metric)
    ax = plot_aggregate(curves, args.metric, band=args.band)
    ax.set_title(f"{args.metric} by {args.by}")
    ax.figure.tight_layout()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    ax.figure.savefig(args.out)
    print(f"{len(runs)} runs in {len(curves)} groups by {args.by}; final {args.metric}:")
    for c in curves:
        spread = f"min {c.low[-1]:.3f}, max {c.high[-1]:.3f}, n={len(c.names)}"
        print(f"  {c.label:<12} {c.mean[-1]:.3f} +- {c.std[-1]:.3f} ({spread})")
    print(f"plot: {args.out}")


def train_command(args: argparse.Namespace) -> None:
    from . import config, train

    sweep = [o for o in args.overrides if o in ("--multirun", "-m")]
    if sweep:
        multirun([o for o in args.overrides if o not in sweep])
        return
    if args.resume is not None:
        if args.overrides:
            raise ValueError(f"--resume takes the run's own configuration; drop the overrides {args.overrides}")
        from . import resume

        result = resume(args.resume)
    else:
        result = train(config(args.overrides))
    last = result.history[-1]
    print(f"run folder: {result.run_dir}\ncheckpoint: {result.checkpoint}")
    reward = last["mean_episode_reward"]
    print(f"{last['frames']:.0f} frames in {last['seconds']:.0f} s, mean episode reward {reward:.3f}")
    collect = sum(h["collect_fps"] for h in result.history) / len(result.history)
    update = sum(h["train_fps"] for h in result.history) / len(result.history)
    print(f"throughput: collection {collect:,.0f} frames/s, update {update:,.0f} frames/s")
    if "success_rate" in last:
        print(f"final success rate {last['success_rate']:.3f}, collision-free {last['collision_free_rate']:.3f}")


def evaluate_command(args: argparse.Namespace) -> dict:
    from omegaconf import OmegaConf

    from . import load_checkpoint, load_policy, make_env, render_rollout
    from .training.evaluation import evaluate_checkpoint

    data = load_checkpoint(args.checkpoint)
    kwargs = dict(data["env_kwargs"])
    if "scenario" in kwargs:
        raise ValueError("evaluate works on Mingle worlds; this checkpoint was trained on a VMAS scenario")
    for item in args.overrides:
        key, _, value = item.partition("=")
        if not key.startswith("env.") or not value:
            raise ValueError(f"overrides must look like env.<option>=<value>, got {item!r}")
        kwargs[key[4:]] = OmegaConf.from_dotlist([f"v={value}"]).v
    actions = "sampled" if args.stochastic else "mode"
    metrics = evaluate_checkpoint(args.checkpoint, args.episodes, args.seed, world=kwargs, actions=(actions,))[actions]
    width = max(len(k) for k in metrics)
    print(f"{args.checkpoint} on {kwargs.get('layout')!r} with {kwargs.get('n_agents')} robots, seed {args.seed}")
    for key, value in metrics.items():
        print(f"  {key:<{width}}  {value:.3f}")
    if args.gif:
        env = make_env(num_envs=1, seed=args.seed, **kwargs)
        render_rollout(env, policy=load_policy(args.checkpoint, env=env), path=args.gif, show_lidar=False)
        print(f"GIF: {args.gif}")
    if args.out:
        _write_json(Path(args.out), {"checkpoint": str(args.checkpoint), "env": kwargs, **metrics})
    return metrics


def grade_command(args: argparse.Namespace) -> None:
    from .grading import GraderUnavailable, KitModified, NotebookRun, grade

    def report(run: NotebookRun) -> None:
        detail = f": {run.detail}" if run.detail else ""
        print(f"  {run.student}/{run.notebook}: {run.outcome} ({run.seconds:.0f} s){detail}")

    started = time.monotonic()
    try:
        grades = grade(
            args.submissions,
            out=args.out,
            jobs=args.jobs,
            timeout=args.timeout,
            memory_mb=args.memory_mb,
            case_timeout=args.case_timeout,
            chapter=args.chapter,
            feedback=args.feedback,
            progress=report,
            run=not args.recheck,
        )
    except (KitModified, GraderUnavailable) as err:  # exit status 1, the reason on stderr
        raise SystemExit(f"grading stopped: {err}") from err
    width = max(len(s) for s in grades.scores)
    print(f"{len(grades.runs)} notebooks of {len(grades.scores)} students in {time.monotonic() - started:.0f} s:")
    for student, (passed, total) in grades.scores.items():
        print(f"  {student:<{width}}  {passed}/{total}")
    print(f"grades: {grades.csv}\nsummary: {grades.summary_csv}\nfeedback: {grades.feedback}/")


def main(argv: list[str] | None = None) -> int:
    from . import list_layouts

    parser = argparse.ArgumentParser(prog="python -m mingle", description="The Mingle teaching kit.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("demo", help="roll out a scripted team, write a GIF and a metrics summary")
    p.add_argument("--layout", default="doors", choices=list_layouts())
    p.add_argument("--n-agents", type=int, default=4)
    p.add_argument("--num-envs", type=int, default=32, help="episodes run side by side for the metrics")
    p.add_argument("--steps", type=int, default=None, help="episode length in steps of 0.1 s (default: the layout's)")
    p.add_argument("--policy", choices=["scripted", "random"], default="scripted")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="runs/demo")
    p = sub.add_parser("train", help="train MAPPO/IPPO; arguments are Hydra-style overrides")
    p.add_argument("overrides", nargs="*", help="e.g. env.layout=intersection algo=ippo seed=3 (--multirun: a sweep)")
    p.add_argument("--resume", metavar="RUN_DIR", default=None, help="continue an interrupted run from its latest.pt")
    p = sub.add_parser("aggregate", help="mean-and-spread curves of many run folders (a sweep)")
    p.add_argument("folders", nargs="+", help="run folders, or folders holding them")
    p.add_argument("--by", default="algo.name", help="config key that groups runs (e.g. algo.name, seed)")
    p.add_argument("--metric", default="success_rate", help="a column of progress.csv")
    p.add_argument("--band", choices=["std", "range"], default="std")
    p.add_argument("--out", default="runs/aggregate.png")
    p = sub.add_parser("evaluate", help="evaluate a checkpoint with decentralised execution")
    p.add_argument("checkpoint", help="a checkpoint file or a shipped name (see mingle.list_pretrained())")
    p.add_argument("overrides", nargs="*", help="world changes, e.g. env.layout=intersection env.lidar_noise_std=0.01")
    p.add_argument("--episodes", type=int, default=200)
    p.add_argument("--seed", type=int, default=EVAL_SEED, help="evaluation seeds start here (keep clear of training)")
    p.add_argument("--gif", default="evaluation.gif", help="where to write a GIF of one episode ('' for none)")
    p.add_argument("--out", default="", help="also write the metrics as JSON here")
    p.add_argument("--stochastic", action="store_true", help="sample actions instead of taking the mode")
    p = sub.add_parser("student-copies", help="write the chapters with their solutions removed")
    p.add_argument("outdir")
    p.add_argument("--source", default="notebooks", help="folder of the instructor's .ipynb files")
    p.add_argument(
        "--answers",
        choices=["fold", "cut"],
        default="fold",
        help="prose answers of unchecked exercises: fold (closed self-check toggles) or cut (default: fold)",
    )
    p = sub.add_parser("grade", help="grade students' notebooks: run each, re-check every exercise in a clean process")
    p.add_argument("submissions", help="a folder with one subfolder or .ipynb file per student (never written to)")
    p.add_argument("--out", default="grades.csv", help="the grades CSV; <stem>_summary.csv goes beside it")
    p.add_argument("--jobs", type=int, default=1, help="notebooks graded at the same time")
    p.add_argument("--timeout", type=float, default=600.0, help="seconds for one notebook's run (fast mode)")
    p.add_argument("--memory-mb", type=int, default=6144, help="address-space limit of each kernel and check (MB)")
    p.add_argument("--case-timeout", type=float, default=10.0, help="seconds for one call of a student's function")
    p.add_argument("--chapter", type=int, default=None, help="the notebooks' chapter (default: from the file names)")
    p.add_argument("--feedback", default=None, help="folder for <student>.md (default: feedback/ beside --out)")
    p.add_argument(
        "--recheck", action="store_true", help="re-check the answers as handed in, without running the notebooks"
    )
    args, extra = parser.parse_known_args(argv)
    if extra and args.command != "train":  # only train passes options on (Hydra's --multirun)
        parser.error(f"unrecognized arguments: {' '.join(extra)}")
    if args.command == "train":
        args.overrides = [*extra, *args.overrides]
    try:
        if args.command == "demo":
            demo(args)
        elif args.command == "student-copies":
            from .students import write_student_copies

            for path in write_student_copies(args.source, args.outdir, answers=args.answers):
                print(path)
        elif args.command == "train":
            train_command(args)
        elif args.command == "aggregate":
            aggregate_command(args)
        elif args.command == "grade":
            grade_command(args)
        else:
            evaluate_command(args)
    except ValueError as err:
        if args.command == "grade":
            parser.error(str(err))
        # one line naming the option, the value and what it allows; no usage, no traceback
        message = " ".join(str(err).split())
        print(f"python -m mingle {args.command}: error: {message}", file=sys.stderr)
        raise SystemExit(2) from None
    return 0


if __name__ == "__main__":
    sys.exit(main())
