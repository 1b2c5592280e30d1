"""benchmarks/noise_training.py: the paired sensing cost per seed, and the shipped results file's shape."""

import importlib.util
import sys
from pathlib import Path

import pytest

import mingle

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))
_spec = importlib.util.spec_from_file_location("noise_training", BENCHMARKS / "noise_training.py")
noise = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(noise)


def _record(seed: int, success: float, free: float, contacts: float) -> dict:
    metrics = {"success_rate": success, "collision_free_rate": free, "collisions_agent_obstacle": contacts}
    return {"seed": seed, "evaluation": {"sampled": dict(metrics), "mode": dict(metrics)}}


def test_sensing_cost_pairs_each_seed_with_itself():
    clean = [_record(0, 0.5, 0.9, 1.0), _record(1, 0.7, 0.8, 2.0), _record(2, 0.6, 0.7, 0.0)]
    noisy = [_record(0, 0.6, 0.5, 4.0), _record(1, 0.9, 0.6, 4.0), _record(2, 0.6, 0.4, 3.0)]
    cost = noise.sensing_cost(clean, noisy)["mode"]
    assert cost["success_rate"]["per_seed"] == pytest.approx([0.1, 0.2, 0.0])
    assert cost["collisions_agent_obstacle"]["mean"] == pytest.approx((3 + 2 + 3) / 3)
    low, high = cost["success_rate"]["t_interval"]
    half = 4.302653 * 0.1 / 3**0.5  # t(0.975, 2) x sd 0.1 / sqrt(3)
    assert (low, high) == pytest.approx((0.1 - half, 0.1 + half), abs=1e-4)
    with pytest.raises(ValueError):  # a seed missing from one side is an error, not a silent shift
        noise.sensing_cost(clean, noisy[:2])


def test_the_shipped_results_hold_both_sensings_for_the_same_seeds():
    results = mingle.judging.benchmark_results("noise_training")
    assert set(results["arms"]) == set(results["sensed_noisy"]["arms"]) == {"clean", "noisy"}
    for arm in results["arms"]:
        clean = [r["seed"] for r in results["arms"][arm]["seeds"]]
        assert clean == [r["seed"] for r in results["sensed_noisy"]["arms"][arm]["seeds"]]
        assert len(clean) >= 3
        for actions in ("sampled", "mode"):
            per_seed = results["sensing_cost"][arm][actions]["success_rate"]["per_seed"]
            direct = [
                n["evaluation"][actions]["success_rate"] - c["evaluation"][actions]["success_rate"]
                for c, n in zip(
                    results["arms"][arm]["seeds"], results["sensed_noisy"]["arms"][arm]["seeds"], strict=True
                )
            ]
            assert per_seed == pytest.approx(direct)
    assert results["episodes"] >= 200
