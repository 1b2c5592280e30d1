"""The shaping terms and user-written terms on scripted trajectories."""

import pytest
import torch

import mingle
from mingle.world.metrics import stall_clock

from helpers import drive, make_world


def info_of(infos, robot=0):
    return {k: x[0].item() for k, x in infos[robot].items() if k != "state"}


def test_overshoot_penalises_speed_on_the_goal_and_leaving_it():
    env, sc = make_world(layout="open", n_agents=1, reward={"overshoot": 1.0})
    sc.place(pos=[[0.5, 0.0]], heading=[0.0], goal=[[1.0, 0.0]])
    seen = []
    for _ in range(32):  # 0.02 m per step: on the goal from x = 0.92 (step 21) to x = 1.08 (step 29)
        _, _, _, infos = drive(env, 0.2, 0.0, 1)
        seen.append(info_of(infos)["reward_overshoot"])
    assert seen[:20] == [0.0] * 20  # not there yet
    assert seen[20] == pytest.approx(-0.2 / 0.22, abs=1e-4)  # on the goal at 0.2 of 0.22 m/s
    assert seen[-1] == -1.0  # drove through and off it


def test_deadlock_bites_after_the_stall_window_and_not_on_the_goal():
    env, sc = make_world(layout="open", n_agents=2, reward={"deadlock": 2.0}, deadlock_s=0.45)
    sc.place(pos=[[0.0, 0.0], [1.0, 1.0]], heading=[0.0, 0.0], goal=[[-1.0, 0.0], [1.0, 1.0]])
    seen = []
    for _ in range(6):
        _, _, _, infos = drive(env, 0.0, 0.0, 1)
        seen.append((info_of(infos, 0)["reward_deadlock"], info_of(infos, 1)["reward_deadlock"]))
    assert [a for a, _ in seen] == [0.0, 0.0, 0.0, 0.0, -2.0, -2.0]  # stalled 0.5 s >= 0.45 s at step 5
    assert all(b == 0.0 for _, b in seen)  # robot 1 stands on its goal: that is not a deadlock


def test_stall_clock_counts_and_resets():
    prev = torch.tensor([[0.3, 0.3, 0.3]])
    progress = torch.tensor([[0.0, 0.05, 0.0]])
    on_goal = torch.tensor([[False, False, True]])
    out = stall_clock(prev, progress, on_goal, dt=0.1, min_progress=0.002)
    assert torch.allclose(out, torch.tensor([[0.4, 0.0, 0.0]]))


def test_occupancy_coordination_and_spacing():
    reward = {"occupancy": 1.0, "coordination": 1.0, "spacing": 1.0}
    env, sc = make_world(layout="open", n_agents=3, reward=reward, spacing=0.3)
    # robot 0 on its goal, robots 1 and 2 away, 0.15 m apart surface to surface
    sc.place(
        pos=[[-1.0, 1.0], [0.0, 0.0], [0.36, 0.0]],
        heading=[0.0, 0.0, 0.0],
        goal=[[-1.0, 1.0], [0.0, -1.0], [1.0, -1.0]],
    )
    _, _, _, infos = drive(env, 0.0, 0.0, 1)
    r0, r1, r2 = (info_of(infos, i) for i in range(3))
    assert (r0["reward_occupancy"], r1["reward_occupancy"]) == (1.0, 0.0)
    # every robot pays the share of the team still travelling, arrived or not
    assert r0["reward_coordination"] == pytest.approx(-2 / 3)
    assert r1["reward_coordination"] == pytest.approx(-2 / 3)
    assert r1["reward_spacing"] == pytest.approx(-(1 - 0.15 / 0.3), abs=1e-4)
    assert r0["reward_spacing"] == 0.0  # far from everyone


def shaky(view):
    """A user-written term: minus the forward speed (m/s)."""
    return -view.speed


def test_user_written_term_is_weighted_logged_and_summed():
    env, sc = make_world(layout="open", n_agents=1, reward_terms={"shaky": shaky}, reward={"shaky": 0.5, "time": 0.0})
    sc.place(pos=[[0.0, 0.0]], heading=[0.0], goal=[[0.0, 1.0]])
    _, rewards, _, infos = drive(env, 0.2, 0.0, 1)
    assert info_of(infos)["reward_shaky"] == pytest.approx(-0.1, abs=1e-4)
    # driving sideways to the goal: almost no progress, so the reward is the user's term and
    # the small progress and distance terms
    info = info_of(infos)
    assert rewards[0][0].item() == pytest.approx(-0.1 + info["reward_progress"] + info["reward_distance"], abs=1e-4)


def test_user_term_by_import_path_defaults_to_weight_one():
    env, sc = make_world(layout="open", n_agents=1, reward_terms={"park": "mingle.world.rewards:occupancy"})
    sc.place(pos=[[0.0, 0.0]], heading=[0.0], goal=[[0.0, 0.0]])
    _, _, _, infos = drive(env, 0.0, 0.0, 1)
    assert info_of(infos)["reward_park"] == 1.0


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"reward_terms": {"goal": shaky}}, "built-in term"),
        ({"reward_terms": {"x": "no.such.module:f"}}, "cannot import"),
        ({"reward_terms": {"x": 3}}, "must be a function"),
        ({"reward": {"mine": 1.0}}, "unknown reward term"),
        ({"deadlock_s": 0.0}, "deadlock_s must be a positive finite number"),
        ({"spacing": -1.0}, "spacing must be a positive finite number"),
        ({"goal_spacing": 0.1}, "goal_spacing must be"),
    ],
)
def test_bad_shaping_options_are_named(options, message):
    with pytest.raises(ValueError, match=message):
        make_world(layout="open", n_agents=1, **options)


def test_a_term_of_the_wrong_shape_is_reported_before_any_step():
    with pytest.raises(ValueError, match="bad"):
        make_world(layout="open", n_agents=2, reward_terms={"bad": lambda v: v.dist[:, 0]})


def test_goal_spacing_spreads_goals_and_limits_the_team():
    def goal_places(sc):
        return next(centres for kind, _, centres, _ in sc.places if kind == "goal")

    _, packed = make_world(layout="doors", n_agents=4)
    _, spread = make_world(layout="doors", n_agents=4, goal_spacing=0.5)
    pitch = torch.cdist(goal_places(spread), goal_places(spread)) + torch.eye(len(goal_places(spread))) * 10
    # the goal region is 1.3 m x 2.1 m less a robot radius at the walls: 2 x 4 places 0.5 m apart
    assert len(goal_places(spread)) == 8 < len(goal_places(packed))
    assert pitch.amin() >= 0.5
    with pytest.raises(ValueError, match="can hold"):
        mingle.make_env(layout="doors", n_agents=6, goal_spacing=1.2, num_envs=1)


def test_training_logs_each_terms_return_and_they_add_up(tmp_path):
    overrides = ["env.layout=open", "env.n_agents=2", "env.num_envs=8", "env.max_steps=40"]
    overrides += ["train.frames=640", "train.frames_per_batch=320", "train.minibatch_size=160", "train.epochs=1"]
    overrides += ["+env.reward={spacing: 0.5}", f"log.dir={tmp_path}", "log.progress=false", "log.gif=false"]
    history = mingle.train(mingle.config(overrides)).history
    for row in history:  # each batch holds whole episodes, so the terms' returns sum to the return
        parts = [v for k, v in row.items() if k.startswith("return_")]
        assert len(parts) == len(mingle.DEFAULT_REWARD_WEIGHTS)
        assert sum(parts) == pytest.approx(row["mean_episode_reward"], abs=1e-4)
    header = next(tmp_path.glob("*/progress.csv")).read_text().splitlines()[0]
    assert "return_spacing" in header and "return_progress" in header


def test_blocking_charges_the_parked_robot_beside_a_held_teammate():
    env, sc = make_world(layout="open", n_agents=4, reward={"blocking": 1.0}, spacing=0.3, deadlock_s=0.45)
    # robot 0 parked on its goal, robot 1 standing 0.15 m from it (surface to surface), off its goal;
    # robot 2 parked with nobody near; robot 3 off its goal, alone
    sc.place(
        pos=[[-1.0, 1.0], [-0.64, 1.0], [1.0, 1.0], [0.0, -1.0]],
        heading=[0.0] * 4,
        goal=[[-1.0, 1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, -1.0]],
    )
    _, _, _, infos = drive(env, 0.0, 0.0, 1)  # 0.1 s: no whole deadlock window yet, so nobody is held
    assert [info_of(infos, i)["reward_blocking"] for i in range(4)] == [0.0] * 4
    _, _, _, infos = drive(env, 0.0, 0.0, 9)  # 1 s: robots 1 and 3 held, only robot 1 beside a parked one
    assert [info_of(infos, i)["reward_blocking"] for i in range(4)] == [-1.0, 0.0, 0.0, 0.0]


def test_blocking_spares_a_parked_robot_whose_neighbour_gets_on():
    from dataclasses import replace

    from mingle.world.rewards import blocking, probe_view

    v = probe_view(2, window=5, batch=1)  # every constant 1, so the window (1 s) is whole at t = 1 s
    v = replace(v, radius=0.1, spacing=0.3, deadlock_s=1.0, min_net_progress=0.05)
    v = replace(v, pos=torch.tensor([[[0.0, 0.0], [0.4, 0.0]]]), on_goal=torch.tensor([[True, False]]))
    window = torch.ones(1, 2, 6)
    still = replace(v, dist_window=window, dist=torch.ones(1, 2))
    assert blocking(still).tolist() == [[-1.0, 0.0]]  # 0.2 m apart, robot 1 held: robot 0 pays
    moving = replace(still, dist=torch.tensor([[1.0, 0.9]]))  # robot 1 gained 0.1 m over the window
    assert blocking(moving).tolist() == [[0.0, 0.0]]
    far = replace(still, pos=torch.tensor([[[0.0, 0.0], [0.6, 0.0]]]))  # 0.4 m apart, beyond spacing
    assert blocking(far).tolist() == [[0.0, 0.0]]
