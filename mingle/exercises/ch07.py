"""Chapter 7 exercise: a promotion rule that a lucky batch cannot fool."""

from __future__ import annotations

from collections.abc import Sequence

from ..curriculum import Curriculum, Stage
from .core import Case, Exercise, register


def steady_promotion(success: Sequence[float], frames_in_stage: int, curriculum: Curriculum) -> bool:
    """Promote when each of the last ``curriculum.window`` success rates (not just their
    mean) reaches ``curriculum.threshold`` and the stage has had ``curriculum.min_frames``."""
    w = curriculum.window
    if len(success) < w or frames_in_stage < curriculum.min_frames:
        return False
    return min(success[-w:]) >= curriculum.threshold


_C = Curriculum("exercise", (Stage("a"), Stage("b")), threshold=0.7, window=3, min_frames=120_000)
register(
    Exercise(
        "steady_promotion",
        steady_promotion,
        (
            Case(([0.8, 0.9, 0.75], 180_000, _C), "steady success"),
            Case(([0.8, 0.9], 180_000, _C), "fewer iterations than the window"),
            Case(([0.1, 1.0, 1.0, 0.65], 240_000, _C), "mean 0.88 but one below the threshold"),
            Case(([0.9, 0.9, 0.9], 60_000, _C), "dwell not served"),
            Case(([0.9, 0.9, 0.9], 120_000, _C), "exactly min_frames in the stage: the dwell is served"),
            Case(([0.0, 0.2, 0.7, 0.7, 0.7], 300_000, _C), "only the last window counts; 0.7 is enough"),
        ),
        where="every one of the last window's rates, not their mean, and a stage at exactly min_frames",
        hint="look only at success[-window:], and check frames_in_stage against min_frames first",
    )
)
