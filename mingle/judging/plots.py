"""Plots of judged results: a comparison's seeds and intervals with its learning curves, a
grid of trained arms against sensing, and the mean-and-spread curves of a sweep."""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from ..training.evaluation import ACTIONS
from .comparison import METRICS
from .failures import KINDS
from .results import benchmark_results  # noqa: F401  (the examples plot shipped results)
from .sweeps import Curve, read_run

COLOURS = ("#0072B2", "#E69F00", "#009E73", "#CC79A7", "#D55E00", "#56B4E9", "#000000")  # Okabe-Ito
MARKERS = ("o", "s", "^", "D", "v", "P", "X")
MANY_ARMS = 6  # beyond this many arms, names would overlap side by side
NAME_ROOM = 33  # characters of arm names (the longest, times the arms) a panel's ticks hold side by side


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
    # many arms, or names too long to stand side by side: one full-width panel per metric, names upright
    many = len(arms) > MANY_ARMS or len(arms) * max(map(len, arms)) > NAME_ROOM
    cols = 1 if many else len(METRICS)
    rows = (len(METRICS) if many else 1) + (curves is not None)  # the learning curves: a full-width row
    width = max(8.4, 0.5 * len(arms)) if many else 4.2 * len(METRICS)
    fig = Figure(figsize=(width, 3.8 * rows + (1.2 * len(METRICS) if many else 0)), dpi=110)
    for p, metric in enumerate(METRICS):
        ax = fig.add_subplot(rows, cols, p + 1)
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
                labels.append(f"{arm} · {actions}" if many else f"{arm}\n{actions}")
        if many:
            ax.set_xticks(ticks, labels, fontsize=7, rotation=90)
        else:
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
        ax.legend(fontsize=7 if many else 8, ncol=2 if many else 1)
    n_seeds = max(len(results["arms"][a]["seeds"]) for a in arms)
    named = f"{len(arms)} arms" if many else ", ".join(arms)
    fig.suptitle(
        f"{named}: {results['frames_per_run']:,} frames per run, up to {n_seeds} seeds, "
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


def plot_aggregate(curves: list[Curve], metric: str, path: str | Path | None = None, band: str = "std", ax=None):
    """Mean curve and a band (``"std"``: one standard deviation, ``"range"``: min to max) per group."""
    import matplotlib.pyplot as plt

    if band not in ("std", "range"):
        raise ValueError(f"band must be 'std' or 'range', got {band!r}")
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(6, 3.6), dpi=100)
    for c in curves:
        lo, hi = (c.mean - c.std, c.mean + c.std) if band == "std" else (c.low, c.high)
        line = ax.plot(c.x, c.mean, label=f"{c.label} (n={len(c.names)})")[0]
        ax.fill_between(c.x, lo, hi, color=line.get_color(), alpha=0.2)
    ax.set_xlabel("frames")
    ax.set_ylabel(metric.replace("_", " "))
    ax.grid(alpha=0.3)
    ax.legend()
    if own:
        fig.tight_layout()
        if path is not None:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            fig.savefig(path)
            plt.close(fig)
    return ax


def plot_stage_curves(results: dict, path: str | Path) -> None:
    """Success of the training batches against frames, one line per run of ``results["runs"]``-style
    records (``history``, ``transitions``, ``frames_before``), each stage change marked."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.8), dpi=100)
    colours = iter(plt.cm.tab10.colors)
    for name, r in results.items():
        if not r.get("history"):
            continue
        colour, offset = next(colours), r.get("frames_before", 0)
        frames = [offset + h["frames"] for h in r["history"]]
        ax.plot(frames, [h["success_rate"] for h in r["history"]], color=colour, label=f"{r['arm']} ({name})")
        for t in r["transitions"][1:]:
            ax.axvline(offset + t["frames"], color=colour, ls=":", lw=1)
            ax.text(offset + t["frames"], 1.02, t["name"], rotation=90, va="bottom", ha="right", fontsize=7)
    ax.set_xlabel("frames (after the runs before the first on record)")
    ax.set_ylabel("success rate (stage being trained)")
    ax.set_ylim(0, 1.0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def plot_term_effects(results: dict, path: str | Path | None = None) -> Figure:
    """A row per reward term of a ``reward_terms`` results file: on the left its effect on the
    metric it targets, in % of its world's base arm acting the same way (left out, and marked
    "base ~ 0", where that base is below 0.01), on the right its effect on success (difference),
    each per way of acting with Welch's interval over seeds. Saved to ``path`` when given;
    returns the figure.

    >>> fig = plot_term_effects(benchmark_results("reward_terms"))
    >>> [ax.get_title() for ax in fig.axes]
    ['effect on the targeted metric (% of the base)', 'effect on success (difference)']
    """
    terms = results["terms"]
    fig = Figure(figsize=(10, 0.7 * len(terms) + 1.6), dpi=110)
    panels = (
        ("target_comparison", "effect on the targeted metric (% of the base)"),
        ("success_comparison", "effect on success (difference)"),
    )
    for p, (key, title) in enumerate(panels):
        ax = fig.add_subplot(1, 2, p + 1)
        for i, row in enumerate(terms.values()):
            for j, actions in enumerate(ACTIONS):
                c, y = row[key][actions], i + (j - 0.5) * 0.3
                scale = 1.0
                if key == "target_comparison":  # relative to the base acting the same way
                    base = results["arms"][f"{row['world']}_base"]["seeds"]
                    level = sum(s["evaluation"][actions][row["target"]] for s in base) / len(base)
                    if level < 0.01:
                        ax.annotate(
                            f"{actions}: base ~ 0", (0, y), fontsize=7, xytext=(4, -3), textcoords="offset points"
                        )
                        continue
                    scale = 100 / level
                w = c["welch_interval"]
                err = None if w is None else [[(c["difference"] - w[0]) * scale], [(w[1] - c["difference"]) * scale]]
                ax.errorbar(
                    [c["difference"] * scale],
                    [y],
                    xerr=err,
                    fmt=MARKERS[j],
                    color=COLOURS[j],
                    capsize=3,
                    label=actions if i == 0 else None,
                )
        ax.axvline(0, color="k", lw=0.8)
        ax.set_yticks(
            range(len(terms)),
            [f"{n} ({r['arm'].rsplit('_', 1)[-1]})\n{r['target']}" for n, r in terms.items()],
            fontsize=8,
        )
        ax.set_title(title)
        ax.grid(alpha=0.3)
        ax.set_ylim(len(terms) - 0.35, -0.6)  # top to bottom, room for the last row's notes
    fig.axes[0].legend(fontsize=8)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path)
    return fig


def plot_failure_kinds(
    tallies: dict[str, dict], path: str | Path | None = None, actions: tuple[str, ...] = ("mode", "sampled")
) -> Figure:
    """Stacked bars of why episodes failed (``benchmarks/mode_failures.py``), one bar per team and
    way of acting in ``actions``: ``tallies`` maps a label to a ``mode_failures`` results file. The
    bar's height is the share of its episodes that failed, split by kind; where the file counts
    them, a hatched bar over it marks the share that failed *pushing* (the safety filter cutting
    a left-out robot's command). Saved to ``path`` when given.

    >>> fig = plot_failure_kinds({"doors-4": benchmark_results("mode_failures_doors-4")}, actions=("mode",))
    >>> fig.axes[0].get_ylabel(), len(fig.axes[0].get_xticks())
    ('share of the episodes that failed', 1)
    """
    fig = Figure(figsize=(2.8 + 0.6 * len(tallies) * len(actions), 3.6), dpi=110)  # the book shows ~690 px
    ax = fig.add_subplot(1, 1, 1)
    labels, x = [], 0
    for label, result in tallies.items():
        for way in actions:
            tally, bottom = result[way], 0.0
            for k, kind in enumerate(KINDS):
                share = tally["kinds"][kind] / tally["episodes"]
                ax.bar(x, share, bottom=bottom, color=COLOURS[k], label=kind.replace("_", " ") if x == 0 else None)
                bottom += share
            if "pushing" in tally:  # files written before the pushing count have none
                pushed = sum(tally["pushing"].values()) / tally["episodes"]
                ax.bar(x, pushed, fill=False, hatch="///", linewidth=0, label="of which pushing" if x == 0 else None)
            labels.append(f"{label}\n{way}" if len(actions) > 1 else label)
            x += 1
    ax.set_xticks(range(len(labels)), labels, fontsize=8)
    ax.set_ylabel("share of the episodes that failed")
    way = f", by the {actions[0]}" if len(actions) == 1 else ""
    episodes = next(iter(tallies.values()))[actions[0]]["episodes"]
    ax.set_title(f"why episodes failed ({episodes} unseen each{way})", fontsize=9)
    ax.set_ylim(0, 1)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))  # beside the bars, not over them
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path)
    return fig
