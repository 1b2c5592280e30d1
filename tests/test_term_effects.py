"""Judging a reward term against its base arm (mingle.judging.terms), on hand-made records."""

import pytest

from mingle.judging.terms import confirm_into, pick_by_logs, term_effect


def seeds(success, target):
    return [
        {"evaluation": {a: {"success_rate": s, "crowded": t} for a in ("sampled", "mode")}}
        for s, t in zip(success, target, strict=True)
    ]


def test_the_weight_with_the_lower_target_in_the_last_batches_is_picked(tmp_path):
    for name, values in {"w1": [0.1, 0.9, 0.5, 0.4], "w2": [0.9, 0.3, 0.6, 0.6]}.items():
        (tmp_path / name).mkdir()
        (tmp_path / name / "progress.csv").write_text(
            "iteration,crowded\n" + "".join(f"{i},{v}\n" for i, v in enumerate(values))
        )
    arm, seen = pick_by_logs({"w1": tmp_path / "w1", "w2": tmp_path / "w2"}, "crowded")
    assert seen == pytest.approx({"w1": 0.6, "w2": 0.5}) and arm == "w2"  # the first batch is not in the last three


def test_a_term_passes_only_with_its_target_down_and_success_kept():
    base = {"seeds": seeds([0.8, 0.7, 0.9], [0.4, 0.5, 0.6])}
    good = {"seeds": seeds([0.8, 0.75, 0.85], [0.3, 0.35, 0.4])}  # target -30%, success the same on average
    costly = {"seeds": seeds([0.6, 0.6, 0.7], [0.2, 0.2, 0.2])}  # target -60%, success -0.167
    arms = {"base": base, "good": good, "costly": costly}
    row = term_effect(arms, "good", "base", "crowded", min_gain=0.10, max_drop=0.05)
    assert row["target_reduction"] == pytest.approx(0.30) and row["success_drop"] == pytest.approx(0.0, abs=1e-12)
    assert row["passes"] and row["target_comparison"]["sampled"]["difference"] == pytest.approx(-0.15)
    row = term_effect(arms, "costly", "base", "crowded", min_gain=0.10, max_drop=0.05)
    assert row["target_reduction"] == pytest.approx(1 - 0.2 / 0.5) and not row["passes"]


def test_a_confirmation_holds_only_the_terms_that_passed_and_ran_again():
    arms = {"w_base": {"seeds": seeds([0.8, 0.8], [0.5, 0.5])}, "a_1": {"seeds": seeds([0.8, 0.8], [0.2, 0.3])}}
    screen = {
        "arms": {},
        "terms": {
            "a": {"world": "w", "arm": "a_1", "target": "crowded", "passes": True},
            "b": {"world": "w", "arm": "b_1", "target": "crowded", "passes": False},
        },
    }
    merged = confirm_into(screen, {"arms": arms, "command": "x"}, min_gain=0.10, max_drop=0.05)
    assert merged["terms"] is screen["terms"] and merged["confirmation"]["command"] == "x"
    row = merged["confirmation"]["terms"]["a"]
    assert (
        list(merged["confirmation"]["terms"]) == ["a"]
        and row["target_reduction"] == pytest.approx(0.5)
        and row["passes"]
    )
