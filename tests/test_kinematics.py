"""The robots move as differential-drive TurtleBot3s: commanded velocity is actual velocity."""

import math

import pytest
import torch

from mingle import ROBOTS, make_env

from helpers import drive, make_world


def test_straight_line_matches_closed_form():
    env, sc = make_world()
    sc.place(pos=[[-1.0, -0.5]], heading=[0.3])
    drive(env, 0.2, 0.0, 30)  # 3 s at 0.2 m/s
    x, y = sc.world.agents[0].state.pos[0].tolist()
    assert x == pytest.approx(-1.0 + 0.6 * math.cos(0.3), abs=1e-4)
    assert y == pytest.approx(-0.5 + 0.6 * math.sin(0.3), abs=1e-4)
    assert sc.view.speed[0, 0].item() == pytest.approx(0.2, abs=1e-5)


def test_turning_in_place_keeps_position():
    env, sc = make_world()
    sc.place(pos=[[0.2, 0.1]], heading=[0.0])
    drive(env, 0.0, 1.5, 10)  # 1 s at 1.5 rad/s
    agent = sc.world.agents[0]
    assert agent.state.rot[0, 0].item() == pytest.approx(1.5, abs=1e-4)
    assert agent.state.pos[0].tolist() == pytest.approx([0.2, 0.1], abs=1e-6)
    assert sc.view.turn_rate[0, 0].item() == pytest.approx(1.5, abs=1e-5)


def test_arc_follows_a_circle():
    env, sc = make_world()
    sc.place(pos=[[0.0, -1.0]], heading=[0.0])
    v, w, t = 0.2, 0.5, 2.0
    drive(env, v, w, 20)
    radius = v / w  # centre of the turn at (0, -1 + radius)
    x, y = sc.world.agents[0].state.pos[0].tolist()
    assert x == pytest.approx(radius * math.sin(w * t), abs=2e-3)
    assert y == pytest.approx(-1.0 + radius * (1 - math.cos(w * t)), abs=2e-3)


@pytest.mark.parametrize("robot", ["burger", "waffle_pi"])
def test_commands_beyond_the_limits_are_clamped(robot):
    spec = ROBOTS[robot]
    env = make_env(layout="open", n_agents=1, num_envs=1, robot=robot)
    low = env.full_action_spec_unbatched["agents", "action"].space.low
    high = env.full_action_spec_unbatched["agents", "action"].space.high
    assert high.flatten().tolist() == pytest.approx([spec.max_linear, spec.max_angular])
    assert low.flatten().tolist() == pytest.approx([-spec.max_linear, -spec.max_angular])
    td = env.reset()
    td["agents", "action"] = torch.tensor([[[5.0, -9.0]]])
    out = env.step(td)
    obs = out["next", "agents", "observation"][0, 0]
    layout = env.base_env._env.scenario.observation_layout()
    # the chord of one step's arc is sinc(w dt / 2) of the path: within 0.5 % at full turn
    assert obs[layout["speed"]].item() == pytest.approx(spec.max_linear, rel=5e-3)
    assert obs[layout["turn_rate"]].item() == pytest.approx(-spec.max_angular, abs=1e-5)


def test_robot_radius_follows_the_model():
    _, sc = make_world(robot="waffle_pi")
    assert sc.world.agents[0].shape.radius == pytest.approx(0.22)
    _, sc = make_world()
    assert sc.world.agents[0].shape.radius == pytest.approx(0.105)
