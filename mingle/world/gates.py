"""The world's moving walls: doors that open and close on a period, and barriers that slide.

Each class owns its per-environment tensors ([B, K], B environments and K doors or
barriers) and computes its state at a time ``t`` (s) for all environments at once. The
scenario draws new timings at reset (:meth:`Doors.resample`, :meth:`Barriers.resample`),
moves them every step (``set_time``) and reads their segments for LiDAR and contacts.

>>> from mingle.world.layouts import Barrier, Door
>>> doors = Doors([Door(((0.0, -0.5), (0.0, 0.5)), period=(4.0, 4.0), open_fraction=0.25)], batch_dim=2)
>>> doors.resample()  # period 4 s everywhere; the phases are random, so set them by hand
>>> doors.phase[:] = torch.tensor([[0.0], [2.0]])
>>> doors.at(torch.tensor([0.5, 0.5]))[0].tolist()  # open for 1 s of every 4 s
[[True], [False]]
>>> bars = Barriers([Barrier(((0.0, -0.5), (0.0, 0.5)), (0.0, 1.0), 0.7, (8.0, 8.0))], batch_dim=1)
>>> bars.resample()
>>> bars.phase[:] = 0.0
>>> round(bars.at(torch.tensor([2.0])).item(), 4)  # a quarter period: the full amplitude (m)
0.7
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch
from torch import Tensor

from .geometry import point_segment_distance
from .layouts import Barrier, Door

#: m: where an open door's panel waits, far outside every arena, so VMAS never collides with it
PARK = 1000.0

Index = slice | Tensor  # which environments: a slice, or an index or boolean mask over B


class _Periodic:
    """What doors and barriers share: per environment, a period (s) drawn from each one's range."""

    def __init__(self, periods: Sequence[tuple[float, float]], batch_dim: int, device: torch.device) -> None:
        self.low = torch.tensor([p[0] for p in periods], device=device)
        self.high = torch.tensor([p[1] for p in periods], device=device)
        self.period = torch.ones(batch_dim, len(periods), device=device)
        self.phase = torch.zeros(batch_dim, len(periods), device=device)

    def __len__(self) -> int:
        return len(self.low)

    def _new_periods(self, idx: Index) -> Tensor:
        """Draw (one ``torch.rand``) and store new periods for the environments ``idx``: [b, K] (s)."""
        b = self.period[idx].shape[0]
        period = self.low + (self.high - self.low) * torch.rand(b, len(self), device=self.low.device)
        self.period[idx] = period
        return period


class Doors(_Periodic):
    """Sliding doors: door k is open for ``open_fraction[k]`` of its period, then closed.

    Each environment draws its own period (s, uniform in the door's range) and phase (s,
    uniform in one period), so the doors' timing differs between environments.

    Attributes (B environments, D doors):
        panels: [D, 2, 2] each door's panel when closed, two ends (m).
        low, high: [D] the range each period is drawn from (s).
        open_fraction: [D] the open share of each period (0-1).
        period, phase: [B, D] this episode's period and phase (s).
        open: [B, D] bool, whether each door is open now.
        switch_in: [B, D] time until each door next opens or closes (s); 0 while held open.
    """

    def __init__(
        self,
        doors: Sequence[Door],
        batch_dim: int,
        device: torch.device | str = "cpu",
        period: tuple[float, float] | None = None,
        open_fraction: float | None = None,
    ) -> None:
        """``period`` and ``open_fraction``, when given, override every door's own."""
        dev = torch.device(device)
        super().__init__([period or door.period for door in doors], batch_dim, dev)
        self.panels = torch.tensor([door.segment for door in doors], dtype=torch.float32).view(-1, 2, 2).to(dev)
        fractions = [door.open_fraction if open_fraction is None else open_fraction for door in doors]
        self.open_fraction = torch.tensor(fractions, device=dev)
        self.open = torch.zeros(batch_dim, len(doors), dtype=torch.bool, device=dev)
        self.switch_in = torch.zeros(batch_dim, len(doors), device=dev)

    def centres(self) -> Tensor:
        """[D, 2] the middle of each doorway (m)."""
        return self.panels.mean(1)

    def resample(self, idx: Index = slice(None)) -> None:
        """New periods and phases for the environments ``idx``, their doors closed.

        Draws ``torch.rand`` twice (periods, then phases), nothing when there are no doors.
        """
        if not len(self):  # draw nothing: the random stream then matches a world without doors
            return
        period = self._new_periods(idx)
        self.phase[idx] = period * torch.rand(period.shape, device=period.device)
        self.open[idx] = False

    def at(self, t: Tensor) -> tuple[Tensor, Tensor]:
        """The schedule at time ``t`` [B] (s): open flags [B, D] and time to the next switch [B, D] (s)."""
        phase = torch.remainder(t[:, None] + self.phase, self.period)  # s into the current period
        open_for = self.open_fraction * self.period
        scheduled = phase < open_for
        return scheduled, torch.where(scheduled, open_for - phase, self.period - phase)

    def occupied(self, pos: Tensor, reach: float) -> Tensor:
        """[B, D] whether any point of ``pos`` [B, N, 2] (m) is within ``reach`` (m) of a panel."""
        gap = point_segment_distance(pos, self.panels[None, :, 0], self.panels[None, :, 1])
        return (gap < reach).any(1)

    def set_time(self, t: Tensor, occupied: Tensor | None = None) -> None:
        """Open and close the doors for time ``t`` [B] (s).

        A door that is open and ``occupied`` [B, D] stays open past its schedule (so it never
        closes on a robot) and closes as soon as its doorway is clear: its ``switch_in`` is 0.
        """
        scheduled, switch = self.at(t)
        opened = scheduled if occupied is None else scheduled | (self.open & occupied)
        self.open = opened
        self.switch_in = torch.where(opened & ~scheduled, torch.zeros_like(switch), switch)

    def positions(self) -> Tensor:
        """[B, D, 2] where each door's VMAS body goes (m): its doorway, or parked when open.

        Open doors are parked far away rather than removed, since VMAS has a fixed set of
        bodies; each at its own spot, 10 m apart, so parked panels never touch each other.
        """
        centres = self.centres()
        parked = centres + PARK + 10.0 * torch.arange(len(self), device=centres.device)[:, None]
        return torch.where(self.open[..., None], parked, centres)

    def segments(self) -> tuple[Tensor, Tensor, Tensor]:
        """Ends ``a``, ``b`` [B, D, 2] (m) of every panel and [B, D] whether it is there (closed)."""
        b = self.period.shape[0]
        return self.panels[None, :, 0].expand(b, -1, -1), self.panels[None, :, 1].expand(b, -1, -1), ~self.open


class Barriers(_Periodic):
    """Barriers sliding along their axis: offset ``amplitude * sin(2 pi t / period + phase)`` (m).

    Each environment draws its own period (s, uniform in the barrier's range) and phase
    (rad, uniform in [0, 2 pi)).

    Attributes (B environments, M barriers):
        base: [M, 2, 2] each barrier's segment at offset 0, two ends (m).
        axis: [M, 2] the unit direction each slides along.
        amplitude: [M] the largest offset (m).
        low, high: [M] the range each period is drawn from (s).
        period: [B, M] this episode's period (s).
        phase: [B, M] this episode's phase (rad).
        offset: [B, M] how far each is now along its axis (m).
    """

    def __init__(self, barriers: Sequence[Barrier], batch_dim: int, device: torch.device | str = "cpu") -> None:
        dev = torch.device(device)
        super().__init__([bar.period for bar in barriers], batch_dim, dev)
        self.base = torch.tensor([bar.segment for bar in barriers], dtype=torch.float32).view(-1, 2, 2).to(dev)
        self.axis = torch.tensor([bar.axis for bar in barriers], dtype=torch.float32).view(-1, 2).to(dev)
        self.amplitude = torch.tensor([bar.amplitude for bar in barriers], device=dev)
        self.offset = torch.zeros(batch_dim, len(barriers), device=dev)

    def centres(self) -> Tensor:
        """[M, 2] the middle of each barrier at offset 0 (m)."""
        return self.base.mean(1)

    def resample(self, idx: Index = slice(None)) -> None:
        """New periods and phases for the environments ``idx``.

        Draws ``torch.rand`` twice (periods, then phases), nothing when there are no barriers.
        """
        if not len(self):  # draw nothing: the random stream then matches a world without barriers
            return
        period = self._new_periods(idx)
        self.phase[idx] = 2 * math.pi * torch.rand(period.shape, device=period.device)

    def at(self, t: Tensor) -> Tensor:
        """[B, M] each barrier's offset along its axis (m) at time ``t`` [B] (s)."""
        return self.amplitude * torch.sin(2 * math.pi * t[:, None] / self.period + self.phase)

    def set_time(self, t: Tensor) -> None:
        """Slide the barriers to time ``t`` [B] (s)."""
        self.offset = self.at(t)

    def shift(self) -> Tensor:
        """[B, M, 2] how far each barrier now stands from its base (m)."""
        return self.offset.unsqueeze(-1) * self.axis

    def positions(self) -> Tensor:
        """[B, M, 2] where each barrier's VMAS body goes now: its centre (m)."""
        return self.centres() + self.shift()

    def segments(self) -> tuple[Tensor, Tensor, Tensor]:
        """Ends ``a``, ``b`` [B, M, 2] (m) of every barrier now and [B, M] validity (always true)."""
        shift = self.shift()
        valid = torch.ones(shift.shape[:2], dtype=torch.bool, device=shift.device)
        return self.base[None, :, 0] + shift, self.base[None, :, 1] + shift, valid
