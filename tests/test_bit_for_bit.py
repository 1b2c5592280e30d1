"""Two runs of one seed compared tensor by tensor (mingle/judging/reproduce.py, same_run): equal
runs pass, and one flipped bit, one differing logged number or a missing tensor fails."""

from collections import OrderedDict

import torch

from mingle.judging.reproduce import same_history, same_records, same_run


def _run(tmp_path, name, actor_bias=0.5, loss=0.25, extra=None):
    folder = tmp_path / name / "checkpoints"
    folder.mkdir(parents=True)
    history = [{"iteration": 0, "loss": loss, "min_gap_m": float("nan"), "seconds": 3.0 + len(name)}]
    history[0].update(extra or {})
    actor = OrderedDict(weight=torch.arange(6.0).reshape(2, 3), bias=torch.tensor([actor_bias, -1.0]))
    torch.save({"actor": actor, "critic": OrderedDict(w=torch.ones(3)), "history": history}, folder / "final.pt")
    return folder.parent


def test_the_same_run_is_equal_and_wall_times_and_nan_do_not_count(tmp_path):
    out = same_run(_run(tmp_path, "a"), _run(tmp_path, "bb"))  # seconds differ, nan in both
    assert out == {"tensors": 3, "weights_equal": True, "history_equal": True, "added": []}


def test_one_ulp_in_one_weight_is_a_different_run(tmp_path):
    bumped = torch.nextafter(torch.tensor(0.5), torch.tensor(1.0)).item()
    out = same_run(_run(tmp_path, "a"), _run(tmp_path, "b", actor_bias=bumped))
    assert not out["weights_equal"] and out["history_equal"]


def test_a_differing_logged_number_is_a_different_history(tmp_path):
    out = same_run(_run(tmp_path, "a"), _run(tmp_path, "b", loss=0.2500001))
    assert out["weights_equal"] and not out["history_equal"]


def test_a_metric_the_later_commit_added_is_listed_not_compared(tmp_path):
    out = same_run(_run(tmp_path, "a"), _run(tmp_path, "b", extra={"overshoots": 2.0}))
    assert out["history_equal"] and out["added"] == ["overshoots"]


def test_histories_of_different_length_differ():
    row = {"iteration": 0, "loss": 1.0}
    assert same_history([row], [row]) and not same_history([row], [row, row])


def test_a_missing_tensor_is_a_different_run(tmp_path):
    b = _run(tmp_path, "b")
    ckpt = torch.load(b / "checkpoints" / "final.pt", weights_only=False)
    del ckpt["actor"]["bias"]
    torch.save(ckpt, b / "checkpoints" / "final.pt")
    assert not same_run(_run(tmp_path, "a"), b)["weights_equal"]


def test_golden_records_equal_field_by_field_and_a_missing_field_is_unequal():
    before = {"doors-4": {"actions": torch.zeros(2, 3), "success": torch.tensor([True, False])}}
    after = {"doors-4": {"actions": torch.zeros(2, 3), "success": torch.tensor([True, True])}}
    assert same_records(before, after) == {"doors-4": {"actions": True, "success": False}}
    assert same_records(before, {"doors-4": {"actions": torch.zeros(2, 3)}})["doors-4"]["success"] is False
