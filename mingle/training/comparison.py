"""Reading a comparison of training recipes: the plot and the table of a results file that
``benchmarks/compare.py`` wrote (``mingle/results/<name>.json``, see :func:`benchmark_results`)."""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from .sweeps import benchmark_results, read_run, results_folder

METRICS = ("success_rate", "collision_free_rate")  # episode-level 0/1 outcomes: Wilson applies
ACTIONS = ("sampled", "mode")
COLOURS = ("#0072B2", "#E69F00", "#009E73", "#CC79A7", "#D55E00", "#56B4E9", "#000000")  # Okabe-Ito
MARKERS = ("o", "s", "^", "D", "v", "P", "X")


def plot_comparison(results: dict, path: str | Path | None = None, runs: dict[str, list[Path]] | None = None) -> Figure:
    """Per metric a panel of per-seed points (small, hollow) and the mean with its t-interval
    over seeds (large, filled; an arm of one seed gets the Wilson interval of its episodes
    instead), per arm and way of acting; below them, full width, the success rate of the
    training batches against frames, one line per run, read from ``runs`` (arm -> run folders)
    or, without them, from the seeds' ``curve`` records when the file has them. Saved to
    ``path`` when given; returns the figure (a notebook shows it).

    >>> fig = plot_comparison(benchmark_results("time_to_competence"))
    >>> [ax.get_title().split(":")[0] for ax in fig.axes]
    ['success rate', 'collision free rate']
    """

    arms = list(results["arms"])
    curves = _curves(results, runs)
    rows = 1 + (curves is not None)  # the learning curves get a row of their own, full width
    fig = Figure(figsize=(4.2 * len(METRICS), 3.8 * rows), dpi=110)
    for p, metric in enumerate(METRICS):
        ax = fig.add_subplot(rows, len(METRICS), p + 1)
        single = False
        ticks, labels = [], []
        for i, arm in enumerate(arms):
            colour, marker = COLOURS[i % len(COLOURS)], MARKERS[i % len(MARKERS)]
            data = results["arms"][arm]
            for j, actions in enumerate(ACTIONS):
                x = i + (j - 0.5) * 0.4
                values = [r["evaluation"][actions][metric] for r in data["seeds"]]
                jitter = [x + 0.06 * (k - (len(values) - 1) / 2) / max(1, len(values)) for k in range(len(values))]
                ax.scatter(jitter, values, s=18, marker=marker, facecolors="none", edgecolors=colour, alpha=0.8)
                row = data["summary"][actions][metric]
                err = None
                if row["t_interval"] is not None:
                    err = [[row["mean"] - row["t_interval"][0]], [row["t_interval"][1] - row["mean"]]]
                elif len(values) == 1 and "pooled" in row:  # one seed: how well its episodes know it
                    single = True
                    err = [[row["mean"] - row["pooled"]["low"]], [row["pooled"]["high"] - row["mean"]]]
                ax.errorbar([x + 0.12], [row["mean"]], yerr=err, fmt=marker, color=colour, ms=8, capsize=4, mec="k")
                ticks.append(x + 0.06)
                labels.append(f"{arm}\n{actions}")
        ax.set_xticks(ticks, labels, fontsize=8 if max(map(len, arms)) < 9 else 7)  # long names would touch
        ax.set_xlim(-0.6, len(arms) - 0.4)
        ax.set_ylim(-0.05, 1.05)  # every metric is a rate
        level = f"{results.get('confidence', 0.95):.0%}"
        title = f"{metric.replace('_', ' ')}: seeds and mean, {level} t-interval"
        if single:
            title += f"\n(an arm of one seed: {level} Wilson interval over its episodes)"
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3, axis="y")
    if curves is not None:
        ax = fig.add_subplot(rows, 1, rows)
        for i, arm in enumerate(arms):
            for k, (frames, success) in enumerate(curves.get(arm, [])):
                style = ("-", "--", ":", "-.")[i % 4]
                ax.plot(frames, success, style, color=COLOURS[i % len(COLOURS)], lw=1, label=arm if k == 0 else None)
        ax.set_xlabel("frames")
        ax.set_ylim(-0.05, 1.05)
        ax.set_title("success rate of the training batches (sampled)", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    n_seeds = max(len(results["arms"][a]["seeds"]) for a in arms)
    fig.suptitle(
        f"{', '.join(arms)}: {results['frames_per_run']:,} frames per run, up to {n_seeds} seeds, "
        f"{results['episodes']} evaluation episodes each",
        fontsize=10,
    )
    fig.tight_layout()
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path)
    return fig


def _curves(results: dict, runs: dict[str, list[Path]] | None) -> dict[str, list[tuple]] | None:
    """Arm -> (frames, success rate) of each run's training batches: from the run folders when
    given, else from the seeds' ``curve`` records; ``None`` when there are none."""
    if runs is not None:
        return {arm: [read_run(folder).series("success_rate") for folder in folders] for arm, folders in runs.items()}
    found = {
        arm: [(r["curve"]["frames"], r["curve"]["success_rate"]) for r in a["seeds"] if "curve" in r]
        for arm, a in results["arms"].items()
    }
    return found if any(found.values()) else None


def plot_sensing_grid(results: dict, actions: str = "mode", path: str | Path | None = None) -> Figure:
    """A 2 x 2 of trained arms against sensing: success and collision-free rate per arm, judged
    with clean sensing (``results["arms"]``) and noisy sensing (``results["sensed_noisy"]``), as
    the mean over seeds with its t-interval (``benchmarks/noise_training.py`` writes such a file).

    >>> fig = plot_sensing_grid(benchmark_results("noise_training"))
    >>> [ax.get_title() for ax in fig.axes]
    ['success rate (mode)', 'collision free rate (mode)']

    Defined in chapter 9 (robust perception).
    """
    judged = {"clean": results["arms"], "noisy": results["sensed_noisy"]["arms"]}
    arms = list(results["arms"])
    fig = Figure(figsize=(9, 3.4), dpi=110)
    for p, metric in enumerate(METRICS):
        ax = fig.add_subplot(1, len(METRICS), p + 1)
        for k, (sense, data) in enumerate(judged.items()):
            rows = [data[a]["summary"][actions][metric] for a in arms]
            means = [r["mean"] for r in rows]
            err = [[r["mean"] - r["t_interval"][0] for r in rows], [r["t_interval"][1] - r["mean"] for r in rows]]
            xs = [i + (k - 0.5) * 0.4 for i in range(len(arms))]
            ax.bar(xs, means, 0.4, yerr=err, capsize=3, color=COLOURS[k], hatch=("", "//")[k], label=f"sensed {sense}")
        ax.set_xticks(range(len(arms)), [f"trained {a}" for a in arms])
        ax.set_ylim(0, 1.05)
        ax.set_title(f"{metric.replace('_', ' ')} ({actions})")
        ax.grid(axis="y", alpha=0.3)
    fig.axes[0].legend(loc="upper right", fontsize=8)
    n_seeds = len(results["arms"][arms[0]]["seeds"])
    fig.suptitle(
        f"{n_seeds} seeds per arm, {results['episodes']} episodes each; bars: mean, 95% t-interval", fontsize=9
    )
    fig.tight_layout()
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path)
    return fig


def comparison_summary(results: dict) -> str:
    """The per-arm table (mean over seeds and its t-interval, per way of acting) and the
    comparison's statements, as text.

    >>> print(comparison_summary(benchmark_results("mappo_vs_ippo")).splitlines()[1].split()[:2])
    ['mappo', 'sampled']
    """
    lines = [f"{results['frames_per_run']:,} frames per run, {results['episodes']} evaluation episodes per seed"]
    for arm, data in results["arms"].items():
        for actions in ACTIONS:
            cells = []
            for metric in METRICS:
                row = data["summary"][actions][metric]
                interval = "" if row["t_interval"] is None else " [{:.3f}, {:.3f}]".format(*row["t_interval"])
                cells.append(f"{metric} {row['mean']:.3f}{interval}")
            lines.append(f"  {arm:<10} {actions:<8} " + "   ".join(cells))
    if results["comparison"]:
        for actions in ACTIONS:
            lines.append(f"  {actions}: {results['comparison'][actions]['statement']}")
    return "\n".join(lines)


def compute_rows(names: list[str] | None = None) -> list[dict]:
    """What each shipped comparison cost: per results file (``mingle/results/<name>.json`` in
    the format of ``benchmarks/compare.py``) and arm, the seeds, the frames per run and the
    wall minutes per run (fewest and most over seeds), with the machine and the command.
    ``names``: which files (default: every comparison shipped)."""
    if names is None:
        names = sorted(p.stem for p in results_folder().glob("*.json"))
    rows = []
    for name in names:
        results = benchmark_results(name)
        if not isinstance(results.get("arms"), dict) or "frames_per_run" not in results:
            continue  # not a comparison (e.g. a speed measurement)
        for arm, data in results["arms"].items():
            minutes = [s["wall_s"] / 60 for s in data["seeds"]]
            rows.append(
                {
                    "comparison": name,
                    "arm": arm,
                    "seeds": len(minutes),
                    "frames_per_run": results["frames_per_run"],
                    "minutes_min": min(minutes),
                    "minutes_max": max(minutes),
                    "machine": results.get("machine", ""),
                    "threads": results.get("threads"),
                    "command": results.get("command", ""),
                    "conditions": results.get("conditions", ""),
                }
            )
    return rows


def compute_table(names: list[str] | None = None) -> str:
    """:func:`compute_rows` as a Markdown table (minutes per run on the machine each file names).

    >>> print(compute_table(["time_to_competence"]).splitlines()[0])
    | comparison | arm | seeds | frames per run | minutes per run (fastest–slowest seed) | command |
    """
    lines = [
        "| comparison | arm | seeds | frames per run | minutes per run (fastest–slowest seed) | command |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in compute_rows(names):
        span = f"{r['minutes_min']:.1f}" if r["seeds"] == 1 else f"{r['minutes_min']:.1f}–{r['minutes_max']:.1f}"
        lines.append(
            f"| `{r['comparison']}` | {r['arm']} | {r['seeds']} | {r['frames_per_run'] / 1e6:.2f}M | {span} | "
            f"`{r['command']}` |"
        )
    return "\n".join(lines)


__all__ = ["benchmark_results", "comparison_summary", "compute_rows", "compute_table", "plot_comparison"]
