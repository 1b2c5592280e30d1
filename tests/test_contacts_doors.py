"""Contacts are classified geometrically; doors and barriers block robots and move on schedule."""

import math

import pytest
import torch

from helpers import drive, make_world


def flags(sc, key):
    return sc.metrics[key][0].tolist()


def test_robot_robot_contact_is_below_the_sum_of_radii():
    _, sc = make_world(layout="open", n_agents=2)
    sc.place(pos=[[0.0, 0.0], [0.2, 0.0]])
    assert flags(sc, "collision_agent") == [1.0, 1.0]
    assert flags(sc, "collision_wall") == [0.0, 0.0]
    sc.place(pos=[[0.0, 0.0], [0.22, 0.0]])
    assert flags(sc, "collision_agent") == [0.0, 0.0]


def test_robot_wall_contact_is_below_the_radius():
    _, sc = make_world(layout="open", n_agents=1)
    sc.place(pos=[[1.5 - 0.1, 0.0]])
    assert flags(sc, "collision_wall") == [1.0]
    assert flags(sc, "collision_obstacle") == [0.0]
    sc.place(pos=[[1.5 - 0.11, 0.0]])
    assert flags(sc, "collision_wall") == [0.0]


def test_closed_door_and_obstacle_count_as_obstacles():
    _, sc = make_world(layout="doors", n_agents=1, door_open_fraction=0.0)
    sc.place(pos=[[-0.1, -0.65]])  # touching the closed lower door, clear of the wall ends
    assert flags(sc, "collision_obstacle") == [1.0]
    assert flags(sc, "collision_wall") == [0.0]

    _, sc = make_world(layout="clutter", n_agents=1, n_obstacles=1)
    radius = sc.obs_radius[0].item()
    sc.place(pos=[[0.0, 0.0]], obstacles=[[0.105 + radius - 0.01, 0.0]])
    assert flags(sc, "collision_obstacle") == [1.0]
    sc.place(pos=[[0.0, 0.0]], obstacles=[[0.105 + radius + 0.01, 0.0]])
    assert flags(sc, "collision_obstacle") == [0.0]


def test_closed_door_blocks_and_open_door_lets_through():
    env, sc = make_world(layout="doors", n_agents=1, door_open_fraction=0.0)
    sc.place(pos=[[-0.5, -0.65]], heading=[0.0])
    drive(env, 0.22, 0.0, 40)  # would travel 0.88 m
    assert sc.world.agents[0].state.pos[0, 0].item() < -0.105 + 0.03

    env, sc = make_world(layout="doors", n_agents=1, door_open_fraction=1.0)
    sc.place(pos=[[-0.5, -0.65]], heading=[0.0])
    drive(env, 0.22, 0.0, 40)
    assert sc.world.agents[0].state.pos[0, 0].item() == pytest.approx(0.38, abs=1e-3)


def test_door_follows_its_schedule():
    env, sc = make_world(layout="doors", n_agents=1)
    sc.place(pos=[[-1.5, 0.0]])
    sc.doors.period[:] = 2.0
    sc.doors.phase[:] = 0.0  # open for t in [0, 1) s, closed in [1, 2) s
    seen = []
    for _ in range(20):
        drive(env, 0.0, 0.0, 1)
        seen.append(sc.door_open[0, 0].item())
    # after step k the clock reads 0.1 k s
    expected = [((0.1 * k) % 2.0) < 1.0 - 1e-6 for k in range(1, 21)]
    assert seen == expected


def test_door_stays_open_while_a_robot_is_in_the_doorway():
    env, sc = make_world(layout="doors", n_agents=1)
    sc.doors.period[:] = 4.0
    sc.doors.phase[:] = 0.0  # scheduled open for t in [0, 2) s, closed in [2, 4) s
    sc.place(pos=[[0.0, -0.65]], heading=[0.0])  # standing in the lower doorway
    drive(env, 0.0, 0.0, 25)  # t = 2.5 s
    assert sc.door_open[0].tolist() == [True, False]
    assert sc.doors.switch_in[0, 0].item() == 0.0  # held: it closes as soon as the doorway clears
    drive(env, 0.22, 0.0, 10)  # drives out of the doorway
    assert sc.door_open[0, 0].item() is False


def test_barrier_slides_sinusoidally_and_blocks():
    env, sc = make_world(layout="barrier", n_agents=1)
    sc.barriers.period[:] = 8.0
    sc.barriers.phase[:] = 0.0
    sc.place(pos=[[-1.5, 0.0]])
    drive(env, 0.0, 0.0, 20)  # t = 2 s: a quarter period, the full amplitude
    assert sc.barriers.offset[0, 0].item() == pytest.approx(0.7, abs=1e-4)
    a, b, valid, s0 = sc.segments()
    assert a[0, s0].tolist() == pytest.approx([0.0, -0.5 + 0.7], abs=1e-4)
    entity = sc.bar_entities[0]
    assert entity.state.pos[0].tolist() == pytest.approx([0.0, 0.7], abs=1e-4)
    assert entity.state.rot[0, 0].item() == pytest.approx(math.pi / 2)
    sc.place(pos=[[-0.105 + 0.01, 0.7]])
    assert sc.metrics["collision_obstacle"][0, 0].item() == 1.0
    assert bool(valid.all())


def test_doors_differ_between_environments():
    _, sc = make_world(num_envs=64, layout="doors", n_agents=1)
    assert sc.doors.period.std().item() > 0.5
    assert sc.doors.phase.std().item() > 0.5
    assert torch.all((sc.doors.period >= 6.0) & (sc.doors.period <= 10.0))
