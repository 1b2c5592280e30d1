"""The learning signal: the horizon as truncation, GAE's bootstrap, potential-based
progress for the discount used, and shaping terms that cannot be dodged or turned against
the team."""

import math
import re

import pytest
import torch
from tensordict import TensorDict
from torchrl.objectives.value import GAE

import mingle
from mingle.training.ppo import expand_team_flags

from helpers import drive, make_world


def test_the_horizon_is_a_truncation_and_success_a_termination():
    env = mingle.make_env(layout="corridor", n_agents=2, num_envs=3, seed=0, max_steps=20)
    td = env.rollout(20)
    assert td["next", "done"][:, -1].all() and td["next", "truncated"][:, -1].all()
    assert not td["next", "terminated"].any()
    assert not td["next", "done"][:, :-1].any()
    old = mingle.make_env(layout="corridor", n_agents=2, num_envs=3, seed=0, max_steps=20, horizon_as_terminal=True)
    td = old.rollout(20)
    assert td["next", "terminated"][:, -1].all()  # the tutorial's convention, kept on request
    # a true terminal: both robots put on their goals with terminate_on_success
    env = mingle.make_env(layout="open", n_agents=2, num_envs=2, seed=0, terminate_on_success=True)
    sc = mingle.scenario_of(env)
    td = env.reset()
    sc.place(pos=sc.goals)
    td.set(("agents", "action"), torch.zeros(2, 2, 2))
    out = env.step(td)
    assert out["next", "terminated"].all() and out["next", "done"].all()
    assert not out["next", "truncated"].any()


def test_the_training_env_truncates_in_both_worlds():
    for overrides in ([], ["env=vmas", "algo.critic_input=observations"]):
        cfg = mingle.config(["env.num_envs=2", *overrides])
        env = mingle.training.make_training_env(cfg)
        horizon = mingle.env.horizon_of(env)
        td = env.rollout(horizon)
        assert td["next", "truncated"][:, -1].all() and not td["next", "terminated"].any(), overrides
    cfg = mingle.config(["+experiment=tutorial", "env.num_envs=2"])
    td = mingle.training.make_training_env(cfg).rollout(cfg.env.max_steps)
    assert td["next", "terminated"][:, -1].all()  # the tutorial's own flags


def _three_steps(terminated_last: bool, cut: bool = False) -> TensorDict:
    """One env, 2 robots, 3 steps ending done; truncated or terminated at the last step, or (``cut``)
    not done at all: a batch that ends mid-episode, as a batch shorter than the horizon does."""
    done = torch.tensor([False, False, not cut]).view(1, 3, 1)
    terminated = done & terminated_last
    reward = torch.tensor([[1.0, 0.5], [0.0, 1.0], [2.0, -1.0]]).view(1, 3, 2, 1)
    return TensorDict(
        {
            "agents": {"observation": torch.tensor([0.0, 1.0, 2.0]).view(1, 3, 1, 1).expand(1, 3, 2, 1).clone()},
            "next": {
                "agents": {
                    "reward": reward,
                    "observation": torch.tensor([1.0, 2.0, 3.0]).view(1, 3, 1, 1).expand(1, 3, 2, 1).clone(),
                },
                "done": done,
                "terminated": terminated,
                "truncated": done & ~terminated,
            },
        },
        batch_size=[1, 3],
    )


@pytest.mark.parametrize(("terminated_last", "cut"), [(False, False), (True, False), (False, True)])
def test_gae_bootstraps_at_a_truncation_only(terminated_last, cut):
    gamma, lmbda = 0.9, 0.8

    def value(x):  # V(s) = 10 + s for robot 0, 20 + 2 s for robot 1
        return x * torch.tensor([1.0, 2.0]).view(2, 1) + torch.tensor([10.0, 20.0]).view(2, 1)

    critic = torch.nn.Module()
    critic.forward = value
    from tensordict.nn import TensorDictModule

    module = TensorDictModule(value, in_keys=[("agents", "observation")], out_keys=[("agents", "state_value")])
    gae = GAE(gamma=gamma, lmbda=lmbda, value_network=module, shifted=False)
    gae.set_keys(
        value=("agents", "state_value"),
        reward=("agents", "reward"),
        done=("agents", "done"),
        terminated=("agents", "terminated"),
        advantage="advantage",
        value_target="value_target",
    )
    td = expand_team_flags(_three_steps(terminated_last, cut), torch.Size([1, 3, 2, 1]))
    out = gae(td)
    r = td["next", "agents", "reward"][0, :, :, 0]  # [3, 2]
    v = value(torch.tensor([0.0, 1.0, 2.0]).view(3, 1, 1).expand(3, 2, 1))[..., 0]  # [3, 2]
    v_next = value(torch.tensor([1.0, 2.0, 3.0]).view(3, 1, 1).expand(3, 2, 1))[..., 0]
    keep = torch.tensor([1.0, 1.0, 0.0 if terminated_last else 1.0]).view(3, 1)  # bootstrap unless terminal
    delta = r + gamma * v_next * keep - v
    adv = torch.zeros(3, 2)
    adv[2] = delta[2]
    adv[1] = delta[1] + gamma * lmbda * adv[2]
    adv[0] = delta[0] + gamma * lmbda * adv[1]
    assert torch.allclose(out["advantage"][0, :, :, 0], adv, atol=1e-5)


def _discounted_progress(gamma: float, steps: int, seed: int):
    env, sc = make_world(layout="open", n_agents=2, num_envs=4, seed=seed, gamma=gamma, reward={"progress": 3.0})
    d0 = sc.view.dist.clone()
    total = torch.zeros(4, 2)
    gen = torch.Generator().manual_seed(seed)
    for t in range(steps):
        u = (torch.rand(4, 2, generator=gen) - 0.5) * torch.tensor([0.44, 4.0])
        env.step([u.clone(), (-u).clone()])
        total += gamma**t * sc.reward_terms["progress"]
    return total, d0, sc.view.dist


@pytest.mark.parametrize("gamma, seed", [(0.9, 0), (0.97, 1), (1.0, 2)])
def test_progress_is_potential_based_for_the_discount_used(gamma, seed):
    steps, w = 40, 3.0
    total, d0, d_end = _discounted_progress(gamma, steps, seed)
    # sum_t gamma^t r_t = gamma^T Phi(s_T) - Phi(s_0) with Phi = -w d
    assert torch.allclose(total, gamma**steps * (-w * d_end) + w * d0, atol=1e-4)


def test_progress_potential_is_zero_at_a_true_terminal():
    env, sc = make_world(layout="open", n_agents=1, num_envs=1, terminate_on_success=True, gamma=0.9)
    sc.place(pos=sc.goals[0] + torch.tensor([[0.05, 0.0]]))
    before = sc.view.dist.clone()
    drive(env, 0.0, 0.0, 1)
    assert sc.view.terminal.all()
    w = sc.weights["progress"]
    assert torch.allclose(sc.reward_terms["progress"], w * before)  # gamma * 0 - (-w d)


def test_progress_and_distance_add_up_to_the_gamma_one_form():
    env, sc = make_world(layout="open", n_agents=2, num_envs=3, seed=4)
    for _ in range(5):
        drive(env, 0.2, 0.5, 1)
        default = sc.reward_terms["progress"] + sc.reward_terms["distance"]
        assert torch.allclose(default, 10.0 * (sc.view.prev_dist - sc.view.dist), atol=1e-5)


def _deadlock_onset(pattern, steps: int = 100) -> float:
    """Seconds until the deadlock term first fires for a robot driven by ``pattern(step)``."""
    env, sc = make_world(layout="open", n_agents=1, num_envs=1, reward={"deadlock": 1.0}, deadlock_s=3.0)
    goal = sc.goals[0, 0]
    start = goal + torch.tensor([-1.5, 0.0])
    sc.place(pos=start[None], heading=torch.zeros(1))  # facing the goal, 1.5 m short of it
    for step in range(steps):
        v = pattern(step)
        env.step([torch.tensor([[v, 0.0]])])
        if sc.reward_terms["deadlock"].item() < 0:
            return (step + 1) * 0.1
    return math.inf


@pytest.mark.parametrize(
    "pattern",
    [
        lambda k: 0.2 if (k // 5) % 2 == 0 else -0.2,  # chapter 6's rocking robot
        lambda k: 0.02 if k % 2 == 0 else -0.019,  # creeps forward and back
        lambda k: 0.0,  # stands still
    ],
)
def test_deadlock_cannot_be_dodged_by_moving_back_and_forth(pattern):
    assert _deadlock_onset(pattern) <= 3.0 + 1.0


def test_deadlock_spares_a_robot_that_drives_to_its_goal():
    assert _deadlock_onset(lambda k: 0.1) == math.inf


def test_no_robot_gains_when_a_teammate_fails_under_coordination():
    n, pinned, episodes = 3, 1, 100
    weights = {k: 0.0 for k in mingle.DEFAULT_REWARD_WEIGHTS}
    weights["coordination"] = 1.0

    gen = torch.Generator().manual_seed(11)
    # random episodes: robots 0 and 2 cross the upper half; teammate j works in the lower
    # corner, so that holding it changes nothing but its own arrival
    lane = 0.3 + 0.9 * torch.rand(episodes, 2, generator=gen)
    start_x, goal_x = (
        -1.2 + 0.6 * torch.rand(episodes, 2, generator=gen),
        0.6 + 0.6 * torch.rand(episodes, 2, generator=gen),
    )
    pos = torch.zeros(episodes, n, 2)
    goal = torch.zeros(episodes, n, 2)
    pos[:, [0, 2]] = torch.stack((start_x, lane), -1)
    goal[:, [0, 2]] = torch.stack((goal_x, lane), -1)
    pos[:, pinned] = torch.tensor([-1.2, -1.2])
    goal[:, pinned] = torch.tensor([-0.6, -1.2])

    def returns(pin: bool) -> torch.Tensor:
        env, sc = make_world(layout="open", n_agents=n, num_envs=episodes, seed=7, reward=weights)
        sc.place(pos=pos, heading=torch.zeros(episodes, n), goal=goal)
        total = torch.zeros(episodes, n)
        noise = torch.Generator().manual_seed(3)
        for _ in range(150):
            actions = _greedy(sc) + (torch.rand(episodes, n, 2, generator=noise) - 0.5) * 0.05
            actions = actions.clamp(torch.tensor([-0.22, -2.84]), torch.tensor([0.22, 2.84]))
            if pin:  # teammate j stays where it was put, off its goal
                actions[:, pinned] = 0.0
            env.step([actions[:, i].clone() for i in range(n)])
            total += sc.reward_terms["coordination"]
        return total

    free, held = returns(False), returns(True)
    others = [i for i in range(n) if i != pinned]
    assert (held[:, others] <= free[:, others] + 1e-6).all()
    assert (held[:, others] < free[:, others]).any()  # the term does see the failure


def _greedy(sc) -> torch.Tensor:
    """Turn towards the goal, then drive: [B, N, 2] (v m/s, w rad/s)."""
    v = sc.view
    bearing = torch.atan2(v.goal[..., 1] - v.pos[..., 1], v.goal[..., 0] - v.pos[..., 0]) - v.heading
    bearing = torch.atan2(bearing.sin(), bearing.cos())
    w = (2.0 * bearing).clamp(-2.84, 2.84)
    speed = torch.where(bearing.abs() < 0.5, (v.dist * 0.5).clamp(max=0.22), torch.zeros_like(v.dist))
    return torch.stack((speed, w), -1)


@pytest.mark.parametrize(
    "options, message",
    [
        ({"gamma": 0.0}, "gamma must be in (0.0, 1.0], got 0.0"),
        ({"gamma": 1.5}, "gamma must be in (0.0, 1.0], got 1.5"),
        ({"deadlock_s": -1.0}, "deadlock_s must be a positive finite number, got -1.0"),
        ({"deadlock_s": float("nan")}, "deadlock_s must be a positive finite number, got nan"),
        ({"goal_radius": float("nan")}, "goal_radius must be a positive finite number, got nan"),
        ({"max_steps": 0}, "max_steps must be a positive integer <= 10000000 or None, got 0"),
        ({"team_reward": "yes"}, "team_reward must be True or False, got 'yes'"),
        ({"lidar_noise_std": "abc"}, "lidar_noise_std must be a finite number >= 0.0, got 'abc'"),
        ({"n_rays": 2.5}, "n_rays must be a positive integer <= 360, got 2.5"),
        ({"door_open_fraction": "half"}, "door_open_fraction must be in [0.0, 1.0] or None, got 'half'"),
        ({"max_steps": True}, "max_steps must be a positive integer <= 10000000 or None, got True"),
    ],
)
def test_bad_signal_options_are_named(options, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        mingle.make_env(layout="open", n_agents=1, num_envs=1, **options)


def test_team_reward_gives_every_robot_the_mean_of_the_robots_own_rewards():
    own_env, own = make_world(layout="corridor", n_agents=3, num_envs=4, seed=5)
    team_env, team = make_world(layout="corridor", n_agents=3, num_envs=4, seed=5, team_reward=True)
    gen = torch.Generator().manual_seed(0)
    for _ in range(15):
        u = [(torch.rand(4, 2, generator=gen) - 0.5) * torch.tensor([0.44, 4.0]) for _ in range(3)]
        own_out = own_env.step([x.clone() for x in u])
        team_out = team_env.step([x.clone() for x in u])
        own_r, team_r = torch.stack(own_out[1], -1), torch.stack(team_out[1], -1)
        assert torch.allclose(team_r, own_r.mean(-1, keepdim=True).expand_as(own_r), atol=1e-6)
        assert torch.allclose(sum(team.reward_terms.values()), own_r, atol=1e-6)  # the terms stay per robot
    assert own_r.std(-1).max() > 0  # the robots' own rewards differed, so the mean changed something


def test_a_batch_shorter_than_the_horizon_ends_mid_episode_and_the_next_one_goes_on():
    # 30 steps a batch of a 300-step world: no done at the cut, and the next batch continues
    # the same episodes (so GAE bootstraps there, the case above)
    from torchrl.collectors import Collector

    cfg = mingle.config(["env.num_envs=2", "train.frames_per_batch=60", "train.minibatch_size=60"])
    env = mingle.training.make_training_env(cfg)
    collector = Collector(env, None, frames_per_batch=60, total_frames=120)
    first, second = list(collector)
    collector.shutdown()
    assert first.shape == (2, 30) and not first["next", "done"].any()
    assert torch.equal(second["agents", "observation"][:, 0], first["next", "agents", "observation"][:, -1])
