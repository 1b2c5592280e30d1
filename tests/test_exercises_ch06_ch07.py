"""Chapters 6 and 7: references pass, typical mistakes fail, and the references agree with the kit."""

import pytest
import torch

import mingle.exercises as ex
from mingle.curriculum import rolling_success_rule
from mingle.world.metrics import stall_clock

from helpers import drive, make_world


def test_references_pass():
    for name in ("stall_clock", "deadlock", "net_deadlock", "steady_promotion", "shaped_return"):
        assert ex.assess(name, ex.solution(name)).passed


def clock_ignoring_goal(previous, progress, on_goal, dt, min_progress):
    return torch.where(progress < min_progress, previous + dt, torch.zeros_like(previous))


def deadlock_strict(stalled_s, on_goal, window_s):
    return -(~on_goal & (stalled_s > window_s)).float()


def deadlock_bool(stalled_s, on_goal, window_s):
    return ~on_goal & (stalled_s >= window_s)


def net_as_path_length(dist_window, on_goal, min_net):  # counts every metre driven, rocking included
    moved = (dist_window[..., 1:] - dist_window[..., :-1]).abs().sum(-1)
    return -(~on_goal & (moved < min_net)).float()


def net_of_the_last_step(dist_window, on_goal, min_net):  # a per-step test, as the stall clock makes
    return -(~on_goal & (dist_window[..., -2] - dist_window[..., -1] < min_net)).float()


def net_reversed(dist_window, on_goal, min_net):
    return -(~on_goal & (dist_window[..., -1] - dist_window[..., 0] < min_net)).float()


def net_ignoring_goal(dist_window, on_goal, min_net):
    return -(dist_window[..., 0] - dist_window[..., -1] < min_net).float()


def shaped_without_gamma_on_phi(rewards, potentials, gamma, terminal):  # Phi_{t+1} - Phi_t, the gamma = 1 form
    phi = potentials.clone()
    if terminal:
        phi[..., -1] = 0.0
    discount = gamma ** torch.arange(rewards.shape[-1], dtype=rewards.dtype)
    return ((rewards + phi[..., 1:] - phi[..., :-1]) * discount).sum(-1)


def shaped_keeping_the_last_potential(rewards, potentials, gamma, terminal):  # Phi_T kept at a terminal
    discount = gamma ** torch.arange(rewards.shape[-1], dtype=rewards.dtype)
    return ((rewards + gamma * potentials[..., 1:] - potentials[..., :-1]) * discount).sum(-1)


def shaped_undiscounted(rewards, potentials, gamma, terminal):  # the shaped rewards summed without gamma^t
    phi = potentials.clone()
    if terminal:
        phi[..., -1] = 0.0
    return (rewards + gamma * phi[..., 1:] - phi[..., :-1]).sum(-1)


@pytest.mark.parametrize(
    ("name", "wrong", "case"),
    [
        ("stall_clock", clock_ignoring_goal, "case 2"),
        ("deadlock", deadlock_strict, "case 2"),
        ("deadlock", deadlock_bool, "case 1"),
        ("net_deadlock", net_as_path_length, "case 1"),
        ("net_deadlock", net_of_the_last_step, "case 1"),
        ("net_deadlock", net_reversed, "case 1"),
        ("net_deadlock", net_ignoring_goal, "case 2"),
        ("steady_promotion", rolling_success_rule, "case 3"),  # the mean rule is fooled by one lucky run
        ("shaped_return", shaped_without_gamma_on_phi, "case 2"),
        ("shaped_return", shaped_keeping_the_last_potential, "case 3"),
        ("shaped_return", shaped_undiscounted, "case 1"),
    ],
)
def test_typical_mistakes_fail_with_the_case(name, wrong, case):
    result = ex.assess(name, wrong)
    assert result.status == "failed" and case in result.message


def test_the_exercise_clock_is_the_worlds():
    prev, progress = torch.rand(4, 3), torch.randn(4, 3) * 0.01
    on_goal = torch.rand(4, 3) > 0.7
    expected = stall_clock(prev, progress, on_goal, 0.1, 0.002)
    assert ex.solution("stall_clock") is stall_clock  # one clock: the exercise's reference is the kit's
    assert torch.equal(ex.solution("stall_clock")(prev, progress, on_goal, 0.1, 0.002), expected)


def test_the_exercise_term_plugs_into_the_world_and_matches_the_built_in():
    mine = ex.solution("deadlock")
    env, sc = make_world(
        layout="open",
        n_agents=1,
        deadlock_s=0.45,
        reward={"deadlock": 1.0},
        reward_terms={"mine": lambda v: mine(v.stalled_s, v.on_goal, v.deadlock_s)},
    )
    sc.place(pos=[[0.0, 0.0]], heading=[0.0], goal=[[1.0, 0.0]])
    for _ in range(6):
        _, _, _, infos = drive(env, 0.0, 0.0, 1)
        assert infos[0]["reward_mine"].item() == infos[0]["reward_deadlock"].item()
    assert infos[0]["reward_mine"].item() == -1.0


def _rocking(reward_terms, steps=100):
    """Chapter 6's rocking robot, 1 m from its goal: drives to 0.3 m short, then 0.2 m/s
    forward and back, reversing every 5 steps. Returns (time the rocking began, infos per step)."""
    env, sc = make_world(layout="open", n_agents=1, reward={"deadlock": 1.0}, reward_terms=reward_terms)
    sc.place(pos=[[-1.0, 0.0]], heading=[0.0], goal=[[0.0, 0.0]])
    began, infos = None, []
    for t in range(steps):
        dist = sc.view.dist[0, 0].item()
        if began is None and dist <= 0.3:
            began = t * 0.1
        speed = 0.2 if dist > 0.3 else (0.2 if (t // 5) % 2 else -0.2)
        infos.append(drive(env, speed, 0.0, 1)[3][0])
    return began, infos


def test_the_windowed_exercise_term_catches_rocking_and_matches_the_built_in():
    clock_term, net_term = ex.solution("deadlock"), ex.solution("net_deadlock")

    def whole_window(v):
        return (v.t >= v.deadlock_s - 1e-6)[:, None]

    terms = {
        "clock": lambda v: clock_term(v.stalled_s, v.on_goal, v.deadlock_s),
        "net": lambda v: net_term(v.dist_window, v.on_goal, v.min_net_progress) * whole_window(v),
    }
    began, infos = _rocking(terms)
    assert all(i["reward_clock"].item() == 0.0 for i in infos)  # a per-step clock is dodged
    assert all(i["reward_net"].item() == i["reward_deadlock"].item() for i in infos)
    first = next((k + 1) * 0.1 for k, i in enumerate(infos) if i["reward_deadlock"].item() < 0)
    assert first - began <= 3.0 + 1.0


def test_the_shaped_return_telescopes_and_keeps_the_ranking_only_with_a_terminal():
    """What the exercise teaches: the shaping adds gamma^T Phi_T - Phi_0, so with Phi_T = 0 every
    trajectory from one start moves by the same -Phi_0, and without it the end term can reorder them."""
    shaped = ex.solution("shaped_return")
    gamma, steps = 0.9, 20
    gen = torch.Generator().manual_seed(0)
    rewards = torch.rand(2, steps, generator=gen, dtype=torch.float64)
    phi = torch.rand(2, steps + 1, generator=gen, dtype=torch.float64)
    phi[:, 0] = phi[0, 0]
    plain = ((gamma ** torch.arange(steps, dtype=torch.float64)) * rewards).sum(-1)
    cut_off = shaped(rewards, phi, gamma, False)
    assert torch.allclose(cut_off - plain, gamma**steps * phi[:, -1] - phi[:, 0])
    assert torch.allclose(shaped(rewards, phi, gamma, True) - plain, -phi[:, 0])
    gap = (plain[0] - plain[1]).item()
    phi[0 if gap > 0 else 1, -1], phi[1 if gap > 0 else 0, -1] = 0.0, (abs(gap) + 0.1) / gamma**steps
    flipped = shaped(rewards, phi, gamma, False)
    assert (flipped[0] - flipped[1]).item() * gap < 0  # the end term reverses the ranking
    kept = shaped(rewards, phi, gamma, True)
    assert (kept[0] - kept[1]).item() == pytest.approx(gap)


def promotion_strictly_after_min_frames(success, frames_in_stage, curriculum):
    w = curriculum.window
    return len(success) >= w and frames_in_stage > curriculum.min_frames and min(success[-w:]) >= curriculum.threshold


def promotion_written_otherwise(success, frames_in_stage, curriculum):
    """Right: every one of the last window's rates at the threshold, the dwell served."""
    recent = list(success)[-curriculum.window :]
    served = frames_in_stage >= curriculum.min_frames
    return served and len(recent) == curriculum.window and all(s >= curriculum.threshold for s in recent)


def test_promotion_at_exactly_min_frames_is_checked():
    assert ex.assess("steady_promotion", promotion_written_otherwise).passed
    result = ex.assess("steady_promotion", promotion_strictly_after_min_frames)
    assert result.status == "failed" and "exactly min_frames" in result.message


def clock_written_otherwise(previous, progress, on_goal, dt, min_progress):
    """Right, written otherwise: a 0/1 mask of moving on, multiplied."""
    keeps_counting = (~on_goal & (progress < min_progress)).to(previous.dtype)
    return (previous + dt) * keeps_counting


def deadlock_with_where(stalled_s, on_goal, window_s):
    """Right, written otherwise: torch.where on -1.0 and 0.0."""
    return torch.where((stalled_s >= window_s) & ~on_goal, -1.0, 0.0)


def net_deadlock_by_slices(dist_window, on_goal, min_net):
    """Right, written otherwise: the first and last entries as slices, squeezed at the end."""
    net = (dist_window[..., :1] - dist_window[..., -1:]).squeeze(-1)
    return torch.where(on_goal | (net >= min_net), 0.0, -1.0)


def shaped_by_telescoping(rewards, potentials, gamma, terminal):
    """Right, written otherwise: the plain return plus gamma^T Phi_T - Phi_0, the sum telescoped."""
    steps = rewards.shape[-1]
    plain = sum(gamma**t * rewards[..., t] for t in range(steps))
    last = 0.0 if terminal else potentials[..., -1]
    return plain + gamma**steps * last - potentials[..., 0]


@pytest.mark.parametrize(
    ("name", "right"),
    [
        ("stall_clock", clock_written_otherwise),
        ("deadlock", deadlock_with_where),
        ("net_deadlock", net_deadlock_by_slices),
        ("shaped_return", shaped_by_telescoping),
        ("steady_promotion", promotion_written_otherwise),
    ],
)
def test_a_right_answer_written_otherwise_passes(name, right):
    result = ex.assess(name, right)
    assert result.passed, result.message


def test_a_boolean_deadlock_term_is_told_its_dtype():
    message = ex.assess("deadlock", deadlock_bool).message
    assert "differs:  dtype torch.bool where torch.float32 is expected" in message, message
