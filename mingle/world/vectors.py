"""One ordered spec per vector: the observation and the global state are built from it, and
their slices (where each part sits) and sizes come from it, so a new feature is one line in one place.

A :class:`Part` is a named block of ``count`` entities of ``size`` numbers each, of one
entity ``kind`` (``"robot"``, ``"door"``, ...), so a critic can pool the state per kind.

>>> parts = [Part("pose", 4, 3, "robot"), Part("door_open", 1, 2, "door"), Part("time_left", 1, 1, "time")]
>>> slices(parts)["door_open"]
slice(12, 14, None)
>>> width(parts)
15
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import torch
from torch import Tensor


@dataclass(frozen=True)
class Part:
    """``count`` entities of ``size`` numbers each, of entity ``kind``."""

    name: str
    size: int
    count: int = 1
    kind: str = "self"

    @property
    def width(self) -> int:
        return self.size * self.count


def width(parts: Sequence[Part]) -> int:
    """Length of the vector the parts make."""
    return sum(p.width for p in parts)


def slices(parts: Sequence[Part]) -> dict[str, slice]:
    """Where each part sits in the vector."""
    out, start = {}, 0
    for p in parts:
        out[p.name] = slice(start, start + p.width)
        start += p.width
    return out


def assemble(parts: Sequence[Part], values: Mapping[str, Tensor], batch: tuple[int, ...]) -> Tensor:
    """The vector [*batch, width] from each part's values [*batch, count, size] (or
    [*batch, count * size]); a part with no values (a feature absent here) is zeros."""
    any_value = next(iter(values.values()))
    blocks = []
    for p in parts:
        x = values.get(p.name)
        if x is None:
            x = torch.zeros(*batch, p.width, device=any_value.device, dtype=any_value.dtype)
        x = x.reshape(*batch, p.width)
        blocks.append(x)
    return torch.cat(blocks, -1)


def split(parts: Sequence[Part], x: Tensor) -> dict[str, Tensor]:
    """Each part of ``x`` [..., width] as [..., count, size] (the inverse of :func:`assemble`)."""
    if x.shape[-1] != width(parts):
        raise ValueError(f"vector of size {x.shape[-1]} does not match its spec's width {width(parts)}")
    out = {}
    for p, (name, where) in zip(parts, slices(parts).items(), strict=True):
        out[name] = x[..., where].reshape(*x.shape[:-1], p.count, p.size)
    return out
