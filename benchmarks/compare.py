"""Compare training recipes ("arms"): several seeds each, equal frames, judged on unseen episodes.

For each arm and seed it trains ``mingle.config([*overrides, seed=s, train.frames=F, ...])``
into ``runs/<name>/<arm>/seed<s>``, or reuses that run when its ``checkpoints/final.pt``
exists (a rerun skips finished seeds; an unfinished one is deleted and trained again from the
start, since ``latest.pt`` holds neither the optimiser state nor the history). Each final
policy is then evaluated on ``episodes`` episodes whose seeds (``eval_seed`` onwards) training
never used, with actions sampled from the policy and with its mode. The results go to
``mingle/results/<name>.json``: per seed, per arm (the mean over seeds with a t-interval, the
seed standard deviation, and the Wilson interval of all episodes pooled) and the difference
between two arms with Welch's interval and the difference those seeds could detect at all.
A plot goes to ``benchmarks/results/<name>.png``. A benchmark script is a few lines::

    from compare import cli

    ARMS = {"mappo": ["algo=mappo"], "ippo": ["algo=ippo"]}
    cli("mappo_vs_ippo", ARMS, compare=("mappo", "ippo"), seeds=5, frames=3_000_000)

and runs as ``python benchmarks/mappo_vs_ippo.py --seeds 5 --frames 3000000 --episodes 500``
(``--eval-only`` to evaluate existing runs again without training).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import shlex
import shutil
import statistics
import subprocess
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import torch
from omegaconf import OmegaConf

import mingle
from mingle.training.comparison import METRICS, comparison_summary, plot_comparison
from mingle.training.sweeps import read_run

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "mingle" / "results"  # read by mingle.benchmark_results
PLOTS = ROOT / "benchmarks" / "results"
ACTIONS = {"sampled": False, "mode": True}  # name -> evaluate(deterministic=...)
CONFIDENCE, POWER, ALPHA = 0.95, 0.8, 0.05


def run_dir(runs: str | Path, name: str, arm: str, seed: int) -> Path:
    """The run folder of one arm and seed: ``<runs>/<name>/<arm>/seed<seed>``."""
    return Path(runs) / name / arm / f"seed{seed}"


def run_overrides(overrides: Sequence[str], seed: int, frames: int, runs: str | Path, name: str, arm: str) -> list[str]:
    """The arm's overrides plus the seed, the frame budget and the run folder (no GIF)."""
    folder = run_dir(runs, name, arm, seed)
    where = [f"log.dir={folder.parent}", f"log.name={folder.name}", "log.gif=false"]
    return [*overrides, f"seed={seed}", f"train.frames={frames}", *where]


def _flat(tree: dict, prefix: str = "") -> dict[str, object]:
    out = {}
    for key, value in tree.items():
        if isinstance(value, dict) and value:
            out.update(_flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def check_run(folder: Path, overrides: Sequence[str]) -> None:
    """Raise ``ValueError`` if the finished run in ``folder`` was configured otherwise than
    ``overrides`` ask. Ignored: ``log.*`` (where and what it logged, not how it trained) and keys
    in only one of the two configurations (e.g. an option added to the kit since)."""
    wanted = _flat(OmegaConf.to_container(mingle.config(overrides), resolve=True))
    found = _flat(OmegaConf.to_container(OmegaConf.load(folder / "config.yaml"), resolve=True))
    shared = sorted(k for k in wanted.keys() & found.keys() if not k.startswith("log."))
    differ = [f"{k}: {found[k]!r} there, {wanted[k]!r} here" for k in shared if wanted[k] != found[k]]
    if differ:
        raise ValueError(f"{folder} was trained with another configuration ({'; '.join(differ)}): delete it or rename")


def train_seed(
    name: str, arm: str, overrides: Sequence[str], seed: int, frames: int, runs: str | Path = "runs"
) -> tuple[Path, bool]:
    """Train one arm and seed unless its run has finished, resuming an interrupted one:
    ``(final checkpoint, whether trained)``."""
    args = run_overrides(overrides, seed, frames, runs, name, arm)
    folder = run_dir(runs, name, arm, seed)
    return folder / "checkpoints" / "final.pt", train_run(folder, args)


def train_run(folder: Path, overrides: Sequence[str]) -> bool:
    """Make ``folder`` a finished run of ``overrides`` (which must point ``log.*`` at it):
    nothing when it has finished (after checking its configuration), :func:`mingle.resume` when
    its ``latest.pt`` holds a training state, else a fresh run. Whether it trained."""
    final = folder / "checkpoints" / "final.pt"
    if final.is_file():
        check_run(folder, overrides)
        return False
    latest = folder / "checkpoints" / "latest.pt"
    if latest.is_file() and "resume" in mingle.load_checkpoint(latest):
        check_run(folder, overrides)
        print(f"{folder}: resuming from {latest}", flush=True)
        mingle.resume(folder)
        return True
    if folder.exists():  # unfinished without a training state (an older kit's): start afresh
        shutil.rmtree(folder)
    mingle.train(mingle.config(list(overrides)))
    return True


def evaluate_checkpoint(
    checkpoint: str | Path,
    episodes: int = 500,
    eval_seed: int = 10_000,
    num_envs: int = 100,
    world: dict | None = None,
) -> dict[str, dict[str, float]]:
    """:func:`mingle.evaluate`'s metrics of a checkpoint's policy, for each way of acting
    (``"sampled"``, ``"mode"``), on ``episodes`` episodes from ``eval_seed`` on: in ``world``
    (``make_env`` options) or, by default, in the world the checkpoint last trained in."""
    kwargs = world if world is not None else mingle.load_checkpoint(checkpoint)["env_kwargs"]
    env = mingle.make_env(num_envs=min(num_envs, episodes), seed=eval_seed, **kwargs)
    policy = mingle.load_policy(checkpoint, env=env)
    out = {}
    for actions, deterministic in ACTIONS.items():
        out[actions] = mingle.evaluate(policy, env, episodes, seed=eval_seed, deterministic=deterministic)
    return out


def _spread(values: list[float]) -> float | None:
    return statistics.stdev(values) if len(values) >= 2 else None


def summarize_arm(records: list[dict], episodes: int, confidence: float = CONFIDENCE) -> dict:
    """Per way of acting and metric: the mean over seeds, its t-interval over seeds and the
    seed standard deviation (``None`` with one seed), and the Wilson interval of every episode
    of every seed pooled (which describes these teams, not the recipe: it is much narrower)."""
    out: dict = {"seeds": len(records)}
    for actions in ACTIONS:
        out[actions] = {}
        for metric in METRICS:
            values = [r["evaluation"][actions][metric] for r in records]
            t = mingle.t_interval(values, confidence) if len(values) >= 2 else None
            successes = sum(round(v * episodes) for v in values)  # each value is a share of `episodes` 0/1 outcomes
            total = episodes * len(values)
            pooled = mingle.wilson_interval(successes, total, confidence)
            out[actions][metric] = {
                "mean": statistics.fmean(values),
                "t_interval": [t.low, t.high] if t else None,
                "seed_std": _spread(values),
                "pooled": {"rate": pooled.mean, "low": pooled.low, "high": pooled.high, "successes": successes},
            }
            out[actions][metric]["pooled"]["episodes"] = total
    return out


def compare_arms(
    name_a: str, a: list[dict], name_b: str, b: list[dict], metric: str = "success_rate", confidence: float = CONFIDENCE
) -> dict:
    """``mean(a) - mean(b)`` of ``metric`` over seeds, per way of acting: Welch's interval, the
    pooled seed standard deviation, and the smallest difference a two-sided Welch test with
    these seeds detects with 80% power at level 0.05 given that spread (``None`` where it cannot
    be computed: fewer than 2 seeds per arm, or no spread at all)."""
    out: dict = {"arms": [name_a, name_b], "metric": metric, "confidence": confidence}
    out |= {"power": POWER, "alpha": ALPHA, "test": "welch"}
    for actions in ACTIONS:
        x = [r["evaluation"][actions][metric] for r in a]
        y = [r["evaluation"][actions][metric] for r in b]
        n, diff = min(len(x), len(y)), statistics.fmean(x) - statistics.fmean(y)
        row: dict = {"difference": diff, "welch_interval": None, "seed_std": None, "seeds_per_arm": n}
        row["detectable_difference"] = None
        if n < 2:
            row["statement"] = f"{n} seed(s) per arm: no interval and no power without a seed-to-seed spread"
            out[actions] = row
            continue
        w = mingle.welch_interval(x, y, confidence)
        sigma = math.sqrt(
            ((len(x) - 1) * statistics.variance(x) + (len(y) - 1) * statistics.variance(y)) / (len(x) + len(y) - 2)
        )
        row |= {"welch_interval": [w.low, w.high], "seed_std": sigma}
        observed = f"observed {name_a} - {name_b} = {diff:+.3f} [{w.low:+.3f}, {w.high:+.3f}] ({confidence:.0%} Welch)"
        if sigma == 0:
            row["statement"] = f"{observed}; no seed-to-seed spread at all, so no power to state"
        else:
            detectable = mingle.detectable_difference(sigma, n, POWER, ALPHA, test="welch")
            row["detectable_difference"] = detectable
            row["statement"] = (
                f"with {n} seeds per arm and seed spread {sigma:.3f}, a difference in {metric} of {detectable:.3f} "
                f"is detected with {POWER:.0%} power (two-sided Welch t test, alpha {ALPHA}); {observed}"
            )
        out[actions] = row
    return out


def results_header(command: str, frames_per_run: int, episodes: int, eval_seed: int, **more) -> dict:
    """The fields every results file opens with (the issue's results format): the command that
    reproduces it, the commit and machine, the frames per run and the judging episodes, then
    ``more`` (e.g. ``conditions``), and an empty ``"arms"`` for the caller to fill."""
    return {
        "command": command,
        "commit": git_commit(),
        "frames_per_run": frames_per_run,
        "machine": machine(),
        "threads": torch.get_num_threads(),
        "episodes": episodes,
        "eval_seed": eval_seed,
        "confidence": CONFIDENCE,
        **more,
        "arms": {},
    }


def command_line(script: str, argv: list[str] | None = None, drop: tuple[str, ...] = ()) -> str:
    """The shell command that reran ``script`` with ``argv`` (default ``sys.argv[1:]``), quoted so it
    can be pasted back, without the options in ``drop`` (``--name value`` pairs that describe a run
    rather than reproduce it).

    >>> command_line("benchmarks/teams.py", ["card", "x", "--conditions", "two runs at once"], ("--conditions",))
    'python benchmarks/teams.py card x'
    >>> command_line("benchmarks/teams.py", ["candidate", "x", "--conditions", "two runs at once"])
    "python benchmarks/teams.py candidate x --conditions 'two runs at once'"
    """
    args = list(sys.argv[1:] if argv is None else argv)
    kept = []
    while args:
        arg = args.pop(0)
        name = arg.split("=", 1)[0]
        if name in drop:
            if "=" not in arg and args:
                args.pop(0)
            continue
        kept.append(arg)
    return shlex.join(["python", script, *kept])


def git_commit() -> str:
    """``git rev-parse HEAD`` of the kit, with ``-dirty`` when tracked files other than the
    committed run folders (``benchmarks/checkpoints``, which a training in progress rewrites)
    differ from it."""
    status = ["git", "status", "--porcelain", "-uno", "--", ".", ":!benchmarks/checkpoints"]
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=True)
        dirty = subprocess.run(status, cwd=ROOT, capture_output=True, text=True)
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")


def machine() -> str:
    """The CPU model, its logical cores, the OS and the Python and torch versions."""
    model = platform.processor() or platform.machine()
    try:
        lines = Path("/proc/cpuinfo").read_text().splitlines()
        model = next(line.split(":", 1)[1].strip() for line in lines if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return (
        f"{model}, {os.cpu_count()} logical cores, {platform.system()} {platform.machine()}, "
        f"Python {platform.python_version()}, torch {torch.__version__}"
    )


def _finite(tree):
    """``tree`` with every nan or infinity replaced by ``None`` (valid JSON)."""
    if isinstance(tree, dict):
        return {k: _finite(v) for k, v in tree.items()}
    if isinstance(tree, (list, tuple)):
        return [_finite(v) for v in tree]
    if isinstance(tree, float) and not math.isfinite(tree):
        return None
    return tree


def run_comparison(
    name: str,
    arms: dict[str, list[str]],
    seeds: int | Sequence[int],
    frames: int,
    *,
    episodes: int = 500,
    eval_seed: int = 10_000,
    compare: tuple[str, str] | None = None,
    eval_only: bool = False,
    threads: int | None = None,
    runs: str | Path = "runs",
    results_dir: str | Path | None = None,
    plots_dir: str | Path | None = None,
    command: str = "",
    judge_in: Sequence[str] | None = None,
    conditions: str = "not stated",
    finish: Callable[[dict, Path], None] | None = None,
) -> dict:
    """Train (or reuse) and evaluate every arm and seed, then write ``<results_dir>/<name>.json``
    and ``<plots_dir>/<name>.png``; returns the results dictionary.

    ``arms``: arm name -> overrides for :func:`mingle.config`. ``seeds``: a count (0, 1, ...)
    or the training seeds themselves, all below ``eval_seed``. ``frames``: per run. ``compare``:
    the two arms whose difference ``comparison`` reports (``None``: the first two arms).
    ``eval_only``: evaluate existing runs, train nothing (a missing one is a ``ValueError``).
    ``command``: what to record as the command that reproduces the file. ``results_dir`` and
    ``plots_dir`` default to ``mingle/results`` and ``benchmarks/results``. ``judge_in``:
    overrides whose world every policy is evaluated in (e.g. a curriculum's last stage, which
    a curriculum arm may not have reached); ``None``: each run's own last world. ``conditions``:
    what else ran on the machine while the seeds trained, which the wall times depend on.
    ``finish(results, plots_dir)``: adds a benchmark's own fields (and plots) before the file is written.
    """
    seeds = list(range(seeds)) if isinstance(seeds, int) else [int(s) for s in seeds]
    if not seeds or len(set(seeds)) != len(seeds) or min(seeds) < 0 or max(seeds) >= eval_seed:
        raise ValueError(f"seeds must be distinct integers in [0, eval_seed = {eval_seed}), got {seeds}")
    if not arms or any(not isinstance(v, (list, tuple)) for v in arms.values()):
        raise ValueError("arms must map each arm's name to a list of overrides, e.g. {'ippo': ['algo=ippo']}")
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"episodes must be a positive integer, got {episodes!r}")
    compare = compare or (tuple(arms)[:2] if len(arms) >= 2 else None)
    if compare is not None and any(a not in arms for a in compare):
        raise ValueError(f"compare must name two of the arms {list(arms)}, got {compare}")
    if threads is not None:
        torch.set_num_threads(threads)

    folders = {arm: [run_dir(runs, name, arm, s) for s in seeds] for arm in arms}
    if eval_only:
        missing = [str(f) for fs in folders.values() for f in fs if not (f / "checkpoints" / "final.pt").is_file()]
        if missing:
            raise ValueError(f"eval_only: no finished run (checkpoints/final.pt) in {missing}")
        for arm, overrides in arms.items():
            for s, folder in zip(seeds, folders[arm], strict=True):
                check_run(folder, run_overrides(overrides, s, frames, runs, name, arm))
    else:
        for s in seeds:  # seeds outer: an interrupted comparison has as many seeds of every arm
            for arm, overrides in arms.items():
                _, trained = train_seed(name, arm, overrides, s, frames, runs)
                print(f"{arm} seed {s}: {'trained' if trained else 'finished run reused'}", flush=True)

    world = None if judge_in is None else mingle.training.env_kwargs(mingle.config(list(judge_in)))
    results = results_header(command, frames, episodes, eval_seed, judged_in=world, conditions=conditions)
    for arm, overrides in arms.items():
        records = []
        for s, folder in zip(seeds, folders[arm], strict=True):
            final = folder / "checkpoints" / "final.pt"
            saved = mingle.load_checkpoint(final)
            evaluation = evaluate_checkpoint(final, episodes, eval_seed, world=world)
            records.append(
                {
                    "seed": s,
                    "frames": int(saved["frames_total"]),
                    "wall_s": float(saved["seconds_total"]),
                    "evaluation": evaluation,
                }
            )
            if (folder / "progress.csv").is_file():  # the run's log, read once for its curve and stages
                run = read_run(folder)
                records[-1]["curve"] = training_curve(run.history)
                if run.transitions:  # a curriculum: when each stage began, in frames
                    records[-1]["stages"] = [{"name": t["name"], "frames": t["frames"]} for t in run.transitions]
            rates = ", ".join(f"{a} {evaluation[a]['success_rate']:.3f}" for a in ACTIONS)
            print(f"{arm} seed {s}: success {rates} on {episodes} episodes", flush=True)
        results["arms"][arm] = {
            "overrides": list(overrides),
            "seeds": records,
            "summary": summarize_arm(records, episodes),
        }
    results["comparison"] = None
    if compare is not None:
        a, b = compare
        results["comparison"] = compare_arms(a, results["arms"][a]["seeds"], b, results["arms"][b]["seeds"])
    plots = Path(plots_dir or PLOTS)
    if finish is not None:
        plots.mkdir(parents=True, exist_ok=True)
        finish(results, plots)
    results = _finite(results)

    out = Path(results_dir or RESULTS) / f"{name}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=1) + "\n")
    plot = plots / f"{name}.png"
    plot_comparison(results, plot)  # the learning curves come from each seed's "curve"
    print_summary(results)
    print(f"wrote {out} and {plot}")
    return results


CURVE = ("frames", "success_rate", "arrival_rate", "collision_free_rate")


def training_curve(history: list[dict]) -> dict[str, list[float]]:
    """A run's learning curve from its ``progress.csv`` rows: per training batch, the frames so far
    and the batch's success, arrival and collision-free rates. These are the training seeds' own
    episodes with sampled actions, so they show how learning went, not how good the policy is."""
    return {key: [float(row[key]) for row in history] for key in CURVE}


def print_summary(results: dict) -> None:
    """The per-arm table and the comparison's statements (:func:`mingle.training.comparison.comparison_summary`)."""
    print("\n" + comparison_summary(results))


def cli(
    name: str,
    arms: dict[str, list[str]],
    *,
    compare: tuple[str, str] | None = None,
    seeds: int = 5,
    frames: int = 3_000_000,
    description: str = "",
    script: str | None = None,
    argv: Sequence[str] | None = None,
    judge_in: Sequence[str] | None = None,
    finish: Callable[[dict, Path], None] | None = None,
) -> dict:
    """A benchmark's command line: ``--seeds N --frames F --episodes E --eval-seed S --threads T
    [--arms A B ...] [--eval-only] [--runs DIR] [--out DIR] [--conditions TEXT] [overrides ...]``
    (overrides go to every arm). ``--out``: where the results file and the plots go instead of
    ``mingle/results`` and ``benchmarks/results``, so a run of your own keeps the kit's results.

    ``seeds`` and ``frames`` are the defaults; ``script`` (default ``<name>.py``) is the file in
    ``benchmarks/`` named in the recorded command, which spells out every option but
    ``--eval-only``, ``--out`` and ``--conditions`` (the file's numbers come from the runs that
    command trains). ``judge_in`` and ``finish``: see :func:`run_comparison`.
    """
    parser = argparse.ArgumentParser(description=description or f"compare {', '.join(arms)}")
    parser.add_argument("--seeds", type=int, default=seeds, help="training seeds per arm: F .. F+N-1")
    parser.add_argument("--first-seed", type=int, default=0, help="F, the first training seed (pilots: >= 100)")
    parser.add_argument("--frames", type=int, default=frames, help="frames per run")
    parser.add_argument("--episodes", type=int, default=500, help="evaluation episodes per seed (>= 200)")
    parser.add_argument("--eval-seed", type=int, default=10_000, help="first evaluation seed")
    parser.add_argument("--threads", type=int, default=2, help="torch threads")
    parser.add_argument("--arms", nargs="+", choices=list(arms), default=list(arms), help="a subset of the arms")
    parser.add_argument("--eval-only", action="store_true", help="evaluate the existing runs, train nothing")
    parser.add_argument("--runs", default="runs", help="where the run folders go (<runs>/<name>/<arm>/seed<s>)")
    parser.add_argument("--out", default=None, help="folder for the results file and plots (default: the kit's)")
    parser.add_argument(
        "--conditions", default="not stated", help="what else ran while the seeds trained (recorded for the wall times)"
    )
    parser.add_argument("overrides", nargs="*", help="extra config overrides for every arm")
    args = parser.parse_args(argv)
    if args.episodes < 200:
        parser.error(f"--episodes must be >= 200 for a results file, got {args.episodes}")
    if args.seeds < 1 or args.frames < 1 or args.first_seed < 0:
        parser.error("--seeds and --frames must be positive, --first-seed >= 0")
    command = f"python benchmarks/{script or name + '.py'} --seeds {args.seeds} --frames {args.frames}"
    if args.first_seed:
        command += f" --first-seed {args.first_seed}"
    command += f" --episodes {args.episodes} --eval-seed {args.eval_seed} --threads {args.threads}"
    if args.arms != list(arms):
        command += " --arms " + " ".join(args.arms)
    if args.runs != "runs":
        command += f" --runs {args.runs}"
    command += "".join(f" '{o}'" if " " in o else f" {o}" for o in args.overrides)
    chosen = {arm: [*arms[arm], *args.overrides] for arm in args.arms}
    if compare is not None and not set(compare) <= set(chosen):
        compare = None
    return run_comparison(
        name,
        chosen,
        list(range(args.first_seed, args.first_seed + args.seeds)),
        args.frames,
        episodes=args.episodes,
        eval_seed=args.eval_seed,
        compare=compare,
        eval_only=args.eval_only,
        threads=args.threads,
        runs=args.runs,
        command=command,
        judge_in=judge_in,
        conditions=args.conditions,
        results_dir=args.out,
        plots_dir=args.out,
        finish=finish,
    )
