"""The comparison harness (mingle.judging.harness) end to end on a tiny budget: training,
reuse of finished seeds, evaluation, the results file, its summaries and the command line."""

import csv
import importlib.util
import json
import re
import shlex
import shutil
import statistics
import subprocess
from pathlib import Path

import pytest
import torch

import mingle
from mingle.judging import harness
from mingle.judging import results as provenance
from mingle.training.evaluation import json_safe

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"

# one robot in the open world with a wide goal: successes vary between seeds even untrained
TINY = [
    "env.layout=open",
    "env.n_agents=1",
    "env.num_envs=8",
    "env.max_steps=40",
    "+env.goal_radius=1.5",
    "train.frames_per_batch=320",
    "train.minibatch_size=160",
    "train.epochs=2",
    "algo.num_cells=32",
    "log.progress=false",
    "log.tensorboard=false",
]
ARMS = {"mappo": ["algo=mappo", *TINY], "ippo": ["algo=ippo", *TINY]}
FRAMES, EPISODES = 960, 20


class Counter:
    """Wraps mingle.train and records the run folder of every training it starts."""

    def __init__(self, train) -> None:
        self.train, self.runs = train, []

    def __call__(self, cfg, *args, **kwargs):
        self.runs.append(f"{cfg.log.dir}/{cfg.log.name}")
        return self.train(cfg, *args, **kwargs)


@pytest.fixture(scope="module", autouse=True)
def one_thread():
    """Tiny networks and batches: one thread is faster, much faster on a busy machine."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


@pytest.fixture(scope="module")
def first(tmp_path_factory):
    root = tmp_path_factory.mktemp("compare")
    counter = Counter(mingle.train)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(harness, "train", counter)
        results = run(root)
    return root, results, counter.runs


def run(root: Path, **kwargs) -> dict:
    args = {"episodes": EPISODES, "compare": ("mappo", "ippo"), "runs": root / "runs", "command": "python x.py"}
    args |= {"threads": 1, "results_dir": root / "results", "plots_dir": root / "plots", **kwargs}
    return harness.run_comparison("tiny", ARMS, 2, FRAMES, **args)


def no_nan(token: str):
    raise AssertionError(f"not valid JSON: {token}")


def test_results_file_has_the_documented_format(first):
    root, results, trained = first
    assert sorted(trained) == sorted(f"{root / 'runs' / 'tiny' / a}/seed{s}" for a in ARMS for s in (0, 1))
    on_disk = json.loads((root / "results" / "tiny.json").read_text(), parse_constant=no_nan)
    assert on_disk == results
    assert list(results) == [
        "command",
        "commit",
        "frames_per_run",
        "machine",
        "threads",
        "episodes",
        "eval_seed",
        "confidence",
        "judged_in",
        "conditions",
        "arms",
        "comparison",
    ]
    assert results["command"] == "python x.py"
    assert re.fullmatch(r"[0-9a-f]{40}(-dirty)?", results["commit"])
    assert (results["frames_per_run"], results["episodes"], results["eval_seed"]) == (FRAMES, EPISODES, 10_000)
    assert isinstance(results["threads"], int) and results["threads"] >= 1 and "logical cores" in results["machine"]
    assert list(results["arms"]) == ["mappo", "ippo"]
    for arm, data in results["arms"].items():
        assert data["overrides"] == ARMS[arm]
        assert [r["seed"] for r in data["seeds"]] == [0, 1]
        for record in data["seeds"]:
            saved = mingle.load_checkpoint(root / "runs" / "tiny" / arm / f"seed{record['seed']}/checkpoints/final.pt")
            assert saved["config"]["algo"]["name"] == arm and saved["config"]["seed"] == record["seed"]
            assert record["frames"] == FRAMES == saved["frames_total"]
            assert record["wall_s"] == saved["seconds_total"] > 0
            assert set(record["evaluation"]) == {"sampled", "mode"}
            for metrics in record["evaluation"].values():
                assert metrics["episodes"] == EPISODES
                assert {"success_rate", "collision_free_rate", "mean_return", "deadlock_rate"} <= set(metrics)
    assert (root / "plots" / "tiny.png").stat().st_size > 10_000


def test_evaluation_is_the_policy_on_unseen_episodes(first):
    root, results, _ = first
    checkpoint = root / "runs" / "tiny" / "ippo" / "seed1" / "checkpoints" / "final.pt"
    env = mingle.make_env(num_envs=EPISODES, seed=10_000, **mingle.load_checkpoint(checkpoint)["env_kwargs"])
    policy = mingle.load_policy(checkpoint, env=env)
    record = results["arms"]["ippo"]["seeds"][1]["evaluation"]

    def as_filed(metrics: dict) -> dict:  # a results file holds an undefined value (nan) as null
        return {k: None if v != v else v for k, v in metrics.items()}

    for actions, deterministic in (("mode", True), ("sampled", False)):
        again = mingle.evaluate(policy, env, EPISODES, seed=10_000, deterministic=deterministic)
        assert record[actions] == pytest.approx(as_filed(again))


def test_judge_in_evaluates_every_policy_in_the_world_it_names(first, tmp_path):
    root, own, _ = first
    strict = [o.replace("goal_radius=1.5", "goal_radius=0.2") for o in TINY]  # a smaller goal than 1.5 m
    results = run(root, eval_only=True, judge_in=strict, results_dir=tmp_path, plots_dir=tmp_path)
    world = mingle.training.env_kwargs(mingle.config(strict))
    assert results["judged_in"] == world and own["judged_in"] is None
    checkpoint = root / "runs" / "tiny" / "mappo" / "seed0" / "checkpoints" / "final.pt"
    env = mingle.make_env(num_envs=EPISODES, seed=10_000, **world)
    expected = mingle.evaluate(mingle.load_policy(checkpoint, env=env), env, EPISODES, seed=10_000, deterministic=True)
    expected = json_safe(expected)  # as the results file stores it: nan (nobody arrived) as None
    assert results["arms"]["mappo"]["seeds"][0]["evaluation"]["mode"] == pytest.approx(expected)
    assert expected != pytest.approx(own["arms"]["mappo"]["seeds"][0]["evaluation"]["mode"])


def test_summaries_are_what_the_seeds_give(first):
    _, results, _ = first
    varied = False
    for data in results["arms"].values():
        assert data["summary"]["seeds"] == 2
        for actions in ("sampled", "mode"):
            for metric in ("success_rate", "collision_free_rate"):
                values = [r["evaluation"][actions][metric] for r in data["seeds"]]
                row = data["summary"][actions][metric]
                t = mingle.judging.t_interval(values)
                assert row["mean"] == pytest.approx(statistics.fmean(values))
                assert row["t_interval"] == pytest.approx([t.low, t.high])
                assert row["seed_std"] == pytest.approx(statistics.stdev(values))
                successes = sum(round(v * EPISODES) for v in values)
                pooled = mingle.judging.wilson_interval(successes, 2 * EPISODES)
                assert row["pooled"] == pytest.approx(
                    {
                        "rate": pooled.mean,
                        "low": pooled.low,
                        "high": pooled.high,
                        "successes": successes,
                        "episodes": 40,
                    }
                )
                varied |= row["seed_std"] > 0
    assert varied  # the check above is not all zeros
    comparison = results["comparison"]
    assert comparison["arms"] == ["mappo", "ippo"] and comparison["metric"] == "success_rate"
    for actions in ("sampled", "mode"):
        a = [r["evaluation"][actions]["success_rate"] for r in results["arms"]["mappo"]["seeds"]]
        b = [r["evaluation"][actions]["success_rate"] for r in results["arms"]["ippo"]["seeds"]]
        row = comparison[actions]
        w = mingle.judging.welch_interval(a, b)
        assert row["difference"] == pytest.approx(statistics.fmean(a) - statistics.fmean(b))
        assert row["welch_interval"] == pytest.approx([w.low, w.high])
        sigma = ((statistics.variance(a) + statistics.variance(b)) / 2) ** 0.5
        assert row["seed_std"] == pytest.approx(sigma) and row["seeds_per_arm"] == 2
        if sigma > 0:
            assert row["detectable_difference"] == pytest.approx(mingle.judging.detectable_difference(sigma, 2))
            assert row["statement"].startswith(f"with 2 seeds per arm and seed spread {sigma:.3f}")
            assert "80% power" in row["statement"]
        else:
            assert row["detectable_difference"] is None


def test_a_rerun_skips_finished_seeds_and_restarts_an_unfinished_one(first, monkeypatch):
    root, results, _ = first
    runs = root / "runs" / "tiny"
    finals = {p: p.stat().st_mtime_ns for p in runs.glob("*/seed*/checkpoints/final.pt")}
    assert len(finals) == 4
    counter = Counter(mingle.train)
    monkeypatch.setattr(harness, "train", counter)
    again = run(root)
    assert counter.runs == []
    assert {p: p.stat().st_mtime_ns for p in finals} == finals
    assert again["arms"] == results["arms"]  # the same checkpoints, the same unseen episodes

    unfinished = runs / "mappo" / "seed1"
    (unfinished / "checkpoints" / "final.pt").unlink()  # as if interrupted
    (unfinished / "stale.txt").write_text("from the interrupted run")
    for arm in ARMS:
        for seed in (0, 1):
            final, trained = harness.train_seed("tiny", arm, ARMS[arm], seed, FRAMES, root / "runs")
            assert final.is_file() and trained == (final.parent.parent == unfinished)
    assert counter.runs == [str(unfinished)]
    assert not (unfinished / "stale.txt").exists()  # started afresh
    kept = {p: t for p, t in finals.items() if unfinished not in p.parents}
    assert len(kept) == 3 and {p: p.stat().st_mtime_ns for p in kept} == kept


def test_an_interrupted_run_with_a_training_state_is_resumed(tmp_path, monkeypatch):
    from mingle.training.callbacks import Callback

    class Stop(Callback):
        def on_iteration_end(self, trainer, row):
            if len(trainer.history) == 2:
                raise KeyboardInterrupt

    args = harness.run_overrides([*ARMS["mappo"], "log.checkpoint_every=1"], 0, FRAMES, tmp_path, "tiny", "mappo")
    folder = harness.run_dir(tmp_path, "tiny", "mappo", 0)
    with pytest.raises(KeyboardInterrupt):
        mingle.train(mingle.config(args), callbacks=[Stop()])
    other = harness.run_overrides([*ARMS["ippo"], "log.checkpoint_every=1"], 0, FRAMES, tmp_path, "tiny", "mappo")
    with pytest.raises(ValueError, match="another configuration"):
        harness.train_run(folder, other)  # checked before it goes on
    counter, resumed, real = Counter(mingle.train), [], mingle.resume
    monkeypatch.setattr(harness, "train", counter)
    monkeypatch.setattr(harness, "resume", lambda f: resumed.append(f) or real(f))
    assert harness.train_run(folder, args) is True
    assert counter.runs == [] and resumed == [folder]
    history = mingle.load_checkpoint(folder / "checkpoints" / "final.pt")["history"]
    assert [h["frames"] for h in history] == [320, 640, 960]
    assert harness.train_run(folder, args) is False  # finished now: reused


def test_a_finished_run_of_another_configuration_is_not_reused(first, monkeypatch):
    root, _, _ = first
    counter = Counter(mingle.train)
    monkeypatch.setattr(harness, "train", counter)
    with pytest.raises(ValueError, match=r"another configuration \(train\.frames: 960 there, 640 here\)"):
        harness.run_comparison("tiny", ARMS, 2, 640, episodes=EPISODES, runs=root / "runs")
    with pytest.raises(ValueError, match=r"train\.frames: 960 there, 640 here"):
        harness.run_comparison("tiny", ARMS, 2, 640, episodes=EPISODES, runs=root / "runs", eval_only=True)
    assert counter.runs == []
    folder = root / "runs" / "tiny" / "mappo" / "seed0"
    args = harness.run_overrides(ARMS["ippo"], 0, FRAMES, root / "runs", "tiny", "mappo")
    with pytest.raises(ValueError, match=r"algo\.name: 'mappo' there, 'ippo' here"):
        harness.check_run(folder, args)
    args = harness.run_overrides([*ARMS["mappo"], "log.checkpoint_every=3"], 0, FRAMES, "elsewhere", "tiny", "mappo")
    harness.check_run(folder, args)  # where and how often it logged is not the recipe


def test_eval_only_trains_nothing_and_needs_every_run(first, monkeypatch):
    root, results, _ = first
    counter = Counter(mingle.train)
    monkeypatch.setattr(harness, "train", counter)
    with pytest.raises(ValueError, match=r"eval_only: no finished run .*seed2"):
        harness.run_comparison("tiny", ARMS, 3, FRAMES, episodes=EPISODES, runs=root / "runs", eval_only=True)
    assert counter.runs == [] and not (root / "runs" / "tiny" / "mappo" / "seed2").exists()


def test_train_only_trains_the_missing_seeds_and_writes_nothing(first, monkeypatch, tmp_path):
    root, _, _ = first
    counter = Counter(mingle.train)
    monkeypatch.setattr(harness, "train", counter)
    monkeypatch.setattr(harness, "RESULTS", tmp_path)
    runs = tmp_path / "runs"
    shutil.copytree(root / "runs" / "tiny", runs / "tiny")  # seeds 0 and 1 of both arms, finished
    argv = ["--seeds", "3", "--frames", str(FRAMES), "--threads", "1", "--arms", "ippo", "--runs", str(runs)]
    assert harness.cli("tiny", ARMS, argv=[*argv, "--train-only"]) == {}
    assert counter.runs == [f"{runs}/tiny/ippo/seed2"]  # only the missing seed of the chosen arm
    assert not list(tmp_path.glob("*.json"))


def test_command_line_records_its_command(first, monkeypatch, capsys):
    root, _, _ = first
    counter = Counter(mingle.train)
    monkeypatch.setattr(harness, "train", counter)
    monkeypatch.setattr(harness, "RESULTS", root / "cli")
    monkeypatch.setattr(harness, "PLOTS", root / "cli")
    with pytest.raises(SystemExit):
        harness.cli("tiny", ARMS, argv=["--episodes", "20"])
    assert "--episodes must be >= 200" in capsys.readouterr().err
    argv = ["--seeds", "1", "--frames", str(FRAMES), "--episodes", "200", "--threads", "1", "--arms", "ippo"]
    out = harness.cli(
        "tiny",
        ARMS,
        compare=("mappo", "ippo"),
        argv=[*argv, "--runs", str(root / "runs"), "--eval-only", "--conditions", "one other training alongside"],
    )
    assert counter.runs == []
    expected = f"python benchmarks/tiny.py --seeds 1 --frames {FRAMES} --episodes 200 --eval-seed 10000 --threads 1"
    assert out["command"] == f"{expected} --arms ippo --runs {root / 'runs'}"  # all but --eval-only, --conditions
    assert out["conditions"] == "one other training alongside"
    assert out["threads"] == 1 and out["episodes"] == 200 and list(out["arms"]) == ["ippo"]
    summary = out["arms"]["ippo"]["summary"]["mode"]["success_rate"]
    assert summary["t_interval"] is None and summary["seed_std"] is None  # one seed: no spread to speak of
    assert summary["pooled"]["episodes"] == 200
    assert out["comparison"] is None  # mappo was left out
    assert json.loads((root / "cli" / "tiny.json").read_text()) == out
    assert (root / "cli" / "tiny.png").is_file()
    assert "ippo       mode" in capsys.readouterr().out


def test_compute_rows_are_the_wall_times_the_results_file_records():
    from mingle.judging import compute_rows, compute_table

    results = mingle.judging.benchmark_results("time_to_competence")
    rows = compute_rows(["time_to_competence", "critic_speed"])  # the second is no comparison: skipped
    assert [r["arm"] for r in rows] == list(results["arms"])
    for row in rows:
        minutes = [s["wall_s"] / 60 for s in results["arms"][row["arm"]]["seeds"]]
        assert (row["minutes_min"], row["minutes_max"]) == (min(minutes), max(minutes))
        assert row["frames_per_run"] == results["frames_per_run"] and row["seeds"] == len(minutes)
    table = compute_table(["time_to_competence"]).splitlines()
    assert len(table) == 2 + len(rows) and f"{min(minutes):.1f}" in table[-1]


def test_the_books_compute_table_is_up_to_date():
    spec = importlib.util.spec_from_file_location("compute_table", BENCHMARKS.parent / "tools" / "compute_table.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    assert tool.OUT.read_text() == tool.render(), "run `python tools/compute_table.py`"


def test_a_recorded_command_parses_back_to_the_same_arguments():
    # an argument with spaces must stay one argument when the command is pasted into a shell
    argv = ["candidate", "x", "--seeds", "0", "1", "--conditions", "two runs at once"]
    line = provenance.command_line("benchmarks/teams.py", argv)
    assert shlex.split(line) == ["python", "benchmarks/teams.py", *argv]


@pytest.mark.parametrize(
    "argv",
    [
        ["candidate", "x", "--conditions", "two runs at once", "--seeds", "0"],
        ["candidate", "x", "--conditions=two runs at once", "--seeds", "0"],
    ],
)
def test_a_dropped_option_leaves_with_its_value(argv):
    line = provenance.command_line("benchmarks/teams.py", argv, drop=("--conditions",))
    assert line == "python benchmarks/teams.py candidate x --seeds 0"


def _log(root, arm: str, seed: int) -> list[dict]:
    """The rows of one tiny run's ``progress.csv``."""
    with open(root / "runs" / "tiny" / arm / f"seed{seed}" / "progress.csv") as f:
        return list(csv.DictReader(f))


def test_each_seed_carries_its_training_curve(first):
    root, results, _ = first
    for arm, data in results["arms"].items():
        for record in data["seeds"]:
            rows = _log(root, arm, record["seed"])
            curve = record["curve"]
            assert list(curve) == ["frames", "success_rate", "arrival_rate", "collision_free_rate"]
            assert curve["frames"] == [float(r["frames"]) for r in rows]
            assert curve["frames"][-1] == record["frames"] == FRAMES
            assert curve["success_rate"] == pytest.approx([float(r["success_rate"]) for r in rows])


def test_out_keeps_the_kits_results_and_finish_adds_fields_before_writing(first, monkeypatch, tmp_path):
    root, _, _ = first
    monkeypatch.setattr(harness, "RESULTS", tmp_path / "kit-results")  # must stay untouched
    monkeypatch.setattr(harness, "PLOTS", tmp_path / "kit-plots")
    seen = {}

    def finish(results, plots):
        seen["plots"] = plots
        results["extra"] = {"arms": list(results["arms"])}

    argv = ["--seeds", "2", "--frames", str(FRAMES), "--episodes", "200", "--threads", "1"]
    argv += ["--runs", str(root / "runs"), "--eval-only", "--out", str(tmp_path / "mine")]
    out = harness.cli("tiny", ARMS, argv=argv, finish=finish)
    assert not (tmp_path / "kit-results").exists() and not (tmp_path / "kit-plots").exists()
    assert seen["plots"] == tmp_path / "mine"
    on_disk = json.loads((tmp_path / "mine" / "tiny.json").read_text())
    assert on_disk["extra"] == {"arms": ["mappo", "ippo"]} == out["extra"]
    assert (tmp_path / "mine" / "tiny.png").is_file()
    assert "--out" not in out["command"]


def test_a_curriculum_runs_stages_are_recorded_from_its_log(first, tmp_path):
    root, _, _ = first
    runs = tmp_path / "runs"
    shutil.copytree(root / "runs", runs)
    log = runs / "tiny" / "mappo" / "seed0" / "curriculum.csv"
    log.write_text("stage,name,frames,reason\n0,two,0,start\n1,four,640,rolling success 0.61\n")
    out = run(tmp_path, eval_only=True, runs=runs)
    staged = out["arms"]["mappo"]["seeds"][0]
    assert staged["stages"] == [{"name": "two", "frames": 0}, {"name": "four", "frames": 640}]
    assert all("stages" not in r for a in out["arms"].values() for r in a["seeds"] if r is not staged)
    assert staged["curve"]["frames"][-1] == FRAMES  # the same log gives the curve


def test_the_commit_is_dirty_for_changed_code_but_not_for_a_run_folder_in_training(tmp_path, monkeypatch):
    def git(*args):
        subprocess.run(["git", *args], cwd=tmp_path, check=True, capture_output=True)

    (tmp_path / "benchmarks" / "checkpoints").mkdir(parents=True)
    (tmp_path / "benchmarks" / "checkpoints" / "progress.csv").write_text("frames\n0\n")
    (tmp_path / "kit.py").write_text("x = 1\n")
    git("init", "-q")
    git("add", ".")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "start")
    monkeypatch.setattr(provenance, "ROOT", tmp_path)
    clean = provenance.git_commit()
    assert re.fullmatch(r"[0-9a-f]{40}", clean)
    (tmp_path / "benchmarks" / "checkpoints" / "progress.csv").write_text("frames\n0\n100\n")  # a training writes
    assert provenance.git_commit() == clean
    (tmp_path / "kit.py").write_text("x = 2\n")
    assert provenance.git_commit() == clean + "-dirty"


def test_a_training_curve_leaves_out_batches_that_ended_no_episode():
    # a 150-step batch of a 300-step episode: every other batch ends none, and its rates are of
    # half-run episodes (success 0), which would draw a saw-tooth
    rows = [
        {"frames": 30_000.0 * (i + 1), "mean_episode_reward": float("nan") if i % 2 == 0 else 20.0}
        | {"success_rate": 0.0 if i % 2 == 0 else 0.5 + i / 100, "arrival_rate": 0.0, "collision_free_rate": 1.0}
        for i in range(6)
    ]
    curve = harness.training_curve(rows)
    assert curve["frames"] == [60_000.0, 120_000.0, 180_000.0]
    assert curve["success_rate"] == [0.51, 0.53, 0.55]
    aligned = [dict(r, mean_episode_reward=1.0) for r in rows]  # whole episodes: every batch kept
    assert len(harness.training_curve(aligned)["frames"]) == 6


def test_each_seed_carries_the_medians_of_its_late_update_diagnostics(first):
    root, results, _ = first
    for arm, data in results["arms"].items():
        for record in data["seeds"]:
            rows = _log(root, arm, record["seed"])
            late = rows[len(rows) // 2 :]
            assert set(record["diagnostics"]) == set(harness.DIAGNOSTICS)
            for key, value in record["diagnostics"].items():
                assert value == pytest.approx(statistics.median(float(r[key]) for r in late))


def test_update_diagnostics_are_medians_of_the_second_half():
    history = [
        {"kl_approx": k, "clip_fraction": 0.1, "explained_variance": 0.5, "entropy": 1.0} for k in (9, 9, 1, 3, 2)
    ]
    out = harness.update_diagnostics(history)  # the last three iterations: 1, 3, 2
    assert out["kl_approx"] == 2 and out["clip_fraction"] == 0.1
    assert harness.update_diagnostics([{"kl_approx": float("nan")}, {"kl_approx": float("nan")}]) == {}
