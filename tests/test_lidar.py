"""LiDAR ranges against distances worked out by hand."""

import math

import pytest
import torch

from mingle.world.geometry import point_segment_distance, ray_circle_hits, ray_segment_hits
from mingle.world.layouts import register_layout

from helpers import make_world


def test_ray_hits_a_segment_in_front_only():
    origin = torch.zeros(1, 1, 2)
    direction = torch.tensor([[[[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]]]])  # +x, -x, +y
    a, b = torch.tensor([[[2.0, -1.0]]]), torch.tensor([[[2.0, 1.0]]])
    hits = ray_segment_hits(origin, direction, a, b, torch.ones(1, 1, dtype=torch.bool))
    assert hits[0, 0, 0].item() == pytest.approx(2.0)
    assert math.isinf(hits[0, 0, 1].item())  # behind the ray
    assert math.isinf(hits[0, 0, 2].item())  # parallel to the segment
    masked = ray_segment_hits(origin, direction, a, b, torch.zeros(1, 1, dtype=torch.bool))
    assert math.isinf(masked[0, 0, 0].item())


def test_ray_hits_a_circle_at_its_near_side():
    origin = torch.zeros(1, 1, 2)
    direction = torch.tensor([[[[1.0, 0.0], [0.0, 1.0]]]])
    centre, radius = torch.tensor([[[3.0, 0.0]]]), torch.tensor([0.5])
    hits = ray_circle_hits(origin, direction, centre, radius, torch.ones(1, 1, 1, dtype=torch.bool))
    assert hits[0, 0, 0].item() == pytest.approx(2.5)
    assert math.isinf(hits[0, 0, 1].item())
    inside = ray_circle_hits(origin, direction, torch.zeros(1, 1, 2), radius, torch.ones(1, 1, 1, dtype=torch.bool))
    assert inside[0, 0].tolist() == [0.0, 0.0]


def test_point_segment_distance():
    p = torch.tensor([[0.0, 1.0], [3.0, 0.0]])
    a, b = torch.tensor([[-1.0, 0.0]]), torch.tensor([[1.0, 0.0]])
    d = point_segment_distance(p, a, b)
    assert d[:, 0].tolist() == pytest.approx([1.0, 2.0])  # to the interior, to an end


def test_beams_reach_the_walls_of_the_open_arena():
    _, sc = make_world(layout="open", n_agents=1)  # walls at x, y = +-1.5 m
    sc.place(pos=[[0.5, -0.2]], heading=[math.pi / 2])
    ranges = sc.view.lidar[0, 0]  # 24 beams, 15 degrees apart, beam 0 along the heading
    assert ranges[0].item() == pytest.approx(1.7, abs=1e-5)  # straight ahead: +y
    assert ranges[6].item() == pytest.approx(2.0, abs=1e-5)  # to the left: -x
    assert ranges[12].item() == pytest.approx(1.3, abs=1e-5)  # behind: -y
    assert ranges[18].item() == pytest.approx(1.0, abs=1e-5)  # to the right: +x
    assert ranges[3].item() == pytest.approx(1.7 * math.sqrt(2), abs=1e-4)  # 45 deg left: y = 1.5 first


def test_beams_see_other_robots_but_not_themselves():
    _, sc = make_world(layout="open", n_agents=2)
    sc.place(pos=[[-0.5, 0.0], [0.5, 0.0]], heading=[0.0, 0.0])
    ranges = sc.view.lidar[0]
    assert ranges[0, 0].item() == pytest.approx(1.0 - 0.105, abs=1e-5)
    assert ranges[1, 0].item() == pytest.approx(1.0, abs=1e-5)  # robot 1 looks at the wall
    assert ranges[1, 12].item() == pytest.approx(1.0 - 0.105, abs=1e-5)  # and back at robot 0


def test_readings_are_clamped_to_the_lds01_range():
    register_layout(
        {
            "name": "big-test",
            "size": [10.0, 10.0],
            "routes": [{"spawn": [[-1, -1], [1, 1]], "goal": [[-1, -1], [1, 1]]}],
        }
    )
    _, sc = make_world(layout="big-test", n_agents=2)
    sc.place(pos=[[0.0, 0.0], [0.15, 0.0]], heading=[0.0, 0.0])  # 0.045 m ahead: too close to read
    ranges = sc.view.lidar[0, 0]
    assert ranges[0].item() == pytest.approx(0.12)
    assert ranges[12].item() == pytest.approx(3.5)


@pytest.mark.parametrize("fraction, expected", [(1.0, 3.0), (0.0, 1.0)])
def test_doors_block_beams_only_when_closed(fraction, expected):
    _, sc = make_world(layout="doors", n_agents=1, door_open_fraction=fraction)
    sc.place(pos=[[-1.0, -0.65]], heading=[0.0])  # facing the lower door's centre
    assert sc.view.lidar[0, 0, 0].item() == pytest.approx(expected, abs=1e-5)


def test_range_noise_has_the_configured_spread():
    _, sc = make_world(num_envs=512, layout="open", n_agents=1, lidar_noise_std=0.01)
    sc.place(pos=[[0.0, 0.0]], heading=[0.0])
    error = sc.view.lidar[:, 0, 0] - 1.5
    assert error.std().item() == pytest.approx(0.01, rel=0.1)
    assert abs(error.mean().item()) < 0.002


def test_dropout_and_occlusion_read_max_range():
    _, sc = make_world(num_envs=256, layout="open", n_agents=1, lidar_dropout=0.3)
    sc.place(pos=[[0.0, 0.0]], heading=[0.0])
    lost = (sc.view.lidar == 3.5).float().mean().item()
    assert lost == pytest.approx(0.3, abs=0.03)

    _, sc = make_world(layout="open", n_agents=1, lidar_occluded=[(135.0, 225.0)])
    sc.place(pos=[[0.0, 0.0]], heading=[0.0])
    ranges = sc.view.lidar[0, 0]
    assert ranges[9:16].tolist() == [3.5] * 7  # beams at 135..225 degrees
    assert ranges[8].item() < 3.5 and ranges[16].item() < 3.5
