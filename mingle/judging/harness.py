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

    from mingle.judging import cli

    ARMS = {"mappo": ["algo=mappo"], "ippo": ["algo=ippo"]}
    cli("mappo_vs_ippo", ARMS, compare=("mappo", "ippo"), seeds=5, frames=3_000_000)

and runs as ``python benchmarks/mappo_vs_ippo.py --seeds 5 --frames 3000000 --episodes 500``
(``--eval-only`` to evaluate existing runs again without training).
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import statistics
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

import torch
from omegaconf import OmegaConf

from ..training import config, env_kwargs, load_checkpoint, resume, train
from ..training.evaluation import ACTIONS, EVAL_SEED, evaluate_checkpoint
from .comparison import compare_arms, comparison_summary, summarize_arm
from .plots import plot_comparison
from .results import ROOT, results_folder, results_header, write_results
from .sweeps import compact, read_run

RESULTS = results_folder()  # read by mingle.judging.benchmark_results
PLOTS = ROOT / "benchmarks" / "results"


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
    wanted = _flat(OmegaConf.to_container(config(overrides), resolve=True))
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
    if latest.is_file() and "resume" in load_checkpoint(latest):
        check_run(folder, overrides)
        print(f"{folder}: resuming from {latest}", flush=True)
        resume(folder)
        return True
    if folder.exists():  # unfinished without a training state (an older kit's): start afresh
        shutil.rmtree(folder)
    train(config(list(overrides)))
    return True


def _seeds(seeds: int | Sequence[int], eval_seed: int) -> list[int]:
    """The training seeds: a count (0, 1, ...) or the seeds themselves, distinct, below ``eval_seed``."""
    seeds = list(range(seeds)) if isinstance(seeds, int) else [int(s) for s in seeds]
    if not seeds or len(set(seeds)) != len(seeds) or min(seeds) < 0 or max(seeds) >= eval_seed:
        raise ValueError(f"seeds must be distinct integers in [0, eval_seed = {eval_seed}), got {seeds}")
    return seeds


def _pair(arms: dict[str, list[str]], episodes: int, compare: tuple[str, str] | None) -> tuple[str, str] | None:
    """Check ``arms`` and ``episodes``; the two arms to compare (default: the first two)."""
    if not arms or any(not isinstance(v, (list, tuple)) for v in arms.values()):
        raise ValueError("arms must map each arm's name to a list of overrides, e.g. {'ippo': ['algo=ippo']}")
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"episodes must be a positive integer, got {episodes!r}")
    compare = compare or (tuple(arms)[:2] if len(arms) >= 2 else None)
    if compare is not None and any(a not in arms for a in compare):
        raise ValueError(f"compare must name two of the arms {list(arms)}, got {compare}")
    return compare


def _train_arms(name: str, arms: dict, seeds: list[int], frames: int, runs: str | Path, eval_only: bool) -> None:
    """Train every arm and seed that has not finished (``eval_only``: check that all have)."""
    if eval_only:
        folders = [(arm, s, run_dir(runs, name, arm, s)) for arm in arms for s in seeds]
        missing = [str(f) for _, _, f in folders if not (f / "checkpoints" / "final.pt").is_file()]
        if missing:
            raise ValueError(f"eval_only: no finished run (checkpoints/final.pt) in {missing}")
        for arm, s, folder in folders:
            check_run(folder, run_overrides(arms[arm], s, frames, runs, name, arm))
        return
    for s in seeds:  # seeds outer: an interrupted comparison has as many seeds of every arm
        for arm, overrides in arms.items():
            _, trained = train_seed(name, arm, overrides, s, frames, runs)
            print(f"{arm} seed {s}: {'trained' if trained else 'finished run reused'}", flush=True)


def judge_seed(folder: Path, seed: int, episodes: int, eval_seed: int, world: dict | None) -> dict:
    """One finished run's record: its seed, frames, wall time (s) and evaluation per way of acting,
    with its learning curve and curriculum stages when its log is there."""
    final = folder / "checkpoints" / "final.pt"
    saved = load_checkpoint(final)
    evaluation = evaluate_checkpoint(final, episodes, eval_seed, world=world)
    record = {"seed": seed, "frames": int(saved["frames_total"]), "wall_s": float(saved["seconds_total"])}
    record["evaluation"] = evaluation
    if (folder / "progress.csv").is_file():  # the run's log, read once for its curve and stages
        run = read_run(folder)
        record["curve"] = training_curve(run.history)
        record["diagnostics"] = update_diagnostics(run.history)
        if run.transitions:  # a curriculum: when each stage began, in frames
            record["stages"] = [{"name": t["name"], "frames": t["frames"]} for t in run.transitions]
    return record


def run_comparison(
    name: str,
    arms: dict[str, list[str]],
    seeds: int | Sequence[int],
    frames: int,
    *,
    episodes: int = 500,
    eval_seed: int = EVAL_SEED,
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
    seeds = _seeds(seeds, eval_seed)
    compare = _pair(arms, episodes, compare)
    if threads is not None:
        torch.set_num_threads(threads)
    _train_arms(name, arms, seeds, frames, runs, eval_only)
    world = None if judge_in is None else env_kwargs(config(list(judge_in)))
    results = results_header(command, frames, episodes, eval_seed, judged_in=world, conditions=conditions)
    for arm, overrides in arms.items():
        records = []
        for s in seeds:
            records.append(judge_seed(run_dir(runs, name, arm, s), s, episodes, eval_seed, world))
            rates = ", ".join(f"{a} {records[-1]['evaluation'][a]['success_rate']:.3f}" for a in ACTIONS)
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
    return _write(name, results, Path(results_dir or RESULTS), Path(plots_dir or PLOTS), finish)


def _write(name: str, results: dict, folder: Path, plots: Path, finish: Callable[[dict, Path], None] | None) -> dict:
    """Let ``finish`` add its fields, then write the results file and the plot and print the summary."""
    if finish is not None:
        plots.mkdir(parents=True, exist_ok=True)
        finish(results, plots)
    out = write_results(folder / f"{name}.json", results)
    results = json.loads(out.read_text())  # as the file holds it: nan as None
    plot = plots / f"{name}.png"
    plot_comparison(results, plot)  # the learning curves come from each seed's "curve"
    print_summary(results)
    print(f"wrote {out} and {plot}")
    return results


def checkpoint_record(arm: str, checkpoint: Path, judge: Callable[[Path], dict], path: Path | None = None) -> dict:
    """One policy's entry in a results file of single runs: its arm, frames, stage changes, ``judge(checkpoint)``
    and, for a run folder ``path``, its learning curve (``None``: a policy as it is)."""
    data = load_checkpoint(checkpoint)
    if path is None:  # a policy as it is
        total = data.get("frames_total", data.get("frames", 0))
        return {"arm": "as is", "frames_total": total, "transitions": [], "evaluation": judge(checkpoint)}
    run = read_run(path)
    before = sum(r["frames"] for r in data.get("lineage", []))  # runs it continued, on record
    out = {"arm": arm, "frames_total": data.get("frames_total", run.history[-1]["frames"]), "frames_before": before}
    return out | {"transitions": run.transitions, "evaluation": judge(checkpoint), "history": compact(run.history)}


def pairs(items: Sequence[str], option: str, keys: Sequence[str] | None = None) -> list[tuple[str, str]]:
    """``KEY=VALUE`` command-line items as pairs; a ``ValueError`` names ``option`` for a malformed
    item or a key outside ``keys``."""
    out = []
    for item in items:
        key, _, value = item.partition("=")
        if not key or not value or (keys is not None and key not in keys):
            allowed = f" with KEY in {list(keys)}" if keys is not None else ""
            raise ValueError(f"{option} takes KEY=VALUE{allowed}, got {item!r}")
        out.append((key, value))
    return out


CURVE = ("frames", "success_rate", "arrival_rate", "collision_free_rate")


def training_curve(history: list[dict]) -> dict[str, list[float]]:
    """A run's learning curve from its ``progress.csv`` rows: per training batch in which an
    episode ended, the frames so far and the batch's success, arrival and collision-free rates.
    These are the training seeds' own episodes with sampled actions, so they show how learning
    went, not how good the policy is. A batch shorter than an episode ends none in some
    iterations; their rates would describe half-run episodes (none has arrived yet), so they are
    left out, which leaves a batch of whole episodes (the default) untouched."""
    ended = [row for row in history if math.isfinite(float(row.get("mean_episode_reward", 0.0)))]
    return {key: [float(row[key]) for row in ended] for key in CURVE}


DIAGNOSTICS = ("kl_approx", "clip_fraction", "explained_variance", "entropy")


def update_diagnostics(history: list[dict]) -> dict[str, float]:
    """The PPO diagnostics the trainer logs (chapter 8's *Reading a run*), each the median over
    the second half of the run's iterations, when learning has settled: how far each update moved
    the policy, how much of the batch the clip held, how well the critic fits, and the entropy."""
    late = history[len(history) // 2 :]
    out = {}
    for key in DIAGNOSTICS:
        values = [float(r[key]) for r in late if key in r and math.isfinite(float(r[key]))]
        if values:
            out[key] = statistics.median(values)
    return out


def print_summary(results: dict) -> None:
    """The per-arm table and the comparison's statements (:func:`mingle.judging.comparison_summary`)."""
    print("\n" + comparison_summary(results))


def _command(args: argparse.Namespace, script: str, arms: list[str]) -> str:
    """The command line that reproduces a results file: every option but the ones that do not change it."""
    command = f"python benchmarks/{script} --seeds {args.seeds} --frames {args.frames}"
    if args.first_seed:
        command += f" --first-seed {args.first_seed}"
    command += f" --episodes {args.episodes} --eval-seed {args.eval_seed} --threads {args.threads}"
    if args.arms != arms:
        command += " --arms " + " ".join(args.arms)
    if args.runs != "runs":
        command += f" --runs {args.runs}"
    command += "".join(f" '{o}'" if " " in o else f" {o}" for o in args.overrides)
    return command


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
    [--arms A B ...] [--eval-only | --train-only] [--runs DIR] [--out DIR] [--conditions TEXT] [overrides ...]``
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
    parser.add_argument("--eval-seed", type=int, default=EVAL_SEED, help="first evaluation seed")
    parser.add_argument("--threads", type=int, default=2, help="torch threads")
    parser.add_argument("--arms", nargs="+", choices=list(arms), default=list(arms), help="a subset of the arms")
    parser.add_argument("--eval-only", action="store_true", help="evaluate the existing runs, train nothing")
    parser.add_argument(
        "--train-only", action="store_true", help="train what has not finished, write no results (a second process)"
    )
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
    command = _command(args, script or name + ".py", list(arms))
    chosen = {arm: [*arms[arm], *args.overrides] for arm in args.arms}
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    if args.train_only:  # another process judges them all later, with --eval-only
        torch.set_num_threads(args.threads)
        _train_arms(name, chosen, _seeds(seeds, args.eval_seed), args.frames, args.runs, eval_only=False)
        return {}
    if compare is not None and not set(compare) <= set(chosen):
        compare = None
    return run_comparison(
        name,
        chosen,
        seeds,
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


def judge_again(
    name: str, arms: dict[str, list[str]], results: dict, judge_in: Sequence[str], runs: str | Path, compare: tuple
) -> dict:
    """The finished runs of ``results`` judged again in the world of ``judge_in`` (same seeds,
    frames and episodes): ``{"judged_in", "arms": {arm: {"seeds", "summary"}}, "comparison"}``."""
    seeds = [r["seed"] for r in next(iter(results["arms"].values()))["seeds"]]
    with tempfile.TemporaryDirectory() as scratch:
        again = run_comparison(
            name,
            arms,
            seeds,
            results["frames_per_run"],
            episodes=results["episodes"],
            eval_seed=results["eval_seed"],
            compare=compare,
            eval_only=True,
            runs=runs,
            results_dir=scratch,
            plots_dir=scratch,
            judge_in=judge_in,
        )
    summaries = {
        a: {"seeds": d["seeds"], "summary": summarize_arm(d["seeds"], results["episodes"])}
        for a, d in again["arms"].items()
    }
    a, b = compare
    pair = compare_arms(a, again["arms"][a]["seeds"], b, again["arms"][b]["seeds"])
    return {"judged_in": again["judged_in"], "arms": summaries, "comparison": pair}
