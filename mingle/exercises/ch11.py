"""Chapter 11 exercise: a real LiDAR scan turned into the beams the policy was trained on."""

from __future__ import annotations

import math

import torch
from torch import Tensor

from .core import Case, Exercise, register


def scan_to_rays(
    ranges: Tensor,
    angle_min: float,
    angle_increment: float,
    n_rays: int = 24,
    range_min: float = 0.12,
    range_max: float = 3.5,
) -> Tensor:
    """The ``n_rays`` ranges (m) the kit's LiDAR reads, from a full-circle scan ``ranges`` [M]
    whose beam ``i`` points at ``angle_min + i * angle_increment`` (rad, counter-clockwise).

    Beam ``k`` of the kit points at ``2 pi k / n_rays`` (0 straight ahead); the scan's beam
    nearest that angle is used. Readings that mean "no return" (``inf``, ``nan``, or ``0`` as
    the LDS-01 driver reports it) read ``range_max``; ``-inf`` ("too close") reads
    ``range_min``; everything is clipped to ``[range_min, range_max]``.
    """
    ranges = torch.as_tensor(ranges, dtype=torch.float32)
    m = ranges.shape[-1]
    wanted = torch.arange(n_rays, dtype=torch.float64) * (2 * math.pi / n_rays)
    index = torch.round((wanted - angle_min) / angle_increment).long() % m
    r = ranges[..., index]
    no_return = torch.isnan(r) | (r == 0) | (r == math.inf)
    r = torch.where(no_return, torch.full_like(r, range_max), r)
    r = torch.where(r == -math.inf, torch.full_like(r, range_min), r)
    return r.clamp(range_min, range_max)


def _scan(m: int, seed: int, gaps: dict[int, float]) -> Tensor:
    """A full-circle scan of ``m`` beams with some special readings at given indices."""
    g = torch.Generator().manual_seed(seed)
    r = 0.2 + 3.0 * torch.rand(m, generator=g)
    for i, value in gaps.items():
        r[i] = value
    return r


_DEG = math.pi / 180
_LDS = _scan(360, 0, {})
_NOISY = _scan(360, 1, {15: math.inf, 30: math.nan, 45: 0.0, 60: -math.inf, 75: 5.0, 90: 0.05})
_WIDE = _scan(720, 2, {360: math.inf})  # beam 360 is straight ahead when angle_min = -pi

register(
    Exercise(
        "scan_to_rays",
        scan_to_rays,
        (
            Case((_LDS, 0.0, _DEG), "an LDS-01 scan: 360 beams from 0 rad"),
            Case((_NOISY, 0.0, _DEG), "inf, nan, 0, -inf and out-of-range readings"),
            Case((_WIDE, -math.pi, 0.5 * _DEG), "720 beams starting behind the robot"),
            Case((_LDS, 0.0, _DEG, 8, 0.12, 3.5), "8 rays"),
        ),
        where="which scan beam points where the kit's beam k points, and readings that mean no return",
        hint="beam k of the kit is at 2 pi k / n_rays; its index in the scan is "
        "round((angle - angle_min) / angle_increment) modulo the number of beams",
    )
)
