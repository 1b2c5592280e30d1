"""The kit's original learning signal stays reachable by options, bit for bit.

``tests/data/original_signal_progress.csv`` is the ``progress.csv`` of a tiny training run by
the kit before the signal was fixed (horizon as terminal, ``progress = w (d_prev - d)``, no
time in the state). The same run with today's code and the options below must log the same
numbers, so that ``benchmarks/time_to_competence.py``'s ``original`` arm is what it says.
"""

import csv
from pathlib import Path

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


def test_original_signal_reproduces_the_old_kits_training(tmp_path):
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        result = mingle.train(mingle.config([*SMALL, *ORIGINAL, f"log.dir={tmp_path}", "log.name=run"]))
    finally:
        torch.set_num_threads(threads)
    old = list(csv.DictReader(REFERENCE.open()))
    new = list(csv.DictReader((result.run_dir / "progress.csv").open()))
    assert len(old) == len(new) == 2
    for then, now in zip(old, new, strict=True):
        then["return_distance_progress"] = then.pop("return_progress")  # the old term's new name
        for key, value in then.items():
            if key not in TIMING:
                assert now[key] == value, key
