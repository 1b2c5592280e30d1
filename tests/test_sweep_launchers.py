"""A sweep through a real Hydra launcher plugin: submitit's local executor, one process per job."""

from __future__ import annotations

import os

import pytest
from omegaconf import OmegaConf

import mingle
from mingle.__main__ import main

pytest.importorskip("hydra_plugins.hydra_submitit_launcher", reason="needs hydra-submitit-launcher")

TINY = [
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


def test_submitit_local_runs_each_job_in_its_own_process(tmp_path):
    sweep = tmp_path / "sweep"
    launcher = ["hydra/launcher=submitit_local", "hydra.launcher.timeout_min=10", "hydra.launcher.cpus_per_task=1"]
    main(["train", "--multirun", "seed=0,1", *launcher, *TINY, f"hydra.sweep.dir={sweep}"])
    runs = mingle.judging.find_runs(sweep)
    assert sorted(r.path.name for r in runs) == ["job0", "job1"]
    assert sorted(r.config.seed for r in runs) == [0, 1]
    for run in runs:
        assert (run.path / "checkpoints" / "final.pt").is_file()
        assert run.history[-1]["frames"] == 160
        hydra = OmegaConf.load(run.path / ".hydra" / "hydra.yaml").hydra
        assert hydra.launcher._target_.endswith("submitit_launcher.LocalLauncher")
    # submitit's own records: one folder per job, named by the process that ran it (not this one)
    jobs = sorted(p for p in (sweep / ".submitit").iterdir() if p.name.isdigit())
    assert len(jobs) == 2 and str(os.getpid()) not in {p.name for p in jobs}
    assert all(any(p.glob("*_result.pkl")) for p in jobs)
