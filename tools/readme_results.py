"""Regenerate the measured tables of README.md and of the book's results page (``book/results.md``)
from the files the benchmarks wrote.

Each block ``<!-- results: NAME -->`` ... ``<!-- /results -->`` in those pages is written from
``mingle/results/<name>.json`` (read with ``mingle.judging.benchmark_results``) or from a shipped team's
card ``mingle/pretrained/<team>.json``: a Markdown table, then a summary line with the numbers
the prose around it would otherwise quote, so that the prose can point at the block instead.
``tools/prose_numbers.py`` skips these blocks; ``tests/test_readme_results.py`` fails when one
is out of date::

    python tools/readme_results.py            # rewrite README.md's blocks in place
    python tools/readme_results.py --check    # exit 1 and name the stale blocks, write nothing
"""

from __future__ import annotations

import argparse
import ast
import json
import re
import sys
from collections.abc import Callable
from pathlib import Path

import mingle
from mingle.judging import ACTIONS as MODES
from mingle.judging import benchmark_results, wilson_interval

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
RESULTS_PAGE = ROOT / "book" / "results.md"  # the book's results page holds most blocks
PAGES = (README, RESULTS_PAGE)
CARDS = Path(mingle.__file__).resolve().parent / "pretrained"
BLOCK = re.compile(r"(<!-- results: ([\w-]+) -->\n)(.*?)(<!-- /results -->)", re.DOTALL)
SAID = {"mode": "by the mode"}  # how the prose names a way of acting, where not by its own name
ACTIONS = {actions: SAID.get(actions, actions) for actions in MODES}
METRICS = {"success_rate": "success", "collision_free_rate": "collision-free"}
ARM_LABELS = {"mappo": "MAPPO", "ippo": "IPPO"}


# --- formatting ---------------------------------------------------------------------------


def num(value: float, spec: str = ".3f") -> str:
    """``value`` formatted by ``spec``, with a real minus sign (as ``mingle.judging.quote``)."""
    return format(value, spec).replace("-", "−")


def interval(pair: list[float] | tuple[float, float], spec: str = ".3f") -> str:
    """``[low, high]``."""
    return f"[{num(pair[0], spec)}, {num(pair[1], spec)}]"


def frames(n: float) -> str:
    """A frame count as the README writes it: ``8.4M``, ``1.08M``, ``540k``, ``1,053k``."""
    n = int(n)
    if n >= 1_000_000 and n % 10_000 == 0:
        return f"{n / 1e6:.2f}".rstrip("0").rstrip(".") + "M"
    if n % 1000 == 0:
        return f"{n // 1000:,}k"
    return f"{n:,}"


def duration(seconds: float) -> str:
    """``1,628 s (27 min)`` or ``12,538 s (3.5 h)``."""
    if seconds >= 3600:
        return f"{seconds:,.0f} s ({seconds / 3600:.1f} h)"
    return f"{seconds:,.0f} s ({seconds / 60:.0f} min)"


def span(values: list[float], fmt: Callable[[float], str]) -> str:
    """``low–high`` of ``values`` (one value when they agree)."""
    low, high = fmt(min(values)), fmt(max(values))
    return low if low == high else f"{low}–{high}"


def wilson(rate: float, episodes: float) -> str:
    """``rate [low, high]``: the 95% Wilson interval of a success rate over ``episodes``."""
    n = int(episodes)
    w = wilson_interval(round(rate * n), n)
    return f"{num(rate)} {interval((w.low, w.high))}"


def table(header: list[str], align: list[str], rows: list[list[str]]) -> list[str]:
    """A Markdown table; ``align`` holds ``---`` or ``---:`` per column."""
    return ["| " + " | ".join(header) + " |", "| " + " | ".join(align) + " |"] + [
        "| " + " | ".join(r) + " |" for r in rows
    ]


# --- loading ------------------------------------------------------------------------------


def card(team: str) -> dict:
    """A shipped team's evaluation card, ``mingle/pretrained/<team>.json``."""
    return json.loads((CARDS / f"{team}.json").read_text())


def optional_results(name: str) -> dict | None:
    """``benchmark_results(name)``, or ``None`` while no benchmark has written it."""
    try:
        return benchmark_results(name)
    except ValueError:
        return None


# --- renderers: each takes the loaded data and returns the block's body ----------------------


def render_card(data: dict) -> str:
    """A shipped team's card: success (with its Wilson interval) and the rest, sampled and by the mode."""
    rows = []
    for key, label in (
        ("evaluation_sampled", "sampled from the policy (as trained)"),
        ("evaluation", "the policy's mode (`load_policy` default)"),
    ):
        e = data[key]
        rows.append(
            [
                label,
                wilson(e["success_rate"], e["episodes"]),
                num(e["collision_free_rate"]),
                num(e["arrival_rate"]),
                num(e["mean_time_to_goal_s"], ".1f"),
                num(e["deadlock_rate"]),
            ]
        )
    lines = table(
        ["actions", "success [95% Wilson]", "collision-free", "robots arrived", "time to goal (s)", "deadlocked"],
        ["---", "---:", "---:", "---:", "---:", "---:"],
        rows,
    )
    summary = f"Each row: {int(data['evaluation']['episodes'])} evaluation episodes"
    if "frames" in data:
        summary += f"; trained for {frames(data['frames'])} frames"
        if "train_seconds" in data:
            summary += f" in {duration(data['train_seconds'])}"
            if "train_conditions" in data:
                summary += f" ({data['train_conditions']})"
    return "\n".join(lines) + f"\n\n{summary}." + recipe_spread(data.get("recipe"))


def recipe_spread(recipe: dict | None) -> str:
    """The card's seed-to-seed spread of the team's recipe, as a sentence (empty without one)."""
    if not recipe:
        return ""
    seeds = ", ".join(
        f"{s['seed']}{' (the shipped team)' if s.get('shipped', 'pretrained' in s['checkpoint']) else ''}"
        for s in recipe["seeds"]
    )
    parts = []
    for actions in MODES:
        row = recipe["spread"][actions]["success_rate"]
        span = "" if row["t_interval"] is None else " " + interval(row["t_interval"])
        spread = "" if row["seed_std"] is None else f", seed standard deviation {num(row['seed_std'])}"
        parts.append(f"{actions} {num(row['mean'])}{span}{spread}")
    return (
        f" Over the recipe's seeds {seeds} (`{recipe['command']}`), on the same {recipe['episodes']} "
        f"episodes each, mean success is " + "; ".join(parts) + " (95% t-interval over seeds)."
    )


CURRICULUM_LABELS = {
    "curriculum-doors-6": "`curriculum-doors-6` (shipped)",
    "cd6-c": "`cd6-c`: the same team at the end of the curriculum",
    "doors-4": "`doors-4-original` as it is (no clutter, 4 robots in training)",
}


def render_curriculum_doors(data: dict) -> str:
    """The teams judged on the hardest stage, most trained first; with the shipped team's card
    (``data["card"]``), its training time and what the untried comparison with scratch would cost."""
    runs = sorted(data["runs"].items(), key=lambda kv: -kv[1]["frames_total"])
    rows = []
    for name, run in runs:
        s, m = run["evaluation"]["sampled"], run["evaluation"]["mode"]
        rows.append(
            [
                CURRICULUM_LABELS.get(name, f"`{name}`"),
                frames(run["frames_total"]),
                wilson(s["success_rate"], s["episodes"]),
                num(m["success_rate"]),
                num(s["collision_free_rate"]),
                num(s["deadlock_rate"]),
            ]
        )
    lines = table(
        ["team", "frames", "success, sampled [95% Wilson]", "success, mode", "collision-free", "deadlocked (sampled)"],
        ["---", "---:", "---:", "---:", "---:", "---:"],
        rows,
    )
    summary = f"Each row: {int(runs[0][1]['evaluation']['sampled']['episodes'])} episodes of the hardest stage"
    shipped = data["runs"].get("curriculum-doors-6")
    if "card" in data:
        summary += (
            f"; the shipped team trained for {frames(data['card']['frames'])} frames in all, "
            f"in {duration(data['card']['train_seconds'])}"
        )
    if shipped and shipped.get("history"):
        last = shipped["history"][-1]
        speed = last["frames"] / last["seconds"]
        hours = 6 * shipped["frames_total"] / speed / 3600
        summary += (
            f"; its last run (the hardest stage alone) trained {frames(last['frames'])} frames at "
            f"{speed:,.0f} frames/s, a speed at which six runs of {frames(shipped['frames_total'])} frames "
            f"(3 seeds of each arm) would take {hours:.0f} h"
        )
    return "\n".join(lines) + f"\n\n{summary}."


def render_shaping(data: dict, target: float = 0.7) -> str:
    """:func:`render_comparison`, plus when each seed's training batches first reached ``target``
    success (from each seed's ``curve``) and which arms never had a robot arrive."""
    notes = []
    for arm, a in data["arms"].items():
        curves = [s["curve"] for s in a["seeds"]]
        hits = [
            next((f for f, r in zip(c["frames"], c["success_rate"], strict=True) if r >= target), None) for c in curves
        ]
        reached = [h for h in hits if h is not None]
        if not any(max(c["arrival_rate"]) > 0 for c in curves):
            notes.append(f"in training no robot of any {arm} seed ever reached its goal")
        elif reached:
            notes.append(
                f"{arm} training batches reached success {num(target, '.1f')} in {len(reached)} of {len(hits)} "
                f"seeds, after {span(reached, frames)} frames"
            )
        else:
            notes.append(f"no {arm} training batch reached success {num(target, '.1f')}")
    walls = f"wall time per run {_walls(data)}"
    if data.get("conditions", "not stated") != "not stated":
        walls += f" ({data['conditions']})"
    summary = _sentences(
        f"{_scale(data)}; {walls}", _difference(data), _difference(data, "potential_comparison"), "; ".join(notes)
    )
    return "\n".join(_arm_table(data)) + f"\n\n{summary}"


def _policy(name: str) -> str:
    if name == "go_to_goal":
        return "scripted go-to-goal"
    team, _, actions = name.rpartition(" ")
    return f"`{team}`, {actions}" if team else name


def render_safety_filter(data: dict) -> str:
    """Each policy with the filter off and on; the summary gives what switching it on changes."""
    rows = [
        [
            _policy(r["policy"]),
            "on" if r["safety_filter"] else "off",
            num(r["success_rate"]),
            num(r["collision_free_rate"]),
            num(r["contacts_per_episode"]),
            num(r["mean_time_to_goal_s"], ".1f"),
        ]
        for r in data["table"]
    ]
    lines = table(
        ["policy", "filter", "success", "collision-free", "contacts per episode", "time to goal (s)"],
        ["---", "---", "---:", "---:", "---:", "---:"],
        rows,
    )
    by = {(r["policy"], r["safety_filter"]): r for r in data["table"]}
    changes = []
    for policy in dict.fromkeys(r["policy"] for r in data["table"]):
        if (policy, True) in by and (policy, False) in by:
            on, off = by[policy, True], by[policy, False]
            changes.append(
                f"{_policy(policy)}: success {num(on['success_rate'] - off['success_rate'], '+.3f')}, "
                f"collision-free {num(on['collision_free_rate'] - off['collision_free_rate'], '+.3f')}, "
                f"time to goal {num(on['mean_time_to_goal_s'] - off['mean_time_to_goal_s'], '+.1f')} s"
            )
    episodes = data["table"][0]["episodes"]
    summary = f"Each row: {episodes} episodes. Switching the filter on changes " + "; ".join(changes)
    return "\n".join(lines) + f"\n\n{summary}."


def _mean(row: dict) -> str:
    """A summary row: the mean over seeds and its t-interval (none with one seed)."""
    return num(row["mean"]) + ("" if row["t_interval"] is None else " " + interval(row["t_interval"]))


def _arm(name: str) -> str:
    return ARM_LABELS.get(name, name)


def _arm_table(data: dict) -> list[str]:
    """Per arm: its seeds and the mean over them [t-interval] of success (both ways) and collision-free."""
    rows = []
    for arm, a in data["arms"].items():
        s = a["summary"]
        rows.append(
            [
                _arm(arm),
                str(len(a["seeds"])),
                _mean(s["sampled"]["success_rate"]),
                _mean(s["mode"]["success_rate"]),
                _mean(s["sampled"]["collision_free_rate"]),
            ]
        )
    return table(
        ["arm", "seeds", "success, sampled", "success, mode", "collision-free, sampled"],
        ["---", "---:", "---", "---", "---"],
        rows,
    )


def _difference(data: dict, key: str = "comparison") -> str:
    """The comparison's difference per way of acting, its Welch interval and the detectable difference."""
    c = data.get(key)
    if not c:
        return ""
    a, b = c["arms"]
    parts = []
    for actions, said in ACTIONS.items():
        r = c[actions]
        cell = num(r["difference"], "+.3f")
        if r["welch_interval"] is not None:
            cell += " " + interval(r["welch_interval"], "+.3f")
        parts.append(f"{cell} {said}")
    line = (
        f"{_arm(a)} minus {_arm(b)}, {METRICS.get(c['metric'], c['metric'])} "
        f"({c['confidence']:.0%} Welch interval over seeds): " + ", ".join(parts)
    )
    n = c["sampled"]["seeds_per_arm"]
    detectable = [c[actions]["detectable_difference"] for actions in ACTIONS]
    if all(d is not None for d in detectable):
        line += (
            f"; {n} seeds per arm detect a difference of {num(detectable[0])} sampled or {num(detectable[1])} by "
            f"the mode with {c['power']:.0%} power (two-sided Welch t test, alpha {c['alpha']})"
        )
    else:
        line += f"; with {n} seed(s) per arm there is no seed-to-seed spread to give an interval or a power"
    return line


def _walls(data: dict) -> str:
    minutes = [s["wall_s"] / 60 for a in data["arms"].values() for s in a["seeds"]]
    return span(minutes, lambda v: f"{v:.1f}") + " min"


def _scale(data: dict) -> str:
    return (
        f"{frames(data['frames_per_run'])} frames per run, {data['episodes']} unseen evaluation episodes per seed; "
        f"each cell is the mean over seeds [{data['confidence']:.0%} t-interval]"
    )


def _sentences(*parts: str) -> str:
    """The non-empty ``parts`` as sentences; one that opens with an identifier (an arm such as
    ``mb_1500``) keeps its case, since ``Mb_1500`` names nothing."""
    return " ".join(f"{p if '_' in p.split()[0] else p[0].upper() + p[1:]}." for p in parts if p)


def render_comparison(data: dict) -> str:
    """A two-arm comparison from ``mingle.judging.run_comparison``: the arm table and the difference line."""
    summary = _sentences(f"{_scale(data)}; wall time per run {_walls(data)}", _difference(data))
    return "\n".join(_arm_table(data)) + f"\n\n{summary}"


def render_curriculum_vs_scratch(data: dict) -> str:
    """As :func:`render_comparison`, plus when each curriculum seed left its first stage."""
    notes = []
    for arm, a in data["arms"].items():
        staged = [s for s in a["seeds"] if s.get("stages")]
        if not staged:
            continue
        left = [s["stages"][1]["frames"] for s in staged if len(s["stages"]) > 1]
        note = f"the {arm} arm's first stage "
        if left:
            note += f"took {span(left, frames)} of the {frames(data['frames_per_run'])} frames before promoting"
            note += f" ({len(left)} of {len(staged)} seeds promoted)"
        else:
            note += f"never promoted in {len(staged)} seeds"
        notes.append(note)
    summary = _sentences(_scale(data), _difference(data), "; ".join(notes))
    return "\n".join(_arm_table(data)) + f"\n\n{summary}"


def render_time_to_competence(data: dict) -> str:
    """Per seed, the arm means, the difference and the goal block (each target met or missed)."""
    rows = []
    for arm, a in data["arms"].items():
        for s in a["seeds"]:
            e = s["evaluation"]
            rows.append(
                [
                    _arm(arm),
                    str(s["seed"]),
                    num(e["sampled"]["success_rate"]),
                    num(e["mode"]["success_rate"]),
                    num(e["sampled"]["collision_free_rate"]),
                ]
            )
    seeds = table(
        ["arm", "seed", "success, sampled", "success, mode", "collision-free, sampled"],
        ["---", "---:", "---:", "---:", "---:"],
        rows,
    )
    goals, met_all = [], {arm: True for arm in data["arms"]}
    for key, row in data.get("goal", {}).items():
        metric, actions = key.split("/")
        verdicts = []
        for arm in data["arms"]:
            verdicts.append(f"{_arm(arm)} {num(row[arm]['mean'])} ({'met' if row[arm]['met'] else 'missed'})")
            met_all[arm] &= row[arm]["met"]
        what = f"{METRICS.get(metric, metric)} {ACTIONS[actions]} ≥ {num(row['target'], '.2f')}"
        goals.append(f"{what}: " + ", ".join(verdicts))
    text = "\n".join(seeds) + "\n\nMean over seeds:\n\n" + "\n".join(_arm_table(data))
    text += "\n\n" + _sentences(_scale(data), _difference(data), _difference(data, "signal_comparison"))
    if goals:
        winners = [_arm(a) for a, ok in met_all.items() if ok]
        verdict = f"**met by {', '.join(winners)}**" if winners else "**missed by every arm**"
        text += (
            f"\n\nThe goal, on the mean over seeds within {frames(data['frames_per_run'])} frames: "
            + "; ".join(goals)
            + f". The goal is {verdict}."
        )
    return text


def render_goal_status(data: dict) -> str:
    """The open competence goal in one paragraph: each target and the best measured recipe's
    mean over its seeds, met or missed, beside every other arm's. The best recipe is the arm
    other than ``default`` with the highest mean over the goal's targets; an arm whose overrides
    compose to today's configuration is named today's default, and then ``default`` the earlier one."""
    recipes = [a for a in data["arms"] if a != "default"]
    arm = max(recipes, key=lambda a: sum(row[a]["mean"] for row in data["goal"].values()))
    # an arm is today's default when composing its overrides changes nothing
    today = [a for a in data["arms"] if mingle.config(data["arms"][a]["overrides"]) == mingle.config()]
    names = {a: f"today's default `{a}`" if a in today else f"`{a}`" for a in data["arms"]}
    names["default"] = "the earlier default" if today and "default" not in today else "default"
    parts, met = [], True
    for key, row in data["goal"].items():
        metric, actions = key.split("/")
        met &= row[arm]["met"]
        others = "; ".join(f"{names[a]} {num(row[a]['mean'])}" for a in data["arms"] if a != arm)
        value = f"{num(row[arm]['mean'])} ({others})"
        parts.append(f"{METRICS.get(metric, metric)} {ACTIONS[actions]} ≥ {num(row['target'], '.2f')}: {value}")
    seeds = len(data["arms"][arm]["seeds"])
    head = "**Met**" if met else "**Not met yet**"
    return (
        f"{head}: a `doors` team of four trained from scratch within {frames(data['frames_per_run'])} frames, on "
        f"the mean of {seeds} seeds and {data['episodes']} unseen episodes each, by the best recipe measured "
        f"(`{arm}`{', now the default' if arm in today else ''}): "
        + "; ".join(parts)
        + f" (`{data['command']}`, commit `{data['commit'][:7]}`)."
    )


def _command(script: Path) -> str:
    """The command line a benchmark's docstring gives to reproduce its results file."""
    doc = ast.get_docstring(ast.parse(script.read_text())) or ""
    want = f"python benchmarks/{script.name}"
    found = (line.split("#")[0] for line in doc.splitlines() if line.strip().startswith(want))
    return " ".join(next(found, want).split())  # a line continued with a backslash keeps its indent


def render_tuning_doors(data: dict | None) -> str:
    """One row per setting, or a line saying how to measure it while no results file exists."""
    if data is None:
        return f"_not measured yet: run `{_command(ROOT / 'benchmarks' / 'tuning_doors.py')}`_"
    rows = []
    for arm, a in data["arms"].items():
        s = a["summary"]
        overrides = ", ".join(f"`{o}`" for o in a["overrides"] if not o.startswith("log.")) or "—"
        rows.append(
            [
                arm,
                overrides,
                _mean(s["sampled"]["success_rate"]),
                _mean(s["mode"]["success_rate"]),
                _mean(s["sampled"]["collision_free_rate"]),
                span([x["wall_s"] for x in a["seeds"]], lambda v: f"{v:,.0f}"),
            ]
        )
    lines = table(
        ["arm", "overrides", "success, sampled", "success, mode", "collision-free, sampled", "wall s"],
        ["---", "---", "---", "---", "---", "---:"],
        rows,
    )
    seeds = {len(a["seeds"]) for a in data["arms"].values()}
    best = max(data["arms"], key=lambda arm: data["arms"][arm]["summary"]["sampled"]["success_rate"]["mean"])
    summary = (
        f"{span(list(seeds), str)} seed(s) per arm, {frames(data['frames_per_run'])} frames per run, "
        f"{data['episodes']} unseen evaluation episodes per seed; highest sampled success: {best}"
    )
    return "\n".join(lines) + "\n\n" + _sentences(summary, _difference(data))


def render_pilot(data: dict) -> str:
    """A pilot judged seed by seed against its base arm (``parked_pilot``): per arm its overrides
    beyond the base, each pilot seed's success sampled / by the mode, and the rule's verdict."""
    base = next(a for a, d in data["arms"].items() if a not in data["confirm"])
    seeds = [r["seed"] for r in data["arms"][base]["seeds"]]
    rows = []
    for arm, a in data["arms"].items():
        extra = [o for o in a["overrides"] if o not in data["arms"][base]["overrides"] and not o.startswith("log.")]
        by_seed = {r["seed"]: r["evaluation"] for r in a["seeds"]}
        cells = [
            f"{num(by_seed[s]['sampled']['success_rate'])} / {num(by_seed[s]['mode']['success_rate'])}" for s in seeds
        ]
        verdict = "base" if arm == base else ("**yes**" if data["confirm"][arm] else "no")
        rows.append([arm, ", ".join(f"`{o}`" for o in extra) or "—", *cells, verdict])
    lines = table(
        ["arm", f"overrides beyond {base}", *(f"seed {s}: sampled / mode" for s in seeds), "to fresh seeds"],
        ["---", "---", *("---:" for _ in seeds), "---"],
        rows,
    )
    summary = (
        f"{frames(data['frames_per_run'])} frames per run, {data['episodes']} unseen evaluation episodes per seed "
        f"(seeds from {data['eval_seed']:,}). The rule: {data['selection_rule']}"
    )
    return "\n".join(lines) + f"\n\n{summary}"


def render_critic_speed(data: dict) -> str:
    """Update frames/s of the state and the pooled critic per round, their medians and the ratio."""
    rows = [
        [f"`{critic}`", ", ".join(f"{v:,.0f}" for v in fps), f"{data['median_update_fps'][critic]:,.0f}"]
        for critic, fps in data["update_fps"].items()
    ]
    lines = table(["critic", "update frames/s, per round", "median"], ["---", "---", "---:"], rows)
    summary = (
        f"Pooled over state, by the medians: {num(data['pooled_over_state'])}; {data['rounds']} rounds of PPO "
        f"updates on one {data['frames_per_batch']:,}-frame batch, `{data['layout']}`, {data['n_agents']} robots "
        f"({data['machine']}, commit `{data['commit']}`). Conditions: {data['conditions']}"
    )
    return "\n".join(lines) + f"\n\n{summary.rstrip('.')}."


def render_bit_for_bit(data: dict) -> str:
    """Runs of one seed made by two commits on one machine: weights and history equal or not."""
    rows = [
        [f"`{run}`", str(r["tensors"]), "yes" if r["weights_equal"] else "**no**"]
        + ["yes" if r["history_equal"] else "**no**", ", ".join(f"`{k}`" for k in r["added"]) or "none"]
        for run, r in data["runs"].items()
    ]
    head = ["run", "tensors", "weights equal", "history equal", "metrics added since"]
    lines = table(head, ["---", "---:", "---", "---", "---"], rows)
    if "golden" in data:
        fields = list(next(iter(data["golden"].values())))
        golden = [[f"`{t}`"] + ["yes" if f[k] else "**no**" for k in fields] for t, f in data["golden"].items()]
        lines += ["", "Golden records of the shipped teams, equal bit for bit:", ""]
        lines += table(["team", *(f"`{k}`" for k in fields)], ["---"] * (len(fields) + 1), golden)
    commits = f"commit `{data['before_commit']}` against `{data['after_commit']}`"
    lines.append(f"\n{commits}, both on {data['machine'].split(',')[0]} (`{data['command']}`).")
    return "\n".join(lines)


def render_update_cost(data: dict) -> str:
    """Each learning-per-frame arm's update frames/s per round and its projected 3M-frame wall time."""
    rows = [
        [f"`{arm}`", ", ".join(f"{v:,.0f}" for v in fps), f"{data['projected_3M_s'][arm] / 60:.1f}"]
        + [num(data["over_default"][arm], ".2f")]
        for arm, fps in data["update_fps"].items()
    ]
    lines = table(
        ["arm", "update frames/s, per round", "3M frames (min)", "× default"], ["---", "---", "---:", "---:"], rows
    )
    collect = ", ".join(f"{v:,.0f}" for v in data["collect_fps"])
    load = data["load_average"]
    lines.append(
        f"\nCollection: {collect} frames/s per round. {data['rounds']} rounds, {data['threads']} threads, "
        f"{data['machine'].split(',')[0]}, load average {load['start']:.1f} at the start and {load['end']:.1f} "
        f"at the end (`{data['command']}`, commit `{data['commit']}`)."
    )
    return "\n".join(lines)


def render_throughput(data: dict) -> str:
    """Agent-steps/s of every world under random actions, and its ratio to VMAS's navigation."""
    rows = [[w["world"], f"{w['agent_steps_per_s']:,.0f}", num(w["ratio"], ".2f")] for w in data["worlds"]]
    lines = table(["world", "agent-steps/s", "× navigation"], ["---", "---:", "---:"], rows)
    st = data["settings"]
    summary = (
        f"`{data['command']}`: {st['n_agents']} robots, {st['num_envs']} environments, {st['threads']} threads, "
        f"best of {st['rounds']} rounds ({data['machine']}, commit `{data['commit']}`)"
    )
    return "\n".join(lines) + f"\n\n{summary}."


def render_parity(data: dict) -> str:
    """The tutorial re-implementation and ``mingle.train`` side by side: final and best reward, wall time."""
    names = {"reference": "tutorial re-implementation", "helpers": "`mingle.train`"}
    rows = [
        [names[r["name"]], str(r["seed"]), num(r["final"]), num(max(r["rewards"])), f"{r['wall_s']:.1f}"]
        for r in data["runs"]
    ]
    lines = table(
        ["run", "seed", "final mean episode reward", "best", "wall time (s)"],
        ["---", "---:", "---:", "---:", "---:"],
        rows,
    )
    summary = (
        f"Helpers minus reference, final reward: {num(data['difference'], '+.3f')}; wall-time ratio "
        f"{num(data['wall_ratio'], '.2f')} (`{data['command']}`, {data['settings']['threads']} threads, "
        f"{data['machine']}, commit `{data['commit']}`)"
    )
    return "\n".join(lines) + f"\n\n{summary}."


def render_reproduce(data: dict) -> str:
    """A published seed trained again (its evaluation then and now) and a fresh seed against the arm.
    On the machine that made the results file the rerun is held to the tolerance; on another CPU
    to the published seeds' range (rounding differs, so it is another draw of the seed spread)."""
    same = data["same_machine"]
    rows = []
    for actions, r in data["rerun"]["actions"].items():
        held = r["within_tolerance"] if same else r["inside_published_range"]
        rows.append(
            [
                f"seed {data['rerun']['seed']} again",
                actions,
                num(r["published"]),
                num(r["rerun"]),
                num(r["difference"], "+.3f"),
                "yes" if held else "**no**",
            ]
        )
    check = f"within ±{data['tolerance']}" if same else "inside the published seeds' range"
    lines = table(
        ["run", "actions", "published", "now", "difference", check],
        ["---", "---", "---:", "---:", "---:", "---"],
        rows,
    )
    where = "the results file's machine and thread count" if same else "another CPU than the results file's"
    lines.append(f"\nThe rerun ran on {where}: {data['machine'].split(',')[0]}")
    text = "\n".join(lines)
    if "fresh" in data:
        parts = []
        for actions, f in data["fresh"]["actions"].items():
            where = "inside" if f["inside_t_interval"] else "outside"
            among = "inside" if f["inside_published_range"] else "outside"
            parts.append(
                f"{actions} {num(f['success_rate'])}, {where} the arm's t-interval {interval(f['t_interval'])} "
                f"and {among} the published seeds' range {interval(f['published_range'])}"
            )
        text += f".\n\nFresh seed {data['fresh']['seed']}: " + "; ".join(parts)
    return text + f" (`{data['command']}`, commit `{data['commit'][:7]}`)."


def render_gpu_throughput(data: dict | None) -> str:
    """Collection and update frames/s per device and batch size, or that no GPU has been measured."""
    if data is None or data.get("gpu") is None:
        return (
            "Not measured on a GPU yet: no GPU was available where the kit's figures were made. "
            "`python benchmarks/gpu_throughput.py` measures the CPU and, where torch finds one, the GPU "
            "side by side (collection and update frames/s of the default `doors` configuration at 200, "
            "1,000 and 4,000 environments); until then the chapters train on the CPU."
        )
    rows = [
        [r["device"], f"{r['num_envs']:,}", f"{r['collect_fps']:,.0f}", f"{r['train_fps']:,.0f}"] for r in data["rows"]
    ]
    lines = table(
        ["device", "environments", "collection, frames/s", "update, frames/s"], ["---", "---:", "---:", "---:"], rows
    )
    return "\n".join(lines) + (
        f"\n\nGPU: {data['gpu']}; CPU side {data['settings']['threads']} threads, {data['machine'].split(',')[0]} "
        f"(`{data['command']}`, commit `{data['commit'][:7]}`)."
    )


def render_golden_drift(data: dict) -> str:
    """This machine's shipped teams against their golden records: the largest gap of each field."""
    rows = [
        [
            f"`{name}`",
            f"{t['actions']:.1e}",
            num(t["returns"], ".2f"),
            f"{t['early_returns']:.1e}",
            str(t["success_episodes_differing"]),
            str(t["contacts_episodes_differing"]),
        ]
        for name, t in data["teams"].items()
    ]
    lines = table(
        ["team", "actions (50 steps)", "returns (episode)", "rewards (50 steps)", "success flips", "contact flips"],
        ["---", "---:", "---:", "---:", "---:", "---:"],
        rows,
    )
    return "\n".join(lines) + (
        f"\n\nLargest absolute gaps, {data['machine'].split(',')[0]} against records made on "
        f"{data['recorded_on']} (8 episodes per team, {data['threads']} thread; `{data['command']}`, "
        f"commit `{data['commit'][:7]}`)."
    )


def render_noise_training(data: dict) -> str:
    """The 2 x 2 (trained clean or noisy x sensed clean or noisy): mean success over seeds with its
    t-interval, sampled and by the mode; then the comparison under noisy sensing."""
    judged = {"clean": data["arms"], "noisy": data["sensed_noisy"]["arms"]}
    rows = []
    for arm in data["arms"]:
        for sense, arms in judged.items():
            row = [f"trained {arm}", f"sensed {sense}"]
            for actions in MODES:
                cell = arms[arm]["summary"][actions]["success_rate"]
                row.append(f"{num(cell['mean'])} {interval(cell['t_interval'])}")
            row.append(num(arms[arm]["summary"]["mode"]["collision_free_rate"]["mean"]))
            rows.append(row)
    lines = table(
        ["recipe", "judged", "success, sampled [95% t]", "success, mode [95% t]", "collision-free, mode"],
        ["---", "---", "---:", "---:", "---:"],
        rows,
    )
    seeds = len(data["arms"]["clean"]["seeds"])
    statement = data["sensed_noisy"]["comparison"]["mode"]["statement"]
    return "\n".join(lines) + (
        f"\n\n{seeds} seeds per recipe, {frames(data['frames_per_run'])} frames per run, "
        f"{data['episodes']} episodes per seed and sensing. Sensed noisy, by the mode: {statement}."
    )


def render_candidate(
    data: dict | None,
    name: str = "doors-4-fixed",
    about: tuple[str, str] = ("today's defaults", "earlier signal and step size"),
) -> str:
    """A candidate recipe against the shipped team's recipe seeds (``teams.py candidate``), as a
    two-arm comparison with the arms named by recipe and ``about`` (candidate, shipped) beside."""
    if data is None:
        command = f"python benchmarks/teams.py candidate {name} --seeds 0 1 2"
        return f"Not measured yet: `{command}` writes `mingle/results/{name}.json`."
    names = data.get("renamed", {"candidate": data["candidate"]["recipe"], "shipped": data["shipped"]["team"]})
    labels = {
        "candidate": f"`{names['candidate']}` recipe ({about[0]})",
        "shipped": f"`{names['shipped']}` recipe ({about[1]})",
    }
    renamed = {**data, "arms": {labels[a]: v for a, v in data["arms"].items()}}
    renamed["comparison"] = {**data["comparison"], "arms": [labels[a] for a in data["comparison"]["arms"]]}
    conditions = data.get("conditions", "not stated")
    text = render_comparison(renamed) + f" `{data['command']}`, commit `{data['commit'][:7]}`; {conditions}."
    if "renamed" in data:
        text += (
            f" The recipes were renamed after this comparison: `{data['candidate']['recipe']}` is now "
            f"`{names['candidate']}`, `{data['shipped']['team']}` is now `{names['shipped']}`."
        )
    return text


def one_seed_row(label: str, seed: dict) -> list[str]:
    """A seed's row: frames, success sampled and by the mode with Wilson intervals over its
    episodes, collision-free and deadlocked (sampled)."""
    s, m = seed["evaluation"]["sampled"], seed["evaluation"]["mode"]
    return [
        label,
        frames(seed["frames"]),
        wilson(s["success_rate"], s["episodes"]),
        wilson(m["success_rate"], m["episodes"]),
        num(s["collision_free_rate"]),
        num(s["deadlock_rate"]),
    ]


def render_candidate_seeds(data: dict | None, name: str = "curriculum-doors-6-fixed") -> str:
    """A candidate recipe with too few seeds for an interval over seeds: one row per seed of
    each arm, success with its Wilson interval over the card's episodes, and the difference of
    the arms' means."""
    if data is None:
        command = f"python benchmarks/teams.py candidate {name} --against curriculum-doors-6 --seeds 0"
        return f"Not measured yet: `{command}` writes `mingle/results/{name}.json`."
    labels = {"candidate": f"`{data['candidate']['recipe']}`", "shipped": f"`{data['shipped']['team']}` recipe"}
    rows = [
        one_seed_row(f"{labels[arm]}, seed {seed['seed']}", seed)
        for arm, a in data["arms"].items()
        for seed in a["seeds"]
    ]
    lines = table(
        ["recipe, seed", "frames in all", "success, sampled [95% Wilson]", "success, mode [95% Wilson]"]
        + ["collision-free", "deadlocked"],
        ["---", "---:", "---:", "---:", "---:", "---:"],
        rows,
    )
    c = data["comparison"]
    diff = ", ".join(f"{num(c[a]['difference'], '+.3f')} {said}" for a, said in ACTIONS.items())
    seeds = {arm: len(a["seeds"]) for arm, a in data["arms"].items()}
    summary = (
        f"Each row: {data['episodes']} unseen episodes (seeds from {data['eval_seed']:,}) of the shipped team's "
        f"card. {seeds['candidate']} candidate seed(s) against {seeds['shipped']}: the intervals say how well each "
        f"team is known, not how much another seed would differ. Candidate minus shipped recipe, mean success: "
        f"{diff}. `{data['command']}`, commit `{data['commit'][:7]}`; {data.get('conditions', 'not stated')}."
    )
    return "\n".join(lines) + f"\n\n{summary}"


CONTROL_LABELS = {
    "curriculum": "through the curriculum (`cd6-a` to `cd6-c`)",
    "direct": "on the hardest stage from the first frame",
}


def render_doors4_control(data: dict | None) -> str:
    """The two arms of ``benchmarks/doors4_control.py`` on the hardest stage, with Wilson
    intervals (one seed each: no seed spread), and the difference per way of acting."""
    if data is None:
        return (
            "Not measured yet: `python benchmarks/doors4_control.py --seed 1` writes "
            "`mingle/results/doors4_control.json`."
        )
    rows = [
        one_seed_row(f"`{data['start']['team']}` {CONTROL_LABELS.get(arm, arm)}", a["seeds"][0])
        for arm, a in data["arms"].items()
    ]
    lines = table(
        ["arm", "frames", "success, sampled [95% Wilson]", "success, mode [95% Wilson]", "collision-free"]
        + ["deadlocked"],
        ["---", "---:", "---:", "---:", "---:", "---:"],
        rows,
    )
    c = data["comparison"]
    diff = ", ".join(f"{num(c[a]['difference'], '+.3f')} {said}" for a, said in ACTIONS.items())
    start = data["start"]
    summary = (
        f"Recipe seed {start['seed']} (both arms start from its `{start['team']}` team, "
        f"{frames(start['frames'])} frames), "
        f"one seed per arm: the intervals are over the {data['episodes']} episodes of the hardest stage (seeds from "
        f"{data['eval_seed']:,}) and say how well these two teams are known, not how much another seed would differ. "
        f"Curriculum minus direct, success: {diff}. `{data['command']}`, commit `{data['commit'][:7]}`, "
        f"{data['conditions']}."
    )
    return "\n".join(lines) + f"\n\n{summary}"


def render_book_build(data: dict | None) -> str:
    """How long ``make book`` took from scratch and with nothing changed (``benchmarks/book_build.py``)."""
    if data is None:
        return "Not measured yet: `python benchmarks/book_build.py` writes `mingle/results/book_build.json`."
    fresh, cached = data["fresh"], data["cached"]
    return (
        f"`{fresh['command']}` (every chapter executed at its full budget, {fresh['notebooks_cached']} notebooks): "
        f"{duration(fresh['wall_s'])}; `{cached['command']}` straight after, nothing changed: "
        f"{cached['wall_s']:,.0f} s. Measured by `{data['command']}` on {data['machine']}, commit "
        f"`{data['commit'][:7]}`, {data['conditions']}."
    )


# name -> (loader, renderer)
BLOCKS: dict[str, tuple[Callable[[], object], Callable[[object], str]]] = {
    "doors-4": (lambda: card("doors-4"), render_card),
    "curriculum-doors-6": (lambda: card("curriculum-doors-6"), render_card),
    "curriculum_doors": (
        lambda: {**benchmark_results("curriculum_doors"), "card": card("curriculum-doors-6")},
        render_curriculum_doors,
    ),
    "shaping_corridor": (lambda: benchmark_results("shaping_corridor"), render_shaping),
    "safety_filter": (lambda: benchmark_results("safety_filter"), render_safety_filter),
    "mappo_vs_ippo": (lambda: benchmark_results("mappo_vs_ippo"), render_comparison),
    "curriculum_vs_scratch": (lambda: benchmark_results("curriculum_vs_scratch"), render_curriculum_vs_scratch),
    "reverse_curriculum": (lambda: benchmark_results("reverse_curriculum"), render_curriculum_vs_scratch),
    "time_to_competence": (lambda: benchmark_results("time_to_competence"), render_time_to_competence),
    "tuning_doors": (lambda: optional_results("tuning_doors"), render_tuning_doors),
    "critic_speed": (lambda: benchmark_results("critic_speed"), render_critic_speed),
    "bit_for_bit": (lambda: benchmark_results("bit_for_bit"), render_bit_for_bit),
    "update_cost": (lambda: benchmark_results("update_cost"), render_update_cost),
    "learning_per_frame": (lambda: benchmark_results("learning_per_frame"), render_tuning_doors),
    "learning_per_frame_confirmation": (
        lambda: benchmark_results("learning_per_frame_confirmation"),
        render_time_to_competence,
    ),
    "goal_status": (lambda: benchmark_results("learning_per_frame_confirmation"), render_goal_status),
    "parked_pilot": (lambda: benchmark_results("parked_pilot"), render_pilot),
    "parked_confirmation": (lambda: benchmark_results("parked_confirmation"), render_time_to_competence),
    "blocking_pilot": (lambda: benchmark_results("blocking_pilot"), render_pilot),
    "blocking_confirmation": (lambda: benchmark_results("blocking_confirmation"), render_time_to_competence),
    "throughput": (lambda: benchmark_results("throughput"), render_throughput),
    "reproduce_mappo_vs_ippo": (lambda: benchmark_results("reproduce_mappo_vs_ippo"), render_reproduce),
    "reproduce_shaping_corridor": (lambda: benchmark_results("reproduce_shaping_corridor"), render_reproduce),
    "golden_drift": (lambda: benchmark_results("golden_drift"), render_golden_drift),
    "gpu_throughput": (lambda: optional_results("gpu_throughput"), render_gpu_throughput),
    "reproduce_shaping_corridor_amd_epyc": (
        lambda: benchmark_results("reproduce_shaping_corridor_amd_epyc"),
        render_reproduce,
    ),
    "reproduce_shaping_corridor_amd_epyc_after": (
        lambda: benchmark_results("reproduce_shaping_corridor_amd_epyc_after"),
        render_reproduce,
    ),
    "parity_navigation": (lambda: benchmark_results("parity_navigation"), render_parity),
    "noise_training": (lambda: benchmark_results("noise_training"), render_noise_training),
    "book_build": (lambda: optional_results("book_build"), render_book_build),
    "doors4_control": (lambda: optional_results("doors4_control"), render_doors4_control),
    "doors-4-fixed": (lambda: optional_results("doors-4-fixed"), render_candidate),
    "doors-4-mb1500": (
        lambda: optional_results("doors-4-mb1500"),
        lambda data: render_candidate(data, "doors-4-mb1500", ("minibatch 1,500", "as shipped, minibatch 6,000")),
    ),
    "curriculum-doors-6-fixed": (lambda: optional_results("curriculum-doors-6-fixed"), render_candidate_seeds),
}


def render(name: str, data: object | None = None) -> str:
    """The body of block ``name``, from ``data`` or (``None``) from the files it is made from."""
    if name not in BLOCKS:
        raise ValueError(f"no README results block called {name!r}; known: {sorted(BLOCKS)}")
    load, draw = BLOCKS[name]
    return draw(load() if data is None else data)


def update(text: str) -> str:
    """``text`` with every results block regenerated."""
    return BLOCK.sub(lambda m: f"{m.group(1)}{render(m.group(2))}\n{m.group(4)}", text)


def stale(text: str) -> list[str]:
    """The names of the blocks in ``text`` that differ from what their files give."""
    return [m.group(2) for m in BLOCK.finditer(text) if m.group(3) != render(m.group(2)) + "\n"]


def main(argv: list[str] | None = None, path: Path | None = None) -> int:
    """Rewrite (or ``--check``) the blocks of ``path``, by default of README.md and the book's results page."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 when a block is stale; write nothing")
    args = parser.parse_args(argv)
    status = 0
    for page in (path,) if path is not None else PAGES:
        text = page.read_text()
        if args.check:
            old = stale(text)
            for name in old:
                print(f"{page.name}: results block {name!r} is out of date: run `python tools/readme_results.py`")
            status = max(status, 1 if old else 0)
            continue
        new = update(text)
        if new != text:
            page.write_text(new)
        count = len(BLOCK.findall(new))
        print(f"{page.name}: {count} results blocks {'rewritten' if new != text else 'already current'}")
    return status


if __name__ == "__main__":
    sys.exit(main())
