"""Tuning the default configuration on ``doors`` with 4 robots: one seed per setting, 3M frames,
judged on 500 unseen episodes, to pick what the 5-seed time-to-competence run then measures.

Why these knobs: the default runs (``time_to_competence``, seeds 0 and 1) end with success still
rising, an approximate KL of 0.003 per iteration and a clip fraction of 0.02. PPO moves the policy
far less per batch than its clip range allows (a clip fraction of 0.1-0.2 is usual), so the first
suspects are the step size and the number of gradient steps per batch, which cost little or no
extra wall time; entropy is next, since the policy's mode idles where sampled actions move.
Larger steps (``lr_2e-3``, ``lr_3e-3_decay``) replaced two gradient-step settings once
``lr_1e-3`` had more than doubled the default's training success with its clip fraction still
near 0.05; a smaller entropy bonus (``lr_2e-3_entropy_3e-3``) replaced two more once ``lr_2e-3``
led ``lr_1e-3`` at every point of training and the decaying step size trailed it.

The last two settings (``..._to_0``) attack the gap between sampled actions and the mode: the
tuned policy ends with a pre-squash standard deviation of about 0.5 for both speeds, so its
mode (the median action) idles where its samples move. Letting the entropy bonus fall
linearly to zero (``train.entropy_final=0``) keeps exploration early and lets the policy narrow
late, from the tuned bonus or from the MAPPO paper's larger one.

A single seed per setting cannot separate settings closer than the seed spread (about 0.1 in
sampled success between seeds 0 and 1 of the default); it ranks candidates, and the chosen one is
then run on 5 seeds (``time_to_competence.py``'s ``tuned`` arm, the same runs). The arm
``untuned`` is the default configuration before this sweep (``UNTUNED`` in
``mingle/training/config.py``). Writes ``mingle/results/tuning_doors.json`` and
``benchmarks/results/tuning_doors.png``::

    python benchmarks/tuning_doors.py --seeds 1 --frames 3000000 --episodes 500 --threads 1 \
        --runs benchmarks/checkpoints
"""

from __future__ import annotations

from mingle.judging import cli
from mingle.training.config import OLD_MINIBATCH, UNTUNED


def setting(lr: str, entropy: str = "1e-2", *more: str) -> list[str]:
    """An arm's overrides. Each spells out both the step size and the entropy bonus, so that it
    stays what was run when the default configuration changes (as it did after this sweep)."""
    return [f"train.lr={lr}", f"train.entropy_coeff={entropy}", *OLD_MINIBATCH, *more]


ARMS = {
    "untuned": [*UNTUNED, *OLD_MINIBATCH],
    "lr_1e-3": setting("1e-3"),
    "lr_1e-3_decay": setting("1e-3", "1e-2", "train.lr_final=1e-4"),
    "lr_2e-3": setting("2e-3"),
    "lr_3e-3_decay": setting("3e-3", "1e-2", "train.lr_final=3e-4"),
    "lr_2e-3_entropy_3e-3": setting("2e-3", "3e-3"),  # today's default
    "lr_2e-3_entropy_3e-3_to_0": setting("2e-3", "3e-3", "train.entropy_final=0"),
    "lr_2e-3_entropy_1e-2_to_0": setting("2e-3", "1e-2", "train.entropy_final=0"),
}

if __name__ == "__main__":
    cli(
        "tuning_doors",
        ARMS,
        compare=("untuned", "lr_2e-3_entropy_3e-3"),
        seeds=1,
        frames=3_000_000,
        description=__doc__.splitlines()[0],
    )
