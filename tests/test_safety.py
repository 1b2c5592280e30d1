"""The LiDAR safety filter: free distance in the swept corridor, and the speed cap."""

import math

import pytest
import torch

from mingle.world.safety import free_distance, limit_speed

from helpers import drive, make_world


def test_free_distance_only_counts_the_swept_corridor():
    angles = torch.tensor([0.0, math.pi / 2, math.pi, math.pi / 6])
    ranges = torch.tensor([[1.0, 0.15, 0.5, 3.0]])  # the side beam hits something 0.15 m to the left
    ahead, behind = free_distance(ranges, angles, radius=0.1, lateral_margin=0.05)
    assert ahead.item() == pytest.approx(0.9)  # the 30-degree beam is 1.5 m to the side: outside
    assert behind.item() == pytest.approx(0.4)
    angles = torch.tensor([math.pi / 6])
    ahead, _ = free_distance(torch.tensor([[0.2]]), angles, radius=0.1, lateral_margin=0.05)
    assert ahead.item() == pytest.approx(0.2 * math.cos(math.pi / 6) - 0.1)  # 0.1 m to the side: inside


def test_speed_cap_falls_to_zero_at_the_margin():
    v = torch.tensor([0.22, 0.22, 0.22, -0.22, 0.1])
    ahead = torch.tensor([1.0, 0.15, 0.05, 1.0, 1.0])
    behind = torch.tensor([1.0, 1.0, 1.0, 0.12, 1.0])
    out = limit_speed(v, ahead, behind, margin=0.1, gain=2.0)
    assert out.tolist() == pytest.approx([0.22, 0.1, 0.0, -0.04, 0.1])


@pytest.mark.parametrize("on", [True, False])
def test_filtered_robot_stops_short_of_the_wall(on):
    env, sc = make_world(layout="open", n_agents=1, safety_filter=on, safety_margin=0.1)
    sc.place(pos=[[0.9, 0.0]], heading=[0.0], goal=[[-1.0, 0.0]])  # 0.6 m from the wall at x = 1.5
    touched = False
    for _ in range(60):
        drive(env, 0.22, 0.0, 1)
        touched |= bool(sc.metrics["collision_wall"][0, 0])
    assert touched is (not on)
    if on:
        assert sc.view.clearance[0, 0].item() > 0.09
        drive(env, 0.0, 2.0, 5)  # turning is never limited
        assert sc.view.turn_rate[0, 0].item() == pytest.approx(2.0, abs=1e-4)


@pytest.mark.parametrize("on", [True, False])
def test_filter_cut_is_what_the_filter_refused(on):
    # a burger (0.22 m/s top speed) drives at a wall: nothing is cut in the open; pressed
    # against the wall the whole command is cut, and filter_cut pays -w * cut / 0.22 for it
    env, sc = make_world(
        layout="open", n_agents=1, safety_filter=on, safety_margin=0.1, reward={"filter_cut": 0.5, "crowd_cut": 0.5}
    )
    sc.place(pos=[[0.0, 0.0]], heading=[0.0], goal=[[-1.0, 0.0]])  # 1.5 m from the wall at x = 1.5
    drive(env, 0.2, 0.0, 1)
    assert sc.view.filter_cut[0, 0].item() == 0.0
    drive(env, 0.2, 0.0, 120)  # long enough to reach the wall
    _, rewards, _, infos = drive(env, 0.11, 0.0, 1)
    cut = 0.11 if on else 0.0
    assert sc.view.filter_cut[0, 0].item() == pytest.approx(cut, abs=1e-3)
    assert infos[0]["reward_filter_cut"][0].item() == pytest.approx(-0.5 * cut / 0.22, abs=5e-3)
    assert infos[0]["reward_crowd_cut"][0].item() == 0.0  # a wall's cut: no teammate near
    drive(env, -0.1, 0.0, 1)  # backing away is free
    assert sc.view.filter_cut[0, 0].item() == pytest.approx(0.0, abs=1e-6)


def test_crowd_cut_prices_only_a_cut_with_a_teammate_near():
    # robot 0 drives at robot 1, 0.14 m of free travel ahead (centres 0.35 m apart, radius 0.105):
    # the filter lets 2 * (0.14 - 0.1) = 0.08 of its 0.11 m/s through; robot 1 faces open floor
    env, sc = make_world(layout="open", n_agents=2, safety_filter=True, safety_margin=0.1, reward={"crowd_cut": 0.5})
    sc.place(pos=[[0.0, 0.0], [0.35, 0.0]], heading=[0.0, 0.0], goal=[[-1.0, 1.0], [-1.0, -1.0]])
    _, rewards, _, infos = drive(env, 0.11, 0.0, 1)
    cut = sc.view.filter_cut[0]
    assert cut.tolist() == pytest.approx([0.03, 0.0], abs=2e-3)
    assert sc.view.neighbour_gap[0, 0].item() < 0.3  # within spacing (0.3 m)
    assert infos[0]["reward_crowd_cut"][0].item() == pytest.approx(-0.5 * 0.03 / 0.22, abs=1e-2)
    assert infos[1]["reward_crowd_cut"][0].item() == 0.0
