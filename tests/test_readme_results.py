"""README.md's results blocks are written from the results files (tools/readme_results.py)."""

import importlib.util
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("readme_results", ROOT / "tools" / "readme_results.py")
tool = importlib.util.module_from_spec(_spec)
sys.modules["readme_results"] = tool
_spec.loader.exec_module(tool)


def _evaluation(success: float, collision_free: float = 1.0, episodes: int = 10) -> dict:
    return {
        "episodes": float(episodes),
        "success_rate": success,
        "collision_free_rate": collision_free,
        "arrival_rate": 0.75,
        "mean_time_to_goal_s": 12.34,
        "deadlock_rate": 0.1,
    }


def _summary(sampled: float, t_sampled: list, mode: float, t_mode: list) -> dict:
    cf = {"mean": 1.0, "t_interval": [1.0, 1.0]}
    return {
        "sampled": {"success_rate": {"mean": sampled, "t_interval": t_sampled}, "collision_free_rate": cf},
        "mode": {"success_rate": {"mean": mode, "t_interval": t_mode}, "collision_free_rate": cf},
    }


def _comparison() -> dict:
    """Two arms of two seeds each, numbers chosen to format exactly."""

    def seeds(walls: list[float], rates: list[float]) -> list[dict]:
        return [
            {
                "seed": i,
                "frames": 1_200_000,
                "wall_s": w,
                "evaluation": {"sampled": _evaluation(r), "mode": _evaluation(r / 4)},
            }
            for i, (w, r) in enumerate(zip(walls, rates, strict=True))
        ]

    row = {"seeds_per_arm": 2, "welch_interval": [-0.3, 0.1], "detectable_difference": 0.4}
    return {
        "frames_per_run": 1_200_000,
        "episodes": 100,
        "confidence": 0.95,
        "arms": {
            "mappo": {
                "overrides": [],
                "seeds": seeds([300.0, 420.0], [0.25, 0.75]),
                "summary": _summary(0.5, [0.25, 0.75], 0.125, [-0.05, 0.3]),
            },
            "ippo": {
                "overrides": ["algo=ippo"],
                "seeds": seeds([360.0, 390.0], [0.5, 0.7]),
                "summary": _summary(0.6, [0.5, 0.7], 0.15, [0.1, 0.2]),
            },
        },
        "comparison": {
            "arms": ["mappo", "ippo"],
            "metric": "success_rate",
            "confidence": 0.95,
            "power": 0.8,
            "alpha": 0.05,
            "sampled": {**row, "difference": -0.1},
            "mode": {**row, "difference": -0.025, "welch_interval": [-0.05, 0.0], "detectable_difference": 0.05},
        },
    }


def test_the_pages_have_every_block_once_and_each_is_current():
    texts = [page.read_text() for page in tool.PAGES]
    assert sorted(m.group(2) for text in texts for m in tool.BLOCK.finditer(text)) == sorted(tool.BLOCKS)
    for text in texts:
        assert tool.stale(text) == [], "run `python tools/readme_results.py`"
        assert tool.update(text) == text


def test_the_readme_stays_short():
    assert len(tool.README.read_text().splitlines()) <= 200


def test_a_card_gives_the_wilson_interval_of_its_success():
    card = {
        "frames": 1_500_000,
        "train_seconds": 600.0,
        "evaluation": _evaluation(0.2),
        "evaluation_sampled": _evaluation(0.5, collision_free=0.9),
    }
    lines = tool.render("doors-4", card).splitlines()
    # Wilson, 5 of 10 at 95%: centre 0.5, half-width sqrt(z²(0.025 + z²/400)) / (1 + z²/10) = 0.2634
    assert lines[2] == "| sampled from the policy (as trained) | 0.500 [0.237, 0.763] | 0.900 | 0.750 | 12.3 | 0.100 |"
    assert lines[-1] == "Each row: 10 evaluation episodes; trained for 1.5M frames in 600 s (10 min)."


def test_a_card_states_its_training_conditions_and_marks_the_shipped_seed():
    card = {
        "frames": 1_500_000,
        "train_seconds": 600.0,
        "train_conditions": "2 cores shared with one other training",
        "evaluation": _evaluation(0.2),
        "evaluation_sampled": _evaluation(0.5),
        "recipe": {
            "command": "teams.py train x --seed S",
            "episodes": 10,
            "seeds": [
                {"seed": 0, "checkpoint": "teams/x/seed0/final.pt", "shipped": True},
                {"seed": 1, "checkpoint": "teams/x/seed1/final.pt", "shipped": False},
            ],
            "spread": {
                a: {"success_rate": {"mean": 0.5, "seed_std": 0.1, "t_interval": [0.4, 0.6]}}
                for a in ("sampled", "mode")
            },
        },
    }
    text = tool.render("doors-4", card)
    assert "in 600 s (10 min) (2 cores shared with one other training)." in text
    assert "seeds 0 (the shipped team), 1 (" in text


def test_a_comparison_renders_means_intervals_and_the_difference():
    body = tool.render("mappo_vs_ippo", _comparison())
    lines = body.splitlines()
    assert lines[2] == "| MAPPO | 2 | 0.500 [0.250, 0.750] | 0.125 [−0.050, 0.300] | 1.000 [1.000, 1.000] |"
    assert lines[-1] == (
        "1.2M frames per run, 100 unseen evaluation episodes per seed; each cell is the mean over seeds "
        "[95% t-interval]; wall time per run 5.0–7.0 min. MAPPO minus IPPO, success (95% Welch interval over "
        "seeds): −0.100 [−0.300, +0.100] sampled, −0.025 [−0.050, +0.000] by the mode; 2 seeds per arm detect "
        "a difference of 0.400 sampled or 0.050 by the mode with 80% power (two-sided Welch t test, alpha 0.05)."
    )
    assert not re.search(r"-\d", body)  # negatives carry a real minus sign


def test_time_to_competence_rows_per_seed_and_the_goal_verdict():
    data = _comparison()
    data["goal"] = {
        "success_rate/sampled": {
            "target": 0.9,
            "mappo": {"mean": 0.5, "met": False},
            "ippo": {"mean": 0.6, "met": False},
        },
        "collision_free_rate/sampled": {
            "target": 0.95,
            "mappo": {"mean": 1.0, "met": True},
            "ippo": {"mean": 1.0, "met": True},
        },
    }
    body = tool.render("time_to_competence", data)
    assert "| IPPO | 1 | 0.700 | 0.175 | 1.000 |" in body.splitlines()
    assert body.endswith(
        "The goal, on the mean over seeds within 1.2M frames: success sampled ≥ 0.90: MAPPO 0.500 (missed), "
        "IPPO 0.600 (missed); collision-free sampled ≥ 0.95: MAPPO 1.000 (met), IPPO 1.000 (met). "
        "The goal is **missed by every arm**."
    )


def test_shaping_adds_when_training_first_reached_the_target():
    data = _comparison()
    data["arms"] = {"shaped": data["arms"]["mappo"], "sparse": data["arms"]["ippo"]}
    data["comparison"]["arms"] = ["shaped", "sparse"]
    curves = {  # per seed: frames, success, arrivals of its training batches
        "shaped": [([30_000, 60_000], [0.5, 0.75], [0.6, 0.8]), ([30_000, 60_000], [0.72, 0.85], [0.7, 0.9])],
        "sparse": [([30_000, 60_000], [0.0, 0.0], [0.0, 0.0])] * 2,
    }
    for arm, per_seed in curves.items():
        for record, (f, r, a) in zip(data["arms"][arm]["seeds"], per_seed, strict=True):
            record["curve"] = {"frames": f, "success_rate": r, "arrival_rate": a, "collision_free_rate": [1.0, 1.0]}
    body = tool.render("shaping_corridor", data)
    assert body.startswith(tool.render("mappo_vs_ippo", _comparison()).split("\n")[0])
    assert "Shaped minus sparse, success" in body
    assert body.endswith(
        "Shaped training batches reached success 0.7 in 2 of 2 seeds, after 30k–60k frames; "
        "in training no robot of any sparse seed ever reached its goal."
    )
    assert "Potential minus" not in body  # a file without the third arm
    data["potential_comparison"] = {**data["comparison"], "arms": ["potential", "shaped"]}
    assert "Potential minus shaped, success" in tool.render("shaping_corridor", data)
    data["arms"]["sparse"]["seeds"][1]["curve"]["arrival_rate"] = [0.0, 0.1]  # one robot once arrived
    assert tool.render("shaping_corridor", data).endswith("no sparse training batch reached success 0.7.")


def test_a_missing_results_file_says_how_to_measure_it():
    assert tool.render_tuning_doors(None) == (
        "_not measured yet: run `python benchmarks/tuning_doors.py --seeds 1 --frames 3000000 --episodes 500 "
        "--threads 1 --runs benchmarks/checkpoints`_"
    )


def test_an_unknown_block_name_is_an_error_that_lists_the_known_ones():
    with pytest.raises(ValueError, match="known: .*'doors-4'"):
        tool.render("doors-5")
    with pytest.raises(ValueError, match="'doors-5'"):
        tool.update("<!-- results: doors-5 -->\n<!-- /results -->\n")


def test_check_names_a_stale_block_and_writes_nothing(tmp_path, capsys):
    readme = tmp_path / "README.md"
    stale = "Before.\n<!-- results: critic_speed -->\n| old |\n<!-- /results -->\nAfter.\n"
    readme.write_text(stale)
    assert tool.main(["--check"], path=readme) == 1
    assert readme.read_text() == stale and "'critic_speed'" in capsys.readouterr().out
    assert tool.main([], path=readme) == 0
    expected = f"Before.\n<!-- results: critic_speed -->\n{tool.render('critic_speed')}\n<!-- /results -->\nAfter.\n"
    assert readme.read_text() == expected
    assert tool.main(["--check"], path=readme) == 0


def test_a_reproduction_flags_a_difference_beyond_the_tolerance_and_places_the_fresh_seed():
    data = {
        "command": "python benchmarks/reproduce.py x a --seed 0",
        "commit": "abcdef0123",
        "machine": "Some CPU, 2 logical cores",
        "same_machine": True,
        "tolerance": 0.01,
        "rerun": {
            "seed": 0,
            "actions": {
                "sampled": {"published": 0.5, "rerun": 0.5, "difference": 0.0, "within_tolerance": True},
                "mode": {"published": 0.3, "rerun": 0.32, "difference": 0.02, "within_tolerance": False},
            },
        },
        "fresh": {
            "seed": 7,
            "actions": {
                "sampled": {
                    "success_rate": 0.61,
                    "t_interval": [0.4, 0.6],
                    "inside_t_interval": False,
                    "published_range": [0.45, 0.7],
                    "inside_published_range": True,
                }
            },
        },
    }
    body = tool.render("reproduce_mappo_vs_ippo", data)
    assert "| seed 0 again | sampled | 0.500 | 0.500 | +0.000 | yes |" in body
    assert "| seed 0 again | mode | 0.300 | 0.320 | +0.020 | **no** |" in body
    assert "sampled 0.610, outside the arm's t-interval [0.400, 0.600] and inside the published seeds' range" in body
    assert "ran on the results file's machine and thread count: Some CPU" in body


def test_a_reproduction_on_another_cpu_is_held_to_the_published_range_not_the_tolerance():
    rerun = {"published": 0.5, "rerun": 0.56, "difference": 0.06, "within_tolerance": False}
    data = {
        "command": "python benchmarks/reproduce.py x a --seed 0 --tag other",
        "commit": "abcdef0123",
        "machine": "Other CPU, 2 logical cores",
        "same_machine": False,
        "tolerance": 0.01,
        "rerun": {
            "seed": 0,
            "actions": {
                "sampled": {**rerun, "inside_published_range": True},
                "mode": {**rerun, "rerun": 0.9, "difference": 0.4, "inside_published_range": False},
            },
        },
    }
    body = tool.render("reproduce_mappo_vs_ippo", data)
    assert "| run | actions | published | now | difference | inside the published seeds' range |" in body
    assert "| seed 0 again | sampled | 0.500 | 0.560 | +0.060 | yes |" in body
    assert "| seed 0 again | mode | 0.500 | 0.900 | +0.400 | **no** |" in body
    assert "another CPU than the results file's: Other CPU" in body


def test_a_one_seed_candidate_gets_a_row_per_seed_with_wilson_intervals():
    def seed(s, sampled, mode):
        return {
            "seed": s,
            "frames": 12_000_000,
            "evaluation": {"sampled": _evaluation(sampled), "mode": _evaluation(mode)},
        }

    data = {
        "candidate": {"recipe": "cd-fixed"},
        "shipped": {"team": "cd"},
        "episodes": 10,
        "eval_seed": 10_000,
        "command": "teams.py candidate cd-fixed",
        "commit": "abcdef0123",
        "arms": {
            "candidate": {"seeds": [seed(0, 0.5, 0.3)]},
            "shipped": {"seeds": [seed(0, 0.4, 0.3), seed(1, 0.2, 0.1)]},
        },
        "comparison": {"sampled": {"difference": 0.2}, "mode": {"difference": 0.1}},
    }
    lines = tool.render("curriculum-doors-6-fixed", data).splitlines()
    assert lines[2].startswith("| `cd-fixed`, seed 0 | 12M | 0.500 [0.237, 0.763] |")
    assert lines[4].startswith("| `cd` recipe, seed 1 | 12M | 0.200 [")
    assert "1 candidate seed(s) against 2" in lines[-1] and "+0.200 sampled, +0.100 by the mode" in lines[-1]


def test_a_candidate_block_names_its_arms_by_what_each_recipe_changed():
    data = _comparison()
    data["arms"] = {"candidate": data["arms"]["mappo"], "shipped": data["arms"]["ippo"]}
    data["comparison"]["arms"] = ["candidate", "shipped"]
    data |= {"candidate": {"recipe": "d4-mb"}, "shipped": {"team": "d4"}, "command": "teams.py", "commit": "abcdef01"}
    lines = tool.render("doors-4-mb1500", data).splitlines()
    assert lines[2].startswith("| `d4-mb` recipe (minibatch 1,500) | 2 | 0.500 [0.250, 0.750] |")
    assert lines[3].startswith("| `d4` recipe (as shipped, minibatch 6,000) | 2 | 0.600 [")
    assert "`d4-mb` recipe (minibatch 1,500) minus `d4` recipe (as shipped" in lines[-1]
    assert "today's defaults" not in tool.render("doors-4-mb1500", data)
    assert "(today's defaults)" in tool.render("doors-4-fixed", data)  # the earlier block keeps its words


def test_a_pilot_lists_each_seed_and_the_rules_verdict():
    def arm(overrides, rates):
        runs = [{"seed": s, "evaluation": {"sampled": _evaluation(a), "mode": _evaluation(b)}} for s, (a, b) in rates]
        return {"overrides": overrides, "seeds": runs}

    data = {
        "frames_per_run": 3_000_000,
        "episodes": 500,
        "eval_seed": 10_000,
        "selection_rule": "beat base on each seed.",
        "arms": {
            "base": arm(["train.x=1", "log.gif=false"], [(100, (0.8, 0.6)), (101, (0.7, 0.5))]),
            "price": arm(["train.x=1", "+env.reward.p=0.1"], [(101, (0.75, 0.6)), (100, (0.9, 0.7))]),
        },
        "confirm": {"price": True},
    }
    lines = tool.render("parked_pilot", data).splitlines()
    assert (
        lines[0]
        == "| arm | overrides beyond base | seed 100: sampled / mode | seed 101: sampled / mode | to fresh seeds |"
    )
    assert lines[2] == "| base | — | 0.800 / 0.600 | 0.700 / 0.500 | base |"
    assert (
        lines[3] == "| price | `+env.reward.p=0.1` | 0.900 / 0.700 | 0.750 / 0.600 | **yes** |"
    )  # by seed, not by order
    assert lines[-1].endswith("The rule: beat base on each seed.")


def test_golden_drift_lists_each_teams_largest_gaps():
    team = {
        "actions": 7.4e-5,
        "returns": 0.63,
        "early_returns": 0.0,
        "success_episodes_differing": 1,
        "contacts_episodes_differing": 0,
    }
    data = {
        "command": "python benchmarks/golden_drift.py",
        "commit": "abcdef0123",
        "machine": "AMD EPYC, 2 logical cores",
        "threads": 1,
        "recorded_on": "Intel Xeon",
        "teams": {"doors-4": team},
    }
    body = tool.render("golden_drift", data)
    assert "| `doors-4` | 7.4e-05 | 0.63 | 0.0e+00 | 1 | 0 |" in body
    assert "AMD EPYC against records made on Intel Xeon" in body


def test_the_goal_status_names_the_best_recipe_of_several():
    def arm(overrides: list[str]) -> dict:
        return {"overrides": overrides, "seeds": [{"seed": 0}, {"seed": 1}]}

    earlier, chosen = ["train.minibatch_size=6000"], ["train.minibatch_size=6000", "train.epochs=6"]
    data = {
        "arms": {"default": arm(["train.epochs=4"]), "earlier": arm(earlier), "chosen": arm(chosen)},
        "goal": {
            "success_rate/sampled": {
                "target": 0.9,
                **{"default": {"mean": 0.7, "met": False}, "earlier": {"mean": 0.85, "met": False}},
                "chosen": {"mean": 0.83, "met": False},
            },
            "success_rate/mode": {
                "target": 0.8,
                **{"default": {"mean": 0.6, "met": False}, "earlier": {"mean": 0.72, "met": False}},
                "chosen": {"mean": 0.81, "met": True},
            },
        },
        "frames_per_run": 3_000_000,
        "episodes": 500,
        "command": "python x.py",
        "commit": "abcdef0123",
    }
    body = tool.render_goal_status(data)  # chosen's means add up to more (1.64 against 1.57)
    assert "(`chosen`)" in body and body.startswith("**Not met yet**")
    assert "success sampled ≥ 0.90: 0.830 (default 0.700; `earlier` 0.850)" in body
    data["arms"]["earlier"]["overrides"] = []  # earlier is now today's configuration
    body = tool.render_goal_status(data)
    assert "success by the mode ≥ 0.80: 0.810 (the earlier default 0.600; today's default `earlier` 0.720)" in body
    data["goal"]["success_rate/sampled"]["chosen"]["mean"] = 0.5  # now earlier is best, and it is today's
    assert "(`earlier`, now the default)" in tool.render_goal_status(data)


def test_a_sentence_opening_with_an_arm_name_keeps_its_case():
    assert (
        tool._sentences("mb_1500 minus default, success", "three seeds")
        == "mb_1500 minus default, success. Three seeds."
    )
