"""Batched 2-D geometry: distances from points to segments and circles, ray casting.

Every function broadcasts over leading batch dimensions, so one call serves all
environments and all robots at once. Lengths are metres, angles radians.
"""

from __future__ import annotations

import torch
from torch import Tensor


def point_segment_distance(p: Tensor, a: Tensor, b: Tensor) -> Tensor:
    """Distance from points ``p`` [..., P, 2] to segments ``a``-``b`` [..., S, 2]: [..., P, S]."""
    p = p.unsqueeze(-2)
    a, b = a.unsqueeze(-3), b.unsqueeze(-3)
    ab = b - a
    denom = (ab * ab).sum(-1).clamp_min(1e-12)
    u = (((p - a) * ab).sum(-1) / denom).clamp(0.0, 1.0)
    closest = a + u.unsqueeze(-1) * ab
    return torch.linalg.vector_norm(p - closest, dim=-1)


def ray_segment_hits(origin: Tensor, direction: Tensor, a: Tensor, b: Tensor, valid: Tensor) -> Tensor:
    """Distance along each ray to the nearest segment it hits, ``inf`` if none.

    origin [B, N, 2], direction [B, N, K, 2] (unit), segments ``a``, ``b`` [B, S, 2] with a
    boolean ``valid`` [B, S] mask (an open door is not there). Returns [B, N, K].

    Solves ``o + t d = a + s (b - a)`` with 2-D cross products: ``t = (w x e) / (d x e)``
    and ``s = (w x d) / (d x e)`` where ``w = a - o`` and ``e = b - a``. A ray parallel to
    a segment divides by zero; the resulting inf or nan fails the range tests below.
    """
    w = a.unsqueeze(1) - origin.unsqueeze(2)  # [B, N, S, 2]
    e = (b - a).unsqueeze(1).unsqueeze(2)  # [B, 1, 1, S, 2]
    dx, dy = direction[..., 0:1], direction[..., 1:2]  # [B, N, K, 1]
    wx, wy = w[..., 0].unsqueeze(2), w[..., 1].unsqueeze(2)  # [B, N, 1, S]
    ex, ey = e[..., 0], e[..., 1]
    # the [B, N, K, S] tensors dominate the cost of a step: work on them in place
    num_t = torch.where(valid[:, None, None, :], wx * ey - wy * ex, float("nan"))  # nan: never a hit
    denom = dx * ey
    denom.sub_(dy * ex)
    s = wx * dy
    s.sub_(wy * dx).div_(denom)
    t = num_t / denom
    miss = (s.sub_(0.5).abs_() > 0.5).logical_or_(t < 0).logical_or_(t.isnan())
    return t.masked_fill_(miss, float("inf")).amin(-1)


def ray_circle_hits(origin: Tensor, direction: Tensor, centre: Tensor, radius: Tensor, valid: Tensor) -> Tensor:
    """Distance along each ray to the nearest circle it hits, ``inf`` if none.

    origin [B, N, 2], direction [B, N, K, 2], circle centres [B, C, 2] and radii [C] or
    [B, C], ``valid`` [B, N, C] (a robot does not see its own body). A ray that starts
    inside a circle reads 0. Returns [B, N, K].
    """
    if centre.shape[-2] == 0:
        return torch.full(direction.shape[:-1], float("inf"), device=direction.device)
    oc = centre.unsqueeze(1) - origin.unsqueeze(2)  # [B, N, C, 2]
    along = torch.einsum("bnkd,bncd->bnkc", direction, oc)
    r = radius.expand(centre.shape[:-1]).unsqueeze(1)  # [B, 1, C]
    # r^2 - |oc|^2, with invalid circles made unreachable: [B, N, 1, C]
    slack = torch.where(valid, r * r - (oc * oc).sum(-1), float("-inf")).unsqueeze(2)
    disc = along * along
    disc.add_(slack)  # r^2 - (distance from the centre to the ray's line)^2
    root = disc.clamp_min(0.0).sqrt_()
    miss = (disc < 0).logical_or_(along + root < 0)
    return (along - root).clamp_min_(0.0).masked_fill_(miss, float("inf")).amin(-1)
