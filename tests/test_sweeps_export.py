"""Sweeps (Hydra multirun, aggregation) and exporting an actor."""

import math

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf
from torchrl.envs.utils import ExplorationType, set_exploration_type

import mingle
from mingle.__main__ import main

SMALL = [
    "env.layout=open",
    "env.n_agents=2",
    "env.num_envs=4",
    "env.max_steps=20",
    "train.frames_per_batch=80",
    "train.minibatch_size=40",
    "train.frames=160",
    "train.epochs=1",
    "algo.num_cells=8",
    "log.gif=false",
    "log.progress=false",
    "log.tensorboard=false",
]


def fake_run(folder, algo, seed, success):
    folder.mkdir(parents=True)
    (folder / "config.yaml").write_text(OmegaConf.to_yaml({"algo": {"name": algo}, "seed": seed}))
    rows = ["frames,seconds,success_rate"] + [f"{100 * (i + 1)},{i},{s}" for i, s in enumerate(success)]
    (folder / "progress.csv").write_text("\n".join(rows) + "\n")


def test_aggregate_groups_and_resamples_by_hand(tmp_path):
    fake_run(tmp_path / "a", "mappo", 0, [0.0, 0.4, 0.8])
    fake_run(tmp_path / "b", "mappo", 1, [0.2, 0.6, 1.0])
    fake_run(tmp_path / "c", "ippo", 0, [0.0, 0.0, 0.3])
    curves = {
        c.label: c for c in mingle.judging.aggregate(mingle.judging.find_runs(tmp_path), by="algo.name", points=5)
    }
    assert sorted(curves) == ["ippo", "mappo"]
    m = curves["mappo"]
    assert np.allclose(m.x, [100, 150, 200, 250, 300])
    assert np.allclose(m.mean, [0.1, 0.3, 0.5, 0.7, 0.9])  # the two runs' midpoints, interpolated
    assert np.allclose(m.std, 0.1) and np.allclose(m.high - m.low, 0.2)
    by_seed = {c.label: len(c.names) for c in mingle.judging.aggregate(mingle.judging.find_runs(tmp_path), by="seed")}
    assert by_seed == {"0": 2, "1": 1}
    run = mingle.judging.read_run(tmp_path / "a")
    assert mingle.judging.frames_to_reach(run, "success_rate", 0.4) == (200.0, 1.0)
    assert all(math.isnan(x) for x in mingle.judging.frames_to_reach(run, "success_rate", 0.9))


def test_aggregate_errors_name_the_problem(tmp_path):
    with pytest.raises(ValueError, match="no run folders"):
        mingle.judging.find_runs(tmp_path)
    with pytest.raises(ValueError, match="not a run folder"):
        mingle.judging.read_run(tmp_path)
    fake_run(tmp_path / "a", "mappo", 0, [0.1, 0.2])
    with pytest.raises(ValueError, match="no metric 'reward'"):
        mingle.judging.aggregate(mingle.judging.find_runs(tmp_path), metric="reward")
    with pytest.raises(ValueError, match="points must be"):
        mingle.judging.aggregate(mingle.judging.find_runs(tmp_path), points=1)


def test_multirun_writes_one_run_folder_per_job_and_aggregates(tmp_path, capsys):
    sweep = tmp_path / "sweep"
    main(["train", "--multirun", "seed=0,1", "algo=mappo,ippo", *SMALL, f"hydra.sweep.dir={sweep}"])
    runs = mingle.judging.find_runs(sweep)
    assert len(runs) == 4
    combos = sorted((r.config.algo.name, r.config.seed) for r in runs)
    assert combos == [("ippo", 0), ("ippo", 1), ("mappo", 0), ("mappo", 1)]
    assert all((r.path / "checkpoints" / "final.pt").is_file() for r in runs)
    out = tmp_path / "agg.png"
    main(["aggregate", str(sweep), "--by", "algo.name", "--metric", "mean_episode_reward", "--out", str(out)])
    printed = capsys.readouterr().out
    assert "4 runs in 2 groups" in printed and out.is_file()


def trained_policy(tmp_path, share):
    cfg = mingle.config([*SMALL, f"algo.share_actor={share}", f"log.dir={tmp_path}", f"log.name=s{share}"])
    result = mingle.train(cfg)
    env = mingle.make_env(num_envs=6, seed=4, **mingle.load_checkpoint(result.checkpoint)["env_kwargs"])
    return mingle.load_policy(result.checkpoint, env=env), env


@pytest.mark.parametrize("share", [True, False])
def test_exported_actor_gives_the_original_actions(tmp_path, share):
    policy, env = trained_policy(tmp_path, share)
    paths = mingle.export_policy(policy, tmp_path / "actor.pt", onnx=False)
    assert paths == {"torchscript": tmp_path / "actor.pt", "onnx": None}
    scripted = torch.jit.load(str(paths["torchscript"]))
    td = env.rollout(5, break_when_any_done=False)  # observations from several states
    obs = td["agents", "observation"]
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        expected = policy(td.exclude(("agents", "action")))["agents", "action"]
    got = scripted(obs)
    assert got.shape == expected.shape == (6, 5, 2, 2)
    assert torch.allclose(got, expected, atol=1e-5)
    low = torch.tensor([-0.22, -2.84])
    assert (got.abs() <= low.abs() + 1e-6).all()  # inside the burger's (v, w) bounds


def test_onnx_export_matches_when_the_exporter_is_installed(tmp_path):
    pytest.importorskip("onnxscript")
    ort = pytest.importorskip("onnxruntime")
    policy, env = trained_policy(tmp_path, True)
    paths = mingle.export_policy(policy, tmp_path / "actor.pt")
    obs = env.reset()["agents", "observation"]
    session = ort.InferenceSession(str(paths["onnx"]))
    got = session.run(None, {"observation": obs.numpy()})[0]
    assert np.allclose(got, torch.jit.load(str(paths["torchscript"]))(obs).numpy(), atol=1e-5)


def test_export_rejects_what_it_cannot_export(tmp_path):
    with pytest.raises(ValueError, match="make_actor"):
        mingle.export_policy(torch.nn.Linear(2, 2), tmp_path / "x.pt")
    policy, _ = trained_policy(tmp_path, False)
    with pytest.raises(ValueError, match="n_agents must be 2"):
        mingle.export_policy(policy, tmp_path / "y.pt", n_agents=3)
