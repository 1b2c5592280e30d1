"""mingle.judging.failures (benchmarks/mode_failures.py) sorts failed episodes into the kinds its docstring defines, on
scripted rollouts whose kind is known."""

import torch
from tensordict import TensorDict

from mingle.judging import failures as mf

LAYOUT = {"neighbour_offset": slice(0, 2), "neighbour_seen": slice(2, 3)}
B, T, N = 5, 40, 2


def rollout(left_out: torch.Tensor, offset: torch.Tensor, seen: torch.Tensor, idle: torch.Tensor, cut=None):
    """Episodes [B] whose robots end off their goal where ``left_out`` [B, N], with a constant
    neighbour offset [B, N, 2] (m, own frame), seen flag [B, N], idle flag [B, N] and, if given,
    the safety filter's cut [B, T, N] (m/s)."""
    obs = torch.zeros(B, T, N, 3)
    obs[..., 0:2] = offset[:, None]
    obs[..., 2] = seen[:, None].float()
    on_goal = (~left_out)[:, None, :, None].expand(B, T, N, 1)
    success = (~left_out.any(-1))[:, None, None, None].expand(B, T, N, 1)
    info = {"on_goal": on_goal, "success": success, "idle": idle[:, None, :, None].expand(B, T, N, 1)}
    if cut is not None:
        info["filter_cut"] = cut[..., None]
    return TensorDict({"next": {"agents": {"observation": obs, "info": info}}}, batch_size=[B, T])


def test_each_kind_is_recognised():
    left = torch.tensor([[False, False], [True, False], [True, True], [True, False], [True, True]])
    ahead, behind, far = [0.3, 0.0], [-0.3, 0.0], [2.0, 0.0]
    offset = torch.tensor([[far, far], [ahead, ahead], [ahead, ahead], [far, far], [ahead, behind]])
    seen = torch.tensor([[False, False], [True, True], [True, True], [False, False], [True, True]])
    idle = torch.tensor([[False, False], [False, False], [False, False], [True, False], [False, False]])
    out = mf.classify(rollout(left, offset, seen, idle), LAYOUT, dt=0.1)
    kinds = [mf.KINDS[k] if k >= 0 else "success" for k in out["kind"].tolist()]
    assert kinds == ["success", "held_by_parked", "face_to_face", "lone_idler", "pair_standoff"]
    assert out["failed"].tolist() == [False, True, True, True, True]


def test_a_neighbour_beyond_near_m_is_no_standoff():
    left = torch.tensor([[True, False]] * B)
    offset = torch.tensor([[[mf.NEAR_M + 0.05, 0.0], [0.0, 0.0]]] * B)
    out = mf.classify(
        rollout(left, offset, torch.ones(B, N, dtype=torch.bool), torch.zeros(B, N, dtype=torch.bool)), LAYOUT, 0.1
    )
    assert set(out["kind"].tolist()) == {mf.KINDS.index("other")}


def test_pushing_is_a_left_out_robot_cut_by_the_filter_over_the_window():
    left = torch.tensor([[True, False]] * B)
    offset = torch.tensor([[[0.3, 0.0], [0.0, 0.0]]] * B)
    seen, idle = torch.ones(B, N, dtype=torch.bool), torch.zeros(B, N, dtype=torch.bool)
    w = round(mf.WINDOW_S / 0.1)
    cut = torch.zeros(B, T, N)
    cut[0, -w:, 0] = 0.1  # the held robot pushes through the whole window
    cut[1, -w:, 0] = 0.04  # too gently to count
    cut[2, : T - w, 0] = 0.2  # before the window only
    cut[3, -w:, 1] = 0.2  # the robot on its goal: not left out
    cut[4, -w // 2 :, 0] = 0.12  # half the window at 0.12: a mean of 0.06
    out = mf.classify(rollout(left, offset, seen, idle, cut), LAYOUT, dt=0.1)
    assert out["pushing"].tolist() == [True, False, False, False, True]
    assert mf.tally(out)["pushing"]["held_by_parked"] == 2
    assert not mf.classify(rollout(left, offset, seen, idle), LAYOUT, dt=0.1)["pushing"].any()  # no info: none


def test_two_runs_tallies_add_up_count_by_count():
    left = torch.tensor([[True, True], [True, False], [False, False], [False, False], [False, False]])
    ahead = torch.tensor([0.3, 0.0]).expand(B, N, 2)
    one = mf.tally(
        mf.classify(
            rollout(left, ahead, torch.ones(B, N, dtype=torch.bool), torch.zeros(B, N, dtype=torch.bool)), LAYOUT, 0.1
        )
    )
    other = {**one, "failed": 0, "kinds": dict.fromkeys(mf.KINDS, 0), "pushing": dict.fromkeys(mf.KINDS, 0)}
    both = mf.combine([one, other, one])
    assert both["episodes"] == 3 * B and both["failed"] == 2 * one["failed"] == 4
    assert both["kinds"] == {k: 2 * n for k, n in one["kinds"].items()}
    assert both["kinds"]["face_to_face"] == 2 and both["kinds"]["held_by_parked"] == 2
