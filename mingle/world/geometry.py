"""Batched 2-D geometry: distances from points to segments and circles, ray casting, and the
grid of places a region offers bodies clear of the walls.

Every function broadcasts over leading batch dimensions, so one call serves all
environments and all robots at once. Lengths are metres, angles radians.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch
from torch import Tensor

if TYPE_CHECKING:
    from .layouts import Rect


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


CLEARANCE = 0.02  # m kept free between a spawned body and any wall


def grid_places(
    rect: Rect, radius: float, pitch: float, walls: Tensor, half: tuple[float, float]
) -> tuple[Tensor, Tensor]:
    """Centres of a grid of non-overlapping places in ``rect`` and each place's jitter (m):
    where the scenario spawns robots, goals and obstacles, and what the options check counts.

    The rectangle is first kept ``radius`` clear of the arena's boundary. A place is kept
    only if a body of ``radius`` jittered anywhere within it (its corners, edge midpoints and
    centre are tested) stays clear of every wall, so sampled positions never start in contact.
    """
    edge = radius + CLEARANCE
    (x0, y0), (x1, y1) = rect
    x0, y0 = max(x0, -half[0] + edge), max(y0, -half[1] + edge)
    x1, y1 = min(x1, half[0] - edge), min(y1, half[1] - edge)
    w, h = max(x1 - x0, 0.0), max(y1 - y0, 0.0)
    nx, ny = max(1, int(w // pitch)), max(1, int(h // pitch))
    sx, sy = w / nx, h / ny
    jx = max(0.0, min(sx / 2, (sx - 2 * radius - CLEARANCE) / 2)) if nx > 1 else w / 2
    jy = max(0.0, min(sy / 2, (sy - 2 * radius - CLEARANCE) / 2)) if ny > 1 else h / 2
    xs = x0 + (torch.arange(nx) + 0.5) * sx
    ys = y0 + (torch.arange(ny) + 0.5) * sy
    centres = torch.cartesian_prod(xs, ys).float()
    jitter = torch.tensor([jx, jy])
    offsets = torch.cartesian_prod(torch.tensor([-1.0, 0.0, 1.0]), torch.tensor([-1.0, 0.0, 1.0])) * jitter
    probes = (centres[:, None] + offsets[None]).reshape(-1, 2)
    clear = point_segment_distance(probes, walls[:, 0], walls[:, 1]).amin(-1).view(len(centres), -1).amin(-1)
    keep = clear >= edge
    return centres[keep], jitter
