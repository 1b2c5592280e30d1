"""The shipped teams' recipes (mingle/judging/teams.py): each replayed step configures training as
the shipped team's own run did, the chain hands each step the last one's checkpoint, and
the card's spread is computed over the listed seeds."""

import json
from pathlib import Path

import pytest
from omegaconf import OmegaConf

import mingle
from mingle.judging import METRICS, teams
from mingle.judging.harness import _flat  # the harness's own flattening, as its check_run uses
from mingle.training.evaluation import json_safe


@pytest.mark.parametrize(("team", "step"), [("doors-4", "stage2"), ("curriculum-doors-6", "final")])
def test_last_step_configures_training_as_the_shipped_run(team, step, tmp_path):
    template = dict(teams.RECIPES[team])[step]
    overrides = teams.step_overrides(team, step, template, 0, tmp_path, Path("previous.pt"))
    wanted = _flat(OmegaConf.to_container(mingle.config(overrides), resolve=True))
    shipped = _flat(mingle.load_checkpoint(team)["config"])
    ignored = ("log.", "train.init")  # where it logged, and where its predecessor lay on that machine
    shared = [k for k in wanted.keys() & shipped.keys() if not k.startswith(ignored)]
    assert len(shared) > 30
    differ = {k: (wanted[k], shipped[k]) for k in shared if wanted[k] != shipped[k]}
    assert differ == {}
    assert wanted["train.init"] == "previous.pt"


def test_the_earlier_signal_and_step_size_are_pinned_in_every_step_of_the_shipped_recipes():
    for team in ("doors-4-original", "curriculum-doors-6"):
        for step, template in teams.RECIPES[team]:
            cfg = mingle.config(teams.step_overrides(team, step, template, 0, Path("runs"), Path("x.pt")))
            assert cfg.env.horizon_as_terminal is True, (team, step)
            assert cfg.env.reward.distance_progress == 10.0, (team, step)
            assert (cfg.train.lr, cfg.train.entropy_coeff) == (3e-4, 1e-2), (team, step)


def test_the_shipped_doors_4_recipe_is_todays_default_configuration_but_its_minibatch(tmp_path):
    today = _flat(OmegaConf.to_container(mingle.config(["seed=3"]), resolve=True))
    assert today["train.minibatch_size"] == 1500
    today["train.minibatch_size"] = 6000  # OLD_MINIBATCH: what the shipped team was trained with
    for step, template in teams.RECIPES["doors-4"]:
        cfg = mingle.config(teams.step_overrides("doors-4", step, template, 3, tmp_path, Path("x.pt")))
        wanted = _flat(OmegaConf.to_container(cfg, resolve=True))
        differ = {k for k in today if not k.startswith("log.") and wanted[k] != today[k]}
        assert differ == ({"train.init"} if step == "stage2" else set()), step
        assert cfg.env.horizon_as_terminal is False and "distance_progress" not in cfg.env.reward


def test_the_mb1500_candidate_differs_from_the_shipped_doors_4_recipe_only_in_its_minibatch(tmp_path):
    for (step, shipped), (same, candidate) in zip(
        teams.RECIPES["doors-4"], teams.RECIPES["doors-4-mb1500"], strict=True
    ):
        assert step == same
        one, other = (
            _flat(
                OmegaConf.to_container(
                    mingle.config(teams.step_overrides(t, step, r, 3, tmp_path, Path("x.pt"))), resolve=True
                )
            )
            for t, r in (("doors-4", shipped), ("doors-4-mb1500", candidate))
        )
        differ = {k: (one[k], other[k]) for k in one if not k.startswith("log.") and one[k] != other[k]}
        assert differ == {"train.minibatch_size": (6000, 1500)}, step


def test_seed_zero_falls_back_to_the_shipped_team_and_the_chain_uses_its_own_seed(tmp_path):
    assert teams.final_of(tmp_path, "doors-4", 0) == teams.PRETRAINED / "doors-4.pt"
    assert (
        teams.final_of(tmp_path, "doors-4", 1) == tmp_path / "doors-4" / "seed1" / "stage2" / "checkpoints" / "final.pt"
    )
    first = dict(teams.RECIPES["curriculum-doors-6"])["cd6-a"]
    overrides = teams.step_overrides("curriculum-doors-6", "cd6-a", first, 2, tmp_path, None)
    original = tmp_path / "doors-4-original" / "seed2" / "stage2" / "checkpoints" / "final.pt"
    assert f"train.init={original}" in overrides  # the curriculum starts from the earlier-signal team
    assert "seed=2" in overrides
    last = dict(teams.RECIPES["curriculum-doors-6"])["final"]
    assert "seed=1" in teams.step_overrides("curriculum-doors-6", "final", last, 0, tmp_path, None)


def test_a_recipe_that_is_not_shipped_has_no_fallback(tmp_path):
    assert teams.final_of(tmp_path, "doors-4-original", 0) == (
        tmp_path / "doors-4-original" / "seed0" / "stage2" / "checkpoints" / "final.pt"
    )


def test_the_kept_original_team_was_trained_under_the_earlier_signal():
    kept = mingle.load_checkpoint(teams.final_of(teams.ROOT / "benchmarks/checkpoints/teams", "doors-4-original", 0))
    # from before the signal's options existed, with the earlier step size (tests/test_golden.py
    # checks that it acts as the team shipped under this name did)
    assert kept["config"]["train"]["lr"] == 3e-4 and "horizon_as_terminal" not in kept["config"]["env"]
    shipped = mingle.load_checkpoint("doors-4")["config"]
    assert shipped["env"]["horizon_as_terminal"] is False and shipped["train"]["lr"] != 3e-4


def test_spread_over_seeds():
    spread = teams._spread([0.8, 0.9, 1.0])
    assert spread["mean"] == pytest.approx(0.9)
    assert spread["seed_std"] == pytest.approx(0.1)
    low, high = spread["t_interval"]
    assert low == pytest.approx(0.9 - 4.302653 * 0.1 / 3**0.5, abs=1e-4) and high > 1.0
    assert teams._spread([0.5])["t_interval"] is None


def test_the_curriculum_team_continues_under_the_fixed_signal_in_its_own_world(tmp_path):
    (step, template), *more = teams.RECIPES["curriculum-doors-6-fixed"]
    assert more == []
    cfg = mingle.config(teams.step_overrides("curriculum-doors-6-fixed", step, template, 0, tmp_path, None))
    assert cfg.train.init == str(teams.PRETRAINED / "curriculum-doors-6.pt") and cfg.train.init_critic is False
    assert cfg.env.horizon_as_terminal is False and "distance_progress" not in cfg.env.reward
    shipped = mingle.load_checkpoint("curriculum-doors-6")
    world = {k: v for k, v in mingle.training.env_kwargs(cfg).items() if k in shipped["env_kwargs"]}
    assert world == shipped["env_kwargs"]  # the world the team was trained and is judged in
    old = shipped["config"]["train"]  # its last run's step size, entropy bonus and their schedule
    assert (cfg.train.lr, cfg.train.entropy_coeff, cfg.train.lr_final) == (old["lr"], old["entropy_coeff"], 0.0)
    assert old["lr_final"] == 0


def test_a_candidate_is_judged_on_the_cards_episodes_against_the_cards_seeds(tmp_path, monkeypatch):
    tiny = ["env.layout=open", "env.n_agents=1", "env.num_envs=8", "env.max_steps=40", "+env.goal_radius=1.5"]
    tiny += ["train.frames=640", "train.frames_per_batch=320", "train.minibatch_size=160", "train.epochs=1"]
    tiny += ["algo.num_cells=32", "log.progress=false", "log.tensorboard=false"]
    monkeypatch.setitem(teams.RECIPES, "tiny", [("only", tiny)])
    runs, shipped = tmp_path / "runs", tmp_path / "pretrained"
    for seed in (0, 1):
        teams.train("tiny", seed, runs)
    shipped.mkdir()
    team = teams.seed_dir(runs, "tiny", 0) / "only" / "checkpoints" / "final.pt"
    (shipped / "team.pt").write_bytes(team.read_bytes())
    episodes, eval_seed = 16, 10_000
    metrics = METRICS

    def judged(sampled: float, mode: float) -> dict:  # a card's evaluation of one recipe seed
        return {
            a: {m: rate if m == "success_rate" else 0.5 for m in metrics}
            for a, rate in (("sampled", sampled), ("mode", mode))
        }

    card_seeds = [
        {"seed": 0, "checkpoint": str(team), "evaluation": judged(0.5, 0.25)},
        {"seed": 1, "checkpoint": str(team), "evaluation": judged(0.75, 0.5)},
    ]
    recipe = {"episodes": episodes, "eval_seed": eval_seed, "commit": "abc", "seeds": card_seeds}
    card = {"signal": "original", "recipe": recipe}
    (shipped / "team.json").write_text(json.dumps(card))
    monkeypatch.setattr(teams, "PRETRAINED", shipped)
    monkeypatch.setattr(teams, "RESULTS", tmp_path)
    results = teams.candidate("tiny", "team", [0, 1], runs, "python teams.py candidate tiny")
    assert json.loads((tmp_path / "tiny.json").read_text())["arms"].keys() == {"candidate", "shipped"}
    again = teams.evaluate_checkpoint(
        teams.seed_dir(runs, "tiny", 1) / "only" / "checkpoints" / "final.pt",
        episodes,
        eval_seed,
        world=mingle.load_checkpoint(team)["env_kwargs"],
    )
    # the card's episodes, afresh (nan, an undefined metric, is not equal to itself: compared as null)
    assert json_safe(results["arms"]["candidate"]["seeds"][1]["evaluation"]) == json_safe(again)
    assert [s["evaluation"] for s in results["arms"]["shipped"]["seeds"]] == [s["evaluation"] for s in card_seeds]
    mean = sum(s["evaluation"]["sampled"]["success_rate"] for s in results["arms"]["candidate"]["seeds"]) / 2
    assert results["comparison"]["sampled"]["difference"] == pytest.approx(mean - 0.625)
    assert results["arms"]["candidate"]["seeds"][0]["frames"] == 640


def test_each_card_names_the_signal_its_team_was_trained_under():
    for name in mingle.list_pretrained():
        card = json.loads((teams.PRETRAINED / f"{name}.json").read_text())
        env = mingle.load_checkpoint(name)["config"]["env"]
        fixed = env.get("horizon_as_terminal") is False and "distance_progress" not in env.get("reward", {})
        assert card["signal"].split(":")[0] == ("fixed" if fixed else "original"), name
