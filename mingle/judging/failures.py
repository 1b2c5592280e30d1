"""Why a policy's mode fails where its samples succeed: each failed episode, by the mode, sorted
into a kind from what the robots saw and did over its last 3 s (``benchmarks/mode_failures.py``).

A robot *left out* is off its goal when the episode ends. Over the last ``WINDOW_S`` seconds:
- it is *in a standoff* when another robot stays closer than ``NEAR_M`` (centre to centre, by
  its own observation ``neighbour_offset``), and *faces* it when that robot also stays ahead of
  it (within ``AHEAD_RAD`` of its heading);
- it *idles alone* when it stays idle (neither driving nor turning, the world's ``idle`` flag)
  and no robot is that close.
An episode is ``face_to_face`` when at least two robots are left out facing a neighbour (two
mirrored robots in a doorway); else ``pair_standoff`` when at least two are left out in a
standoff; else ``held_by_parked`` when a left-out robot is in a standoff while every other robot
is on its goal (so the robot it keeps clear of has parked on or by its goal, in its way); else
``lone_idler`` when one is left out idling alone; else ``other`` (still driving, stopped by a
wall). Across kinds, a failed episode is *pushing* when a left-out robot's command was cut by
the safety filter by more than ``PUSH_MPS`` on average over the window (it keeps driving into
what its scan sees). The same unseen episodes are classified with sampled actions for comparison.
"""

from __future__ import annotations

import torch

WINDOW_S, NEAR_M, AHEAD_RAD, PUSH_MPS = 3.0, 0.45, 0.8, 0.05
KINDS = ("face_to_face", "pair_standoff", "held_by_parked", "lone_idler", "other")


def classify(rollout, layout: dict[str, slice], dt: float) -> dict[str, torch.Tensor]:
    """Per episode [B]: failed (bool), its kind (index into ``KINDS``, -1 for a success) and
    pushing (bool; False where the rollout has no ``filter_cut`` info)."""
    info = rollout["next", "agents", "info"]
    obs = rollout["next", "agents", "observation"]  # [B, T, N, obs]
    w = max(1, round(WINDOW_S / dt))
    tail = slice(obs.shape[1] - w, obs.shape[1])
    left_out = ~info["on_goal"][:, -1].squeeze(-1).bool()  # [B, N]
    offset = obs[:, tail, :, layout["neighbour_offset"]]  # [B, w, N, 2] body frame (m)
    seen = obs[:, tail, :, layout["neighbour_seen"]].squeeze(-1) > 0.5
    near = seen & (offset.norm(dim=-1) < NEAR_M)
    ahead = near & (torch.atan2(offset[..., 1], offset[..., 0]).abs() < AHEAD_RAD)
    facing = ahead.all(1) & left_out  # [B, N]
    standoff = near.all(1) & left_out
    idle = info["idle"][:, tail].squeeze(-1).bool().all(1)
    idler = idle & ~near.any(1) & left_out
    failed = ~info["success"][:, -1, 0].squeeze(-1).bool()
    kind = torch.full(failed.shape, KINDS.index("other"), dtype=torch.long)
    # the most specific kind wins: assigned from the least to the most specific
    kind[idler.any(-1)] = KINDS.index("lone_idler")
    kind[standoff.any(-1) & (left_out.sum(-1) == 1)] = KINDS.index("held_by_parked")
    kind[standoff.sum(-1) >= 2] = KINDS.index("pair_standoff")
    kind[facing.sum(-1) >= 2] = KINDS.index("face_to_face")
    pushing = torch.zeros_like(failed)
    if "filter_cut" in info.keys():
        pushing = (info["filter_cut"][:, tail].squeeze(-1).mean(1) > PUSH_MPS) & left_out
        pushing = pushing.any(-1) & failed
    return {"failed": failed, "kind": torch.where(failed, kind, torch.full_like(kind, -1)), "pushing": pushing}


def tally(out: dict[str, torch.Tensor]) -> dict:
    """How many of the episodes failed, how many of each kind, and of each kind how many pushing."""
    failed = int(out["failed"].sum())
    counts = {k: int((out["kind"] == i).sum()) for i, k in enumerate(KINDS)}
    pushing = {k: int(((out["kind"] == i) & out["pushing"]).sum()) for i, k in enumerate(KINDS)}
    return {"episodes": len(out["failed"]), "failed": failed, "kinds": counts, "pushing": pushing}


def combine(tallies: list[dict]) -> dict:
    """Several runs' :func:`tally` records added up, count by count (e.g. five seeds of one arm)."""

    def add(parts: list) -> dict | int:
        return {k: add([p[k] for p in parts]) for k in parts[0]} if isinstance(parts[0], dict) else sum(parts)

    return add(tallies)
