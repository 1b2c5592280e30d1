"""The TorchRL environment: specs, construction routes, seeding, observations, errors."""

import math
import re

import pytest
import torch
import vmas
from torchrl.envs.libs.vmas import VmasEnv
from torchrl.envs.utils import check_env_specs

import mingle
from mingle import MingleScenario, make_env, scenario_of

from helpers import make_world


@pytest.mark.parametrize("layout", mingle.list_layouts())
def test_every_layout_passes_torchrl_spec_checks(layout):
    env = make_env(layout=layout, n_agents=3, num_envs=4, seed=0)
    check_env_specs(env)
    td = env.reset()
    assert td["agents", "observation"].shape == (4, 3, 24 + 12)
    assert td["state"].dim() == 2 and td["state"].shape[0] == 4
    assert ("agents", "info", "state") not in td.keys(True)


def test_three_ways_to_build_the_world():
    raw = vmas.make_env(scenario=MingleScenario(), num_envs=2, layout="corridor", n_agents=2, seed=0)
    obs = raw.reset()
    assert len(obs) == 2 and obs[0].shape == (2, 36)
    wrapped = VmasEnv(scenario=MingleScenario(), num_envs=2, layout="corridor", n_agents=2, seed=0)
    assert wrapped.reset()["agents", "observation"].shape == (2, 2, 36)
    assert "agents" in wrapped.group_map
    env = make_env(layout="corridor", n_agents=2, num_envs=2, max_steps=7)
    assert env.rollout(100).shape == (2, 7)  # the horizon ends the episode


def rollout(seed, steps=20):
    env = make_env(layout="clutter", n_agents=3, num_envs=4, seed=seed)
    torch.manual_seed(123)  # the random actions
    return env.rollout(steps)


def test_same_seed_same_rollout_other_seed_other_rollout():
    a, b, c = rollout(7), rollout(7), rollout(8)
    assert torch.equal(a["next", "agents", "observation"], b["next", "agents", "observation"])
    assert torch.equal(a["next", "state"], b["next", "state"])
    assert not torch.equal(a["agents", "observation"][:, 0], c["agents", "observation"][:, 0])


def test_environments_in_a_batch_differ():
    env = make_env(layout="open", n_agents=2, num_envs=8, seed=0)
    pos = env.reset()["state"][:, :2]
    assert torch.unique(pos, dim=0).shape[0] == 8


def test_observation_is_relative_and_local():
    _, sc = make_world(layout="open", n_agents=2, neighbour_range=1.5)
    sc.place(pos=[[0.0, 0.0], [0.0, 1.0]], heading=[math.pi / 2, 0.0], goal=[[1.0, 0.0], [0.0, -1.0]])
    obs, part = sc.observation(sc.world.agents[0])[0], sc.observation_layout()
    assert obs[part["goal_distance"]].item() == pytest.approx(1.0)
    assert obs[part["goal_bearing_cos_sin"]].tolist() == pytest.approx([0.0, -1.0], abs=1e-6)  # to its right
    assert obs[part["neighbour_offset"]].tolist() == pytest.approx([1.0, 0.0], abs=1e-6)  # straight ahead
    assert obs[part["neighbour_seen"]].item() == 1.0
    sc.place(pos=[[0.0, 0.0], [0.0, 1.2]])
    _, sc2 = make_world(layout="open", n_agents=2, neighbour_range=1.0)
    sc2.place(pos=[[0.0, 0.0], [0.0, 1.2]])
    far = sc2.observation(sc2.world.agents[0])[0]
    assert far[part["neighbour_offset"]].tolist() == [0.0, 0.0] and far[part["neighbour_seen"]].item() == 0.0


def test_door_beacon_reports_the_nearest_door():
    _, sc = make_world(layout="doors", n_agents=1, door_open_fraction=1.0)
    sc.place(pos=[[-1.0, -0.65]], heading=[0.0])
    obs, part = sc.observation(sc.world.agents[0])[0], sc.observation_layout()
    assert obs[part["door_offset"]].tolist() == pytest.approx([1.0, 0.0], abs=1e-6)
    assert obs[part["door_open"]].item() == 1.0
    _, sc = make_world(layout="doors", n_agents=1, door_beacon=False)
    assert sc.observation(sc.world.agents[0]).shape[-1] == 24 + 8


def test_global_state_holds_poses_goals_and_doors():
    env = make_env(layout="doors", n_agents=2, num_envs=3, seed=0)
    td = env.reset()
    sc = scenario_of(env)
    state = td["state"]
    assert state.shape == (3, 8 * 2 + 2 + 1)  # 8 per robot, 2 doors, the time left
    layout = sc.state_layout()
    assert layout["robots"] == slice(0, 16) and layout["door_open"] == slice(16, 18)
    assert torch.allclose(state[:, 0:2], sc.view.pos[:, 0])
    assert torch.allclose(state[:, 6:8], sc.goals[:, 0])
    assert torch.equal(state[:, 16:18], sc.door_open.float())
    assert torch.equal(state[:, 18], torch.ones(3))  # the whole episode is still to run
    td = env.rollout(30)
    assert torch.allclose(td["next", "state"][:, -1, 18], torch.full((3,), 1 - 30 / 300))


def test_time_left_can_be_observed_by_the_actor_too():
    env = make_env(layout="doors", n_agents=2, num_envs=2, seed=0, time_in_obs=True, time_in_state=False)
    sc = scenario_of(env)
    td = env.rollout(10)
    where = sc.observation_layout()["time_left"]
    assert where.stop == td["agents", "observation"].shape[-1]
    assert torch.allclose(td["next", "agents", "observation"][:, -1, :, where], torch.full((2, 2, 1), 1 - 10 / 300))
    assert td["state"].shape[-1] == 8 * 2 + 2  # no time in the state


def test_spawns_are_clear_of_walls_and_each_other():
    env = make_env(layout="doors", n_agents=8, num_envs=64, seed=1)
    env.reset()
    sc = scenario_of(env)
    for key in ("collision_agent", "collision_wall", "collision_obstacle"):
        assert sc.metrics[key].sum() == 0, key
    goals = sc.goals
    gap = torch.cdist(goals, goals) + torch.eye(8) * 10
    assert gap.min() > 2 * 0.105


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"layout": "maze"}, "layout must be one of"),
        ({"n_agents": 0}, "n_agents"),
        ({"n_agents": 40}, re.escape("n_agents must be an integer in [1, 24] (what layout 'doors' holds), got 40")),
        ({"num_envs": 0}, "num_envs"),
        ({"max_steps": 0}, "max_steps"),
        ({"robot": "kobuki"}, "robot must be one of"),
        ({"n_rays": 0}, "n_rays"),
        ({"lidar_dropout": 1.5}, "lidar_dropout"),
        ({"lidar_noise_std": -0.1}, "lidar_noise_std"),
        ({"goal_radius": -1.0}, "goal_radius"),
        ({"reward": {"speed": 1.0}}, "unknown reward term"),
        ({"lidar_nosie_std": 0.01}, "unknown world option"),
        ({"layout": "clutter", "n_obstacles": 500}, "n_obstacles must be at most"),
        ({"door_open_fraction": 2.0}, "door_open_fraction"),
    ],
)
def test_bad_input_is_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        make_env(**{"num_envs": 1, **kwargs})


def layout(**override):
    spec = {
        "name": "t",
        "size": [3.0, 2.0],
        "routes": [{"spawn": [[-1, -0.5], [-0.5, 0.5]], "goal": [[0.5, -0.5], [1, 0.5]]}],
    }
    spec.update(override)
    return spec


@pytest.mark.parametrize(
    "override, message",
    [
        ({"size": [0.0, 2.0]}, "size must be positive"),
        ({"walls": [[[0, -1], [0, 1]]], "doors": [{"wall": 0, "width": 2.5}]}, "wider than its wall"),
        ({"walls": [[[0, -1], [0, 1]]], "doors": [{"wall": 0, "width": 0.6, "at": 0.1}]}, "so the door fits"),
        ({"walls": [[[0, -1], [0, 1]]], "doors": [{"wall": 3, "width": 0.6}]}, "wall index"),
        ({"routes": [{"spawn": [[-9, -0.5], [-0.5, 0.5]], "goal": [[0.5, -0.5], [1, 0.5]]}]}, "outside the arena"),
        ({"routes": []}, "at least one route"),
        ({"wals": []}, "unknown field"),
    ],
)
def test_bad_layouts_are_named(override, message):
    with pytest.raises(ValueError, match=message):
        mingle.load_layout(layout(**override))


def test_door_gap_is_cut_out_of_its_wall():
    parsed = mingle.load_layout(layout(walls=[[[0, -1], [0, 1]]], doors=[{"wall": 0, "at": 0.5, "width": 0.4}]))
    inner = [torch.tensor(w).flatten().tolist() for w in parsed.walls if w[0][0] == 0 and w[1][0] == 0]
    assert inner == [pytest.approx([0, -1, 0, -0.7]), pytest.approx([0, -0.3, 0, 1])]
    assert torch.tensor(parsed.doors[0].segment).flatten().tolist() == pytest.approx([0, -0.7, 0, -0.3])
    assert len(parsed.walls) == 2 + 4  # the boundary is added


def test_a_registered_layout_is_usable_by_name():
    mingle.register_layout(layout(name="tiny-test"))
    env = make_env(layout="tiny-test", n_agents=2, num_envs=2)
    assert "tiny-test" in mingle.list_layouts()
    check_env_specs(env)


def test_resetting_one_environment_leaves_the_others_alone():
    env, sc = make_world(num_envs=3, layout="doors", n_agents=2)
    for _ in range(5):
        env.step([torch.tensor([[0.2, 0.3]]).expand(3, 2).clone() for _ in range(2)])
    before = sc.view.pos.clone(), sc.t.clone(), sc.goals.clone()
    env.reset_at(1)
    assert torch.equal(sc.view.pos[[0, 2]], before[0][[0, 2]]) and torch.equal(sc.goals[[0, 2]], before[2][[0, 2]])
    assert sc.t.tolist() == pytest.approx([0.5, 0.0, 0.5])
    assert not torch.equal(sc.view.pos[1], before[0][1])
    assert sc.metrics["collision_agent"][1].sum() == 0


def test_early_termination_resets_finished_environments_through_torchrl():
    env = make_env(layout="open", n_agents=1, num_envs=2, terminate_on_success=True, max_steps=50)
    sc = scenario_of(env)
    td = env.reset()
    sc.place(goal=sc.view.pos[:, :, :] + torch.tensor([[[0.05, 0.0]], [[1.0, 0.0]]]))
    td = env.step(env.rand_action(td))
    assert td["next", "done"].squeeze(-1).tolist() == [True, False]
    _, td_next = env.step_and_maybe_reset(env.rand_action(td))
    assert sc.t.tolist() == pytest.approx([0.0, 0.2])  # env 0 restarted, env 1 ran on


def test_a_narrow_strip_by_the_boundary_still_holds_robots():
    strip = layout(
        name="strip-test", routes=[{"spawn": [[-1.5, -1.0], [-1.2, 1.0]], "goal": [[1.2, -1.0], [1.5, 1.0]]}]
    )
    env = make_env(layout=strip, n_agents=4, num_envs=16, seed=0)
    env.reset()
    sc = scenario_of(env)
    assert sc.metrics["collision_wall"].sum() == 0
    assert bool((sc.view.pos[..., 0] >= -1.5 + 0.105).all())


def test_neighbour_motion_is_what_the_nearest_robot_broadcasts():
    env, sc = mingle.make_world(layout="open", n_agents=3, neighbour_motion=True, neighbour_range=1.0)
    at = sc.observation_layout()
    # robot 0 faces +x; robot 1 (0.5 m ahead) faces +y and sits on its goal; robot 2 is 2 m away, out of range of 0
    sc.place(
        pos=[[0.0, 0.0], [0.5, 0.0], [0.0, 2.0]],
        heading=[0.0, math.pi / 2, math.pi],
        goal=[[1, 1], [0.5, 0.0], [1, -1]],
    )
    o0, o1, o2 = (sc.observation(a)[0] for a in sc.world.agents)
    assert o0[at["neighbour_heading_cos_sin"]].tolist() == pytest.approx([0.0, 1.0], abs=1e-6)  # +90 degrees
    assert o0[at["neighbour_on_goal"]].item() == 1.0 and o0[at["neighbour_speed"]].item() == 0.0
    assert o1[at["neighbour_heading_cos_sin"]].tolist() == pytest.approx([0.0, -1.0], abs=1e-6)  # robot 0, seen from 1
    assert o1[at["neighbour_on_goal"]].item() == 0.0
    # robot 2's nearest is 2 m away, beyond neighbour_range: nothing seen, nothing heard
    assert o2[at["neighbour_heading_cos_sin"]].tolist() == [0.0, 0.0] and o2[at["neighbour_on_goal"]].item() == 0.0
    _, plain = mingle.make_world(layout="open", n_agents=3)  # off by default: existing checkpoints' observation
    assert "neighbour_on_goal" not in plain.observation_layout()
    assert sum(p.width for p in plain.observation_parts()) == sum(p.width for p in sc.observation_parts()) - 4
