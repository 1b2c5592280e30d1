"""Reward terms and metrics on scripted trajectories."""

import pytest
import torch

from mingle.world.metrics import episode_metrics, summarize

from helpers import drive, hand_rollout, make_world


def step_terms(env, v, w):
    _, rewards, _, infos = drive(env, v, w, 1)
    return rewards[0][0].item(), {k: x[0].item() for k, x in infos[0].items() if k != "state"}


def test_driving_to_the_goal_earns_progress_then_one_goal_bonus():
    env, sc = make_world(layout="open", n_agents=1)
    sc.place(pos=[[0.5, 0.0]], heading=[0.0], goal=[[1.0, 0.0]])
    totals, goal_bonus = [], []
    for _ in range(25):  # 0.02 m per step; on goal (< 0.1 m) from step 21 (x = 0.92)
        reward, info = step_terms(env, 0.2, 0.0)
        totals.append(reward)
        goal_bonus.append(info["reward_goal"])
        if len(totals) == 1:  # 0.5 m -> 0.48 m from the goal
            assert info["reward_progress"] == pytest.approx(10.0 * (0.5 - 0.99 * 0.48), abs=1e-4)
            assert info["reward_distance"] == pytest.approx(-0.1 * 0.48, abs=1e-4)
            assert info["reward_time"] == pytest.approx(-0.01)
            assert reward == pytest.approx(10.0 * 0.02 - 0.01, abs=1e-4)
    assert goal_bonus.index(5.0) == 20 and sum(goal_bonus) == 5.0
    assert info["arrived"] == 1.0 and info["time_to_goal"] == pytest.approx(2.1, abs=1e-5)
    assert info["reward_time"] == 0.0  # on the goal: no time penalty


def test_progress_with_the_distance_cost_sums_to_the_net_approach():
    env, sc = make_world(layout="open", n_agents=1)
    sc.place(pos=[[0.0, 0.0]], heading=[0.0], goal=[[-1.0, 0.0]])
    total = 0.0
    for v in [0.2] * 10 + [-0.2] * 15:  # away 0.2 m, then back 0.3 m
        info = step_terms(env, v, 0.0)[1]
        total += info["reward_progress"] + info["reward_distance"]
    assert total == pytest.approx(10.0 * (1.0 - 0.9), abs=1e-3)  # no gain from going back and forth


def test_contacts_are_penalised_per_step():
    env, sc = make_world(layout="open", n_agents=2)
    sc.place(pos=[[0.0, 0.0], [0.3, 0.0]], heading=[0.0, torch.pi], goal=[[-1.0, 1.0], [1.0, 1.0]])
    _, rewards, _, infos = drive(env, 0.22, 0.0, 5)  # drive head-on into each other
    assert infos[0]["reward_collision_agent"].item() == -1.0
    assert infos[1]["reward_collision_agent"].item() == -1.0

    env, sc = make_world(layout="open", n_agents=1, reward={"collision_wall": 2.5})
    sc.place(pos=[[1.2, 0.0]], heading=[0.0], goal=[[-1.0, 0.0]])
    _, _, _, infos = drive(env, 0.22, 0.0, 10)
    assert infos[0]["collision_wall"].item() == 1.0
    assert infos[0]["reward_collision_wall"].item() == -2.5


def test_idle_and_blocked_flags():
    env, sc = make_world(layout="open", n_agents=1)
    sc.place(pos=[[0.0, 0.0]], heading=[0.0], goal=[[-1.0, 0.0]])
    info = step_terms(env, 0.0, 0.0)[1]
    assert info["idle"] == 1.0 and info["blocked"] == 0.0  # nothing close ahead
    info = step_terms(env, 0.0, 1.0)[1]
    assert info["idle"] == 0.0  # turning counts as moving

    sc.place(pos=[[1.25, 0.0]], heading=[0.0], goal=[[1.25, 1.0]])  # 0.25 m from the wall ahead
    assert step_terms(env, 0.0, 0.0)[1]["blocked"] == 1.0
    sc.place(pos=[[1.25, 0.0]], heading=[0.0], goal=[[1.25, 1.0]])
    assert step_terms(env, 0.2, 0.0)[1]["blocked"] == 1.0  # pushing on towards the wall gains nothing
    sc.place(pos=[[1.25, 0.0]], heading=[0.0], goal=[[-1.0, 0.0]])
    assert step_terms(env, -0.2, 0.0)[1]["blocked"] == 0.0  # backing away towards the goal


def test_success_needs_every_robot_on_goal_at_once_and_sticks():
    env, sc = make_world(layout="open", n_agents=2)
    sc.place(pos=[[0.0, 0.0], [0.0, 1.0]], heading=[0.0, 0.0], goal=[[0.05, 0.0], [0.5, 1.0]])
    assert sc.metrics["success"][0].tolist() == [0.0, 0.0]
    sc.place(pos=[[0.0, 0.0], [0.45, 1.0]])
    assert sc.metrics["success"][0].tolist() == [1.0, 1.0]
    sc.place(pos=[[-1.0, 0.0], [0.45, 1.0]])
    assert sc.metrics["success"][0].tolist() == [1.0, 1.0]
    env.reset()
    assert sc.metrics["success"].sum().item() == 0.0


def test_terminate_on_success_ends_the_episode():
    env, sc = make_world(layout="open", n_agents=1, terminate_on_success=True)
    sc.place(pos=[[0.0, 0.0]], heading=[0.0], goal=[[0.3, 0.0]])
    assert not env.done().any()
    _, _, done, _ = drive(env, 0.22, 0.0, 10)
    assert done.all()


def test_summarize_counts_by_hand():
    td = hand_rollout()
    out = summarize(td, dt=0.1, min_idle_s=0.3)
    assert out["success_rate"] == 0.5
    assert out["arrival_rate"] == 0.5
    assert out["mean_time_to_goal_s"] == pytest.approx(0.3)
    assert out["collisions_agent_agent"] == pytest.approx((2 + 2) / 2)  # two onsets, two robots, env 0
    assert out["collision_free_rate"] == 0.5
    assert out["mean_return"] == pytest.approx((4 + 8 + 0 + 0) / 4)
    assert out["idle_agents"] == pytest.approx(0.5)  # env 1's robot 0 idles 0.3 s
    td["next", "done"][0, 1] = True  # env 0 ends at step 1: before the second contact and success
    out = summarize(td, dt=0.1, min_idle_s=0.3)
    assert out["collisions_agent_agent"] == pytest.approx(1.0)
    assert out["success_rate"] == 0.0


def test_proximity_ramps_from_the_safety_margin_to_contact():
    env, sc = make_world(layout="open", n_agents=1, reward={"proximity": 2.0}, safety_margin=0.1)
    # clearance to the wall at x = 1.5: 1.5 - 0.105 - x
    for x, expected in [(1.2, 0.0), (1.5 - 0.105 - 0.05, -1.0), (1.5 - 0.105 - 0.025, -1.5)]:
        sc.place(pos=[[x, 0.0]], heading=[0.0], goal=[[-1.0, 0.0]])
        assert sc.view.clearance[0, 0].item() == pytest.approx(1.5 - 0.105 - x, abs=1e-5)
        assert step_terms(env, 0.0, 0.0)[1]["reward_proximity"] == pytest.approx(expected, abs=1e-4)


def test_crowding_and_the_nearest_gap_against_hand_computed_gaps():
    env, sc = make_world(layout="open", n_agents=3, spacing=0.3)
    r = sc.world.agents[0].shape.radius  # 0.105 m
    # centres 0.4 m and 0.8 m apart on a line: gaps 0.4 - 2r = 0.19 m (below spacing) and 0.59 m
    sc.place(pos=[[0.0, 0.0], [0.4, 0.0], [1.2, 0.0]], heading=[0.0, 0.0, 0.0], goal=[[-1, 1], [0, 1], [1, 1]])
    assert sc.metrics["min_gap_m"][0].tolist() == pytest.approx([0.4 - 2 * r, 0.4 - 2 * r, 0.8 - 2 * r], abs=1e-5)
    assert sc.metrics["crowded"][0].tolist() == [1.0, 1.0, 0.0]


def test_overshoots_count_each_time_a_robot_leaves_its_goal_after_arriving():
    td = hand_rollout()
    info = td["next", "agents", "info"]
    # env 0, robot 0 arrives at step 1: on its goal at step 1, off at step 2, back at 3 -> one overshoot
    info["on_goal"][0, :, 0, 0] = torch.tensor([0.0, 1.0, 0.0, 1.0])
    info["on_goal"][0, 3, 1, 0] = 1.0  # robot 1 arrives at step 3 and stays
    info["overshoots"] = ((info["arrived"] > 0) & (info["on_goal"] == 0)).float()
    info["min_gap_m"] = torch.full_like(info["on_goal"], float("inf"))
    info["min_gap_m"][0, 2, 1, 0] = 0.25
    out = summarize(td, dt=0.1, min_idle_s=0.3)
    assert out["overshoots"] == pytest.approx((1 + 0) / 2)  # one overshoot in env 0, none in env 1
    each = episode_metrics(td, dt=0.1, min_idle_s=0.3)
    assert each["overshoots"].tolist() == [1.0, 0.0]
    assert each["min_gap_m"][0].item() == pytest.approx(0.25) and each["min_gap_m"][1].isnan()  # never finite
