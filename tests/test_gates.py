"""Doors and barriers (mingle.world.gates) against values worked out by hand."""

import math

import pytest
import torch

from mingle.world.gates import PARK, Barriers, Doors
from mingle.world.layouts import Barrier, Door

# two doors: a 1 m panel across x = 0 and one across x = 2; periods 4-6 s, open a quarter of it
PANELS = (((0.0, -0.5), (0.0, 0.5)), ((2.0, -0.5), (2.0, 0.5)))
DOORS = [Door(PANELS[0], (4.0, 6.0), 0.25), Door(PANELS[1], (4.0, 6.0), 0.25)]
# one barrier: a vertical 1 m segment at x = 1 sliding along y by up to 0.7 m
BARRIER = Barrier(((1.0, -0.5), (1.0, 0.5)), (0.0, 1.0), 0.7, (8.0, 10.0))


def timed_doors(b: int = 1, period: float = 4.0, phase: float = 0.0) -> Doors:
    doors = Doors(DOORS, batch_dim=b)
    doors.period[:] = period
    doors.phase[:] = phase
    return doors


def times(*t: float) -> torch.Tensor:
    return torch.tensor(t)


def test_a_door_is_open_for_its_share_of_the_period():
    doors = timed_doors(b=6)  # period 4 s, open for the first 1 s of it
    scheduled, switch_in = doors.at(times(0.0, 0.5, 0.99, 1.0, 3.5, 4.25))
    assert scheduled[:, 0].tolist() == [True, True, True, False, False, True]
    # open: the time left open; closed: the time until it opens again (s)
    assert switch_in[:, 0].tolist() == pytest.approx([1.0, 0.5, 0.01, 3.0, 0.5, 0.75], abs=1e-5)


def test_the_phase_shifts_the_schedule():
    doors = timed_doors(b=3, phase=2.0)  # (t + 2) mod 4 < 1: open for t in [2, 3) s
    assert doors.at(times(0.0, 2.5, 3.5))[0][:, 0].tolist() == [False, True, False]


def test_a_held_door_stays_open_until_its_doorway_is_clear():
    doors = timed_doors()
    doors.set_time(times(0.5))
    assert doors.open.tolist() == [[True, True]]
    held = torch.tensor([[True, False]])  # someone in door 0's doorway
    doors.set_time(times(1.5), held)  # both are due to close at 1 s
    assert doors.open.tolist() == [[True, False]]
    assert doors.switch_in[0].tolist() == pytest.approx([0.0, 2.5])  # 0: it closes as soon as it is clear
    doors.set_time(times(1.6), torch.tensor([[False, False]]))
    assert doors.open.tolist() == [[False, False]]


def test_presence_does_not_open_a_closed_door():
    doors = timed_doors()
    doors.set_time(times(2.0), torch.tensor([[True, True]]))
    assert doors.open.tolist() == [[False, False]]


def test_occupied_is_a_distance_to_the_panel():
    doors = timed_doors()
    pos = torch.tensor([[[0.15, 0.4], [5.0, 5.0]]])  # 0.15 m beside door 0, and far away
    assert doors.occupied(pos, reach=0.2).tolist() == [[True, False]]
    assert doors.occupied(pos, reach=0.1).tolist() == [[False, False]]


def test_open_doors_are_parked_apart_and_leave_no_segment():
    doors = timed_doors()
    doors.open[:] = torch.tensor([[True, False]])
    assert doors.positions()[0].tolist() == [[PARK, PARK], [2.0, 0.0]]
    doors.open[:] = True
    assert doors.positions()[0].tolist() == [[PARK, PARK], [2.0 + PARK + 10.0, PARK + 10.0]]
    a, b, there = doors.segments()
    assert a[0].tolist() == [[0.0, -0.5], [2.0, -0.5]] and b[0].tolist() == [[0.0, 0.5], [2.0, 0.5]]
    assert there.tolist() == [[False, False]]
    assert doors.centres().tolist() == [[0.0, 0.0], [2.0, 0.0]]


def test_the_world_options_override_every_door():
    doors = Doors(DOORS, batch_dim=1, period=(2.0, 3.0), open_fraction=0.5)
    assert doors.low.tolist() == [2.0, 2.0] and doors.high.tolist() == [3.0, 3.0]
    assert doors.open_fraction.tolist() == [0.5, 0.5]


def test_resample_draws_periods_then_phases():
    torch.manual_seed(0)
    doors = Doors(DOORS, batch_dim=3)
    doors.resample()
    torch.manual_seed(0)
    period = 4.0 + 2.0 * torch.rand(3, 2)  # the order of the draws is part of a seed's meaning
    assert torch.equal(doors.period, period)
    assert torch.equal(doors.phase, period * torch.rand(3, 2))


def test_resample_changes_only_the_environments_asked_for():
    torch.manual_seed(1)
    doors = Doors(DOORS, batch_dim=4)
    doors.resample()
    doors.open[:] = True
    before_period, before_phase = doors.period.clone(), doors.phase.clone()
    doors.resample(slice(1, 3))
    kept = [0, 3]
    assert torch.equal(doors.period[kept], before_period[kept]) and torch.equal(doors.phase[kept], before_phase[kept])
    assert not torch.equal(doors.period[1:3], before_period[1:3])
    assert doors.open.tolist() == [[True, True], [False, False], [False, False], [True, True]]
    assert bool(((doors.period >= 4.0) & (doors.period <= 6.0)).all())
    assert bool(((doors.phase >= 0.0) & (doors.phase < doors.period)).all())


def test_no_gates_draw_no_random_numbers():
    state = torch.get_rng_state()
    Doors([], batch_dim=2).resample()
    Barriers([], batch_dim=2).resample()
    assert torch.equal(torch.get_rng_state(), state)


def timed_barrier(b: int, phase: float = 0.0) -> Barriers:
    bars = Barriers([BARRIER], batch_dim=b)
    bars.period[:] = 8.0
    bars.phase[:] = phase
    return bars


def test_a_barrier_slides_sinusoidally():
    bars = timed_barrier(b=5)  # 0.7 sin(2 pi t / 8): peaks at 2 s, back at 4 s, lowest at 6 s
    assert bars.at(times(0.0, 2.0, 4.0, 6.0, 1.0))[:, 0].tolist() == pytest.approx(
        [0.0, 0.7, 0.0, -0.7, 0.7 / math.sqrt(2)], abs=1e-6
    )
    assert timed_barrier(b=1, phase=math.pi / 2).at(times(0.0)).item() == pytest.approx(0.7)


def test_a_barrier_moves_its_body_and_segment_along_its_axis():
    bars = timed_barrier(b=2)
    bars.set_time(times(0.0, 2.0))
    assert bars.offset[:, 0].tolist() == pytest.approx([0.0, 0.7], abs=1e-6)
    assert bars.positions()[:, 0].flatten().tolist() == pytest.approx([1.0, 0.0, 1.0, 0.7], abs=1e-6)
    a, b, valid = bars.segments()
    assert a[1, 0].tolist() == pytest.approx([1.0, 0.2], abs=1e-6)
    assert b[1, 0].tolist() == pytest.approx([1.0, 1.2], abs=1e-6)
    assert bool(valid.all())


def test_barrier_resample_changes_only_the_environments_asked_for():
    torch.manual_seed(2)
    bars = Barriers([BARRIER], batch_dim=3)
    bars.resample()
    torch.manual_seed(2)
    assert torch.equal(bars.period, 8.0 + 2.0 * torch.rand(3, 1))  # periods, then phases
    assert torch.equal(bars.phase, 2 * math.pi * torch.rand(3, 1))
    before = bars.phase.clone()
    bars.resample(torch.tensor([2]))
    assert torch.equal(bars.phase[:2], before[:2]) and not torch.equal(bars.phase[2], before[2])
    assert bool(((bars.phase >= 0.0) & (bars.phase < 2 * math.pi)).all())
