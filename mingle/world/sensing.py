"""The LiDAR as a TurtleBot3 sees it: a downsampled LDS-01 with optional imperfections.

The LDS-01 on a TurtleBot3 gives 360 beams (1 degree apart) from 0.12 m to 3.5 m; the
Gazebo model adds Gaussian range noise with sigma = 0.01 m. The kit keeps ``n_rays``
evenly spaced beams (24 by default, one every 15 degrees) and casts them in one batched
call against walls, closed doors, barriers, obstacles and the other robots.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
from torch import Tensor

from .geometry import ray_circle_hits, ray_segment_hits

LDS01_MIN_RANGE = 0.12  # m, TurtleBot3 e-Manual, LDS-01 specification
LDS01_MAX_RANGE = 3.5  # m
LDS01_BEAMS = 360


@dataclass(frozen=True)
class LidarModel:
    """Beam layout and imperfections of the simulated LiDAR.

    ``noise_std`` (m) adds Gaussian noise to every range; ``dropout`` is the probability
    (0-1) that a beam returns nothing (reads ``max_range``); ``occluded`` lists sectors
    ``(start, end)`` in degrees in the robot's frame (0 = straight ahead, counter-clockwise
    positive) whose beams are blocked by the robot's own structure and read ``max_range``.
    """

    n_rays: int = 24
    min_range: float = LDS01_MIN_RANGE
    max_range: float = LDS01_MAX_RANGE
    noise_std: float = 0.0
    dropout: float = 0.0
    occluded: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        if not 1 <= self.n_rays <= LDS01_BEAMS:
            raise ValueError(f"n_rays must be in 1..{LDS01_BEAMS} (the LDS-01 has 360 beams), got {self.n_rays}")
        if not 0 < self.min_range < self.max_range:
            raise ValueError(
                f"lidar ranges must satisfy 0 < min_range < max_range, got {self.min_range}, {self.max_range}"
            )
        if self.noise_std < 0:
            raise ValueError(f"lidar_noise_std must be >= 0 (m), got {self.noise_std}")
        if not 0 <= self.dropout < 1:
            raise ValueError(f"lidar_dropout must be in [0, 1), got {self.dropout}")

    def beam_angles(self, device: torch.device | str = "cpu") -> Tensor:
        """Beam directions in the robot's frame (radians), starting straight ahead."""
        return torch.arange(self.n_rays, device=device, dtype=torch.float32) * (2 * math.pi / self.n_rays)

    def occlusion_mask(self, device: torch.device | str = "cpu") -> Tensor:
        """Boolean [n_rays]: True where a beam falls in an occluded sector."""
        deg = torch.arange(self.n_rays, device=device, dtype=torch.float64) * (360.0 / self.n_rays)
        mask = torch.zeros(self.n_rays, dtype=torch.bool, device=device)
        for start, end in self.occluded:
            start, end = start % 360.0, end % 360.0
            inside = (deg >= start) & (deg <= end) if start <= end else (deg >= start) | (deg <= end)
            mask |= inside
        return mask


def cast(
    model: LidarModel,
    pos: Tensor,
    heading: Tensor,
    seg_a: Tensor,
    seg_b: Tensor,
    seg_valid: Tensor,
    circles: Tensor,
    radii: Tensor,
    circle_valid: Tensor,
) -> Tensor:
    """True ranges (m) [B, N, n_rays] for robots at ``pos`` [B, N, 2] facing ``heading`` [B, N].

    Segments and circles are as in :mod:`mingle.world.geometry`; readings are clamped to
    [min_range, max_range]. No imperfections: see :func:`corrupt`.
    """
    angles = heading.unsqueeze(-1) + model.beam_angles(pos.device)
    direction = torch.stack((angles.cos(), angles.sin()), dim=-1)
    hits = torch.minimum(
        ray_segment_hits(pos, direction, seg_a, seg_b, seg_valid),
        ray_circle_hits(pos, direction, circles, radii, circle_valid),
    )
    return hits.clamp(model.min_range, model.max_range)


def corrupt(model: LidarModel, ranges: Tensor, occluded: Tensor | None = None) -> Tensor:
    """What the robot reads: true ``ranges`` with the model's noise, dropout and occlusion."""
    if model.noise_std > 0:
        ranges = (ranges + model.noise_std * torch.randn_like(ranges)).clamp(model.min_range, model.max_range)
    if model.dropout > 0:
        ranges = torch.where(torch.rand_like(ranges) < model.dropout, model.max_range, ranges)
    if occluded is not None and bool(occluded.any()):
        ranges = torch.where(occluded, model.max_range, ranges)
    return ranges
