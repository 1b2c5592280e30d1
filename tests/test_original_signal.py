"""The kit's original learning signal stays reachable by options.

``tests/data/original_signal_progress.csv`` is the ``progress.csv`` of a tiny training run by
the kit before the signal was fixed (horizon as terminal, ``progress = w (d_prev - d)``, no
time in the state), made on an Intel Xeon. The same run with today's code and the options below
must log the same numbers, so that ``benchmarks/time_to_competence.py``'s ``original`` arm is
what it says. The record comes from another machine, so the numbers are compared to a tolerance:
measured on an AMD EPYC (one thread, torch 2.13.0), the losses, entropies and returns differ from
the record by at most 1.2% (rounding in matrix products differs between CPUs and compounds over
the rollout and the updates), and one per-robot count (``blocked_agents``, of 8 robots) by 2
robots. Bit-for-bit equality holds only on one machine: the run is repeated in one test and
compared exactly. A one-line change of the signal fails the tolerance (the last test).
"""

import csv
import math
from pathlib import Path

import pytest
import torch

import mingle
from mingle.training.config import ORIGINAL_SIGNAL, UNTUNED

REFERENCE = Path(__file__).parent / "data" / "original_signal_progress.csv"
ORIGINAL = [*UNTUNED, *ORIGINAL_SIGNAL]  # the old kit: its signal and its step size and entropy bonus
SMALL = [
    "env.num_envs=8",
    "train.frames=4800",
    "train.frames_per_batch=2400",
    "train.minibatch_size=400",
    "train.epochs=2",
    "log.gif=false",
    "log.progress=false",
    "log.tensorboard=false",
    "seed=3",
]
TIMING = {"seconds", "collect_fps", "train_fps"}
RTOL, ATOL = 0.05, 1e-3  # measured across CPUs: 1.2% at most
# Shares and per-robot counts over 8 episodes of 8 robots: a robot that is blocked on one CPU
# and not on another moves them by 1/8 (measured: 2 robots in blocked_agents)
COUNTS = {"idle_agents", "blocked_agents", "success_rate", "arrival_rate", "collision_free_rate", "deadlock_rate"}
COUNT_ATOL = 0.3


def train_log(tmp_path: Path, overrides: list[str], name: str = "run") -> list[dict]:
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        result = mingle.train(mingle.config([*SMALL, *overrides, f"log.dir={tmp_path}", f"log.name={name}"]))
    finally:
        torch.set_num_threads(threads)
    return list(csv.DictReader((result.run_dir / "progress.csv").open()))


def differences(new: list[dict]) -> list[str]:
    """Each logged number that differs from the record beyond its tolerance."""
    old = list(csv.DictReader(REFERENCE.open()))
    assert len(old) == len(new) == 2
    out = []
    for then, now in zip(old, new, strict=True):
        then["return_distance_progress"] = then.pop("return_progress")  # the old term's new name
        for key, value in then.items():
            if key in TIMING:
                continue
            a, b = float(value), float(now[key])
            if math.isnan(a) or math.isnan(b):
                ok = math.isnan(a) and math.isnan(b)
            else:
                ok = abs(a - b) <= (COUNT_ATOL if key in COUNTS else ATOL + RTOL * abs(a))
            if not ok:
                out.append(f"iteration {then['iteration']} {key}: {b} against {a}")
    return out


def test_original_signal_reproduces_the_old_kits_training(tmp_path):
    assert differences(train_log(tmp_path, ORIGINAL)) == []


def test_the_run_is_bitwise_repeatable_on_one_machine(tmp_path):
    first, second = train_log(tmp_path, ORIGINAL, "a"), train_log(tmp_path, ORIGINAL, "b")
    strip = [{k: v for k, v in row.items() if k not in TIMING} for row in first + second]
    assert strip[:2] == strip[2:]


@pytest.mark.parametrize("changed", ["env.reward.distance_progress=9.0", "env.reward.distance=0.1"])
def test_a_changed_signal_fails(tmp_path, changed):
    assert differences(train_log(tmp_path, [*ORIGINAL, changed])) != []
