"""The shipped teams' recipes (``benchmarks/teams.py``): train a seed of a recipe, write a team's
card, judge a candidate recipe on a card's episodes.

A recipe is a chain of runs, each continuing the last one's checkpoint with ``train.init``
(``train.init`` takes the actor, the critic and the input statistics, not the optimiser).
``doors-4`` is today's default configuration (the fixed learning signal, the tuned step size)
in two runs. ``doors-4-original`` is the same two runs under the kit's earlier signal and step
size (every step pins ``ORIGINAL_SIGNAL`` and ``UNTUNED``, ``mingle/training/config.py``): the
team shipped as ``doors-4`` until the fixed one replaced it, and the start of
``curriculum-doors-6``, which pins them too. ``curriculum-doors-6-fixed`` continues the shipped
``curriculum-doors-6`` actor under the fixed signal.
"""

from __future__ import annotations

import json
import statistics
from pathlib import Path

from ..training import load_checkpoint
from ..training.config import OLD_MINIBATCH, ORIGINAL_SIGNAL, UNTUNED
from ..training.evaluation import ACTIONS, evaluate_checkpoint
from .comparison import METRICS, compare_arms, summarize_arm
from .harness import train_run
from .results import ROOT, git_commit, machine, results_folder, results_header, write_results
from .stats import t_interval, wilson_interval

PRETRAINED = Path(__file__).resolve().parents[1] / "pretrained"
RESULTS = results_folder()
EARLIER = [*UNTUNED, *ORIGINAL_SIGNAL]
HARDEST = [
    "env.layout=doors_clutter",
    "env.n_agents=6",
    "+env.n_obstacles=2",
    "env.lidar_noise_std=0.01",
    "env.num_envs=120",
    "algo.critic_input=pooled",
    "train.frames_per_batch=54000",
    "train.minibatch_size=5400",
]
# step name -> overrides; "{init}" is the previous step's final checkpoint, "{<recipe>}" (e.g.
# "{doors-4-original}") the final checkpoint of the same seed's run of that recipe (the shipped
# team for seed 0 when the recipe is shipped and has no seed-0 folder).
RECIPES: dict[str, list[tuple[str, list[str]]]] = {
    # The defaults of its day (today's but for the minibatch), 4.2M frames per run; seed 0 is the shipped team.
    "doors-4": [
        ("stage1", [*OLD_MINIBATCH]),
        ("stage2", [*OLD_MINIBATCH, "train.init={init}"]),
    ],
    # A candidate: the same two runs with today's minibatch (the default since
    # benchmarks/learning_per_frame_confirm.py), spelled out so that a later default leaves it as it is.
    "doors-4-mb1500": [
        ("stage1", ["train.minibatch_size=1500"]),
        ("stage2", ["train.minibatch_size=1500", "train.init={init}"]),
    ],
    # The same two runs under the earlier signal and step size: the team shipped before the
    # signal was fixed (its seed 0, kept under benchmarks/checkpoints/teams/doors-4-original/).
    "doors-4-original": [
        ("stage1", [*EARLIER, *OLD_MINIBATCH]),
        ("stage2", [*EARLIER, *OLD_MINIBATCH, "train.init={init}"]),
    ],
    "curriculum-doors-6": [
        (
            "cd6-a",
            [
                *EARLIER,
                "curriculum=from_doors4_3obstacles",
                "train.init={doors-4-original}",
                "train.init_critic=false",
                "env.max_steps=300",
                "env.num_envs=200",
                "train.frames_per_batch=60000",
                "train.minibatch_size=6000",
                "train.frames=600000",
            ],
        ),
        ("cd6-b", [*EARLIER, "curriculum=from_doors4_3obstacles", "train.init={init}", "train.frames=540000"]),
        ("cd6-c", [*EARLIER, "curriculum=from_doors4", "train.init={init}", "train.frames=6480000"]),
        ("final", [*EARLIER, *HARDEST, "train.init={init}", "train.frames=11880000", "train.lr_final=0"]),
    ],
    # The shipped curriculum-doors-6 actor continued under the fixed signal: its critic no longer
    # fits (the state and the pooled critic's input changed), so a new one starts; the step size
    # and its fall to zero are those of the team's own last run, so that the signal is what changes.
    "curriculum-doors-6-fixed": [
        (
            "fixed",
            [
                *UNTUNED,
                *HARDEST,
                "train.init={curriculum-doors-6}",
                "train.init_critic=false",
                "train.frames=12000000",
                "train.lr_final=0",
            ],
        ),
    ],
}
STEP_SEED = {"curriculum-doors-6": {"final": 1}}  # the shipped chain's last run used seed 1 for seed 0


def seed_dir(runs: Path, team: str, seed: int) -> Path:
    """Where a recipe's seed lives: ``<runs>/<team>/seed<seed>``, one folder per step inside."""
    return runs / team / f"seed{seed}"


def final_of(runs: Path, team: str, seed: int) -> Path:
    """The final checkpoint of a seed's recipe (the shipped team for seed 0 when none was trained
    and the recipe is a shipped team's)."""
    step = RECIPES[team][-1][0]
    path = seed_dir(runs, team, seed) / step / "checkpoints" / "final.pt"
    if seed == 0 and not path.is_file() and (PRETRAINED / f"{team}.pt").is_file():
        return PRETRAINED / f"{team}.pt"
    return path


def step_overrides(team: str, step: str, template: list[str], seed: int, runs: Path, init: Path | None) -> list[str]:
    """A step's overrides with its placeholders filled, its seed and its run folder."""
    fill = {"{init}": str(init), **{f"{{{name}}}": str(final_of(runs, name, seed)) for name in RECIPES}}
    overrides = []
    for item in template:
        for key, value in fill.items():
            item = item.replace(key, value)
        overrides.append(item)
    folder = seed_dir(runs, team, seed)
    step_seed = seed + STEP_SEED.get(team, {}).get(step, 0)
    return [*overrides, f"seed={step_seed}", f"log.dir={folder}", f"log.name={step}", "log.gif=false"]


def train(team: str, seed: int, runs: Path, until: str | None = None) -> Path:
    """Run the recipe's steps for ``seed`` (up to and including ``until``, by default all),
    skipping finished ones; the checkpoint of the last step run."""
    steps = [name for name, _ in RECIPES[team]]
    if until is not None and until not in steps:
        raise ValueError(f"until must be one of {team}'s steps {steps}, got {until!r}")
    init = None
    for step, template in RECIPES[team][: steps.index(until) + 1 if until else None]:
        overrides = step_overrides(team, step, template, seed, runs, init)
        folder = seed_dir(runs, team, seed) / step
        trained = train_run(folder, overrides)
        print(f"{team} seed {seed} {step}: {'trained' if trained else 'finished run reused'}", flush=True)
        init = folder / "checkpoints" / "final.pt"
    return init


def _spread(values: list[float]) -> dict:
    """The values, their mean, and with two or more the seed standard deviation and t-interval."""
    out = {"values": values, "mean": statistics.fmean(values), "seed_std": None, "t_interval": None}
    if len(values) >= 2:
        t = t_interval(values)
        out |= {"seed_std": statistics.stdev(values), "t_interval": [t.low, t.high]}
    return out


def card(team: str, seeds: list[int], runs: Path, episodes: int, eval_seed: int, command: str) -> dict:
    """Evaluate the shipped team and the recipe seeds on the same unseen episodes; update its card."""
    path = PRETRAINED / f"{team}.json"
    data = json.loads(path.read_text())
    world = load_checkpoint(PRETRAINED / f"{team}.pt")["env_kwargs"]
    shipped = evaluate_checkpoint(PRETRAINED / f"{team}.pt", episodes, eval_seed, world=world)
    data["success_wilson95"] = {}
    for actions, key in (("mode", "evaluation"), ("sampled", "evaluation_sampled")):
        data[key] = shipped[actions]
        w = wilson_interval(round(shipped[actions]["success_rate"] * episodes), episodes)
        data["success_wilson95"][actions] = [w.low, w.high]
    per_seed, shipped_bytes = [], (PRETRAINED / f"{team}.pt").read_bytes()
    for seed in seeds:
        final = final_of(runs, team, seed)
        if not final.is_file():
            raise ValueError(f"no finished recipe for {team} seed {seed} ({final}): run `teams.py train {team}`")
        same = final.read_bytes() == shipped_bytes  # the shipped file itself: judged once
        evaluation = shipped if same else evaluate_checkpoint(final, episodes, eval_seed, world=world)
        where = final.relative_to(ROOT) if final.is_relative_to(ROOT) else final
        per_seed.append({"seed": seed, "checkpoint": str(where), "shipped": same, "evaluation": evaluation})
        print(
            f"{team} seed {seed}: " + ", ".join(f"{a} {evaluation[a]['success_rate']:.3f}" for a in ACTIONS), flush=True
        )
    data["recipe"] = {
        "command": f"python benchmarks/teams.py train {team} --seed S",
        "card_command": command,
        "commit": git_commit(),
        "machine": machine(),
        "episodes": episodes,
        "eval_seed": eval_seed,
        "seeds": per_seed,
        "spread": {
            actions: {m: _spread([s["evaluation"][actions][m] for s in per_seed]) for m in METRICS}
            for actions in ACTIONS
        },
    }
    print(f"wrote {write_results(path, data, indent=2)}")
    return data


def candidate(name: str, team: str, seeds: list[int], runs: Path, command: str, conditions: str = "not stated") -> dict:
    """Judge a candidate recipe's seeds on the episodes of ``team``'s card and compare them with
    the card's own recipe seeds (Welch over seeds); writes ``mingle/results/<name>.json`` with
    the arms ``candidate`` and ``shipped``, in the benchmarks' results format."""
    data = json.loads((PRETRAINED / f"{team}.json").read_text())
    recipe = data.get("recipe")
    if not recipe:
        raise ValueError(f"{team}'s card has no recipe seeds to compare with: run `teams.py card {team}` first")
    episodes, eval_seed = recipe["episodes"], recipe["eval_seed"]
    world = load_checkpoint(PRETRAINED / f"{team}.pt")["env_kwargs"]

    def entry(recipe: str, seed: int, checkpoint: Path, evaluation: dict | None = None) -> dict:
        saved = load_checkpoint(checkpoint)
        evaluation = evaluation or evaluate_checkpoint(checkpoint, episodes, eval_seed, world=world)
        print(f"{recipe} seed {seed}: " + ", ".join(f"{a} {evaluation[a]['success_rate']:.3f}" for a in ACTIONS))
        return {
            "seed": seed,
            "checkpoint": str(checkpoint),
            "frames": int(saved.get("frames_total", saved.get("frames", 0))),
            "wall_s": float(saved.get("seconds_total", saved.get("train_seconds", 0.0))),
            "evaluation": evaluation,
        }

    arms = {"candidate": [], "shipped": []}
    for seed in seeds:
        final = seed_dir(runs, name, seed) / RECIPES[name][-1][0] / "checkpoints" / "final.pt"
        if not final.is_file():
            raise ValueError(f"no finished recipe for {name} seed {seed} ({final}): run `teams.py train {name}`")
        arms["candidate"].append(entry(name, seed, final))
    for s in recipe["seeds"]:  # judged on these very episodes when the card was written
        checkpoint = Path(s["checkpoint"])
        checkpoint = checkpoint if checkpoint.is_absolute() else ROOT / checkpoint
        arms["shipped"].append(entry(team, s["seed"], checkpoint, s["evaluation"]))
    results = results_header(
        command,
        max(r["frames"] for r in arms["candidate"]),
        episodes,
        eval_seed,
        candidate={"recipe": name, "steps": RECIPES[name]},
        shipped={"team": team, "signal": data.get("signal"), "card_commit": recipe["commit"]},
        conditions=conditions,
    )
    results["arms"] = {arm: {"seeds": rs, "summary": summarize_arm(rs, episodes)} for arm, rs in arms.items()}
    results["comparison"] = compare_arms("candidate", arms["candidate"], "shipped", arms["shipped"])
    print(f"wrote {write_results(RESULTS / f'{name}.json', results)}")
    return results
