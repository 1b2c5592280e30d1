"""The capstone skeleton (templates/capstone): its layout, term and config work as shipped."""

import importlib.util
import json
from pathlib import Path

import pytest
import torch
import yaml

import mingle
from mingle.training import make_training_env

TEMPLATE = Path(__file__).resolve().parents[1] / "templates" / "capstone"
N_AGENTS, NUM_ENVS, STEPS = 3, 4, 6


@pytest.fixture
def train_script(monkeypatch):
    """templates/capstone/train.py as a module, with the template folder on sys.path."""
    monkeypatch.syspath_prepend(str(TEMPLATE))
    spec = importlib.util.spec_from_file_location("capstone_train", TEMPLATE / "train.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def layout_spec() -> dict:
    return yaml.safe_load((TEMPLATE / "my_layout.yaml").read_text())


def test_the_skeleton_has_every_file():
    for name in ("README.md", "config.yaml", "my_layout.yaml", "my_terms.py", "report.md", "train.py"):
        assert (TEMPLATE / name).is_file(), name
    report = (TEMPLATE / "report.md").read_text()
    for heading in ("Question", "What you built", "Set-up", "Results", "Discussion", "Reproducing"):
        assert heading in report


def test_the_template_layout_loads_with_its_barrier():
    layout = mingle.load_layout(layout_spec())
    assert layout.name == "my_gate" and layout.size == (3.5, 2.0)
    assert len(layout.barriers) == 1 and len(layout.routes) == 1
    assert len(layout.walls) == 2 + 4  # the two wall pieces and the boundary


def test_an_env_with_the_template_layout_and_term_steps(monkeypatch):
    monkeypatch.syspath_prepend(str(TEMPLATE))
    env = mingle.make_env(
        layout=layout_spec(),
        n_agents=N_AGENTS,
        num_envs=NUM_ENVS,
        seed=0,
        reward_terms={"smooth": "my_terms:smooth_turning"},
        reward={"smooth": 0.5},
    )
    td = env.rollout(STEPS)  # random actions: the robots turn, so the term bites
    obs_dim = env.observation_spec["agents", "observation"].shape[-1]
    assert td["agents", "observation"].shape == (NUM_ENVS, STEPS, N_AGENTS, obs_dim)
    assert td["next", "agents", "reward"].shape == (NUM_ENVS, STEPS, N_AGENTS, 1)
    info = td["next", "agents", "info"]
    assert "reward_smooth" in info.keys()
    smooth = info["reward_smooth"]
    assert smooth.shape == (NUM_ENVS, STEPS, N_AGENTS, 1)
    assert (smooth <= 0).all() and (smooth >= -0.5).all() and (smooth < 0).any()
    # the weighted term is 0.5 * -(w / w_max)^2 of the turn rate the robots observe
    turn = td["next", "agents", "observation"][..., mingle.scenario_of(env).observation_layout()["turn_rate"]]
    import my_terms

    assert torch.allclose(smooth, -0.5 * (turn / my_terms.MAX_TURN_RATE) ** 2, atol=1e-5)


def test_the_template_config_composes_and_builds_its_world(train_script):
    layout = train_script.register()
    cfg = mingle.config(train_script.overrides())
    assert cfg.env.layout == layout.name and cfg.arm == "shaped"
    assert dict(cfg.env.reward_terms) == {"smooth": "my_terms:smooth_turning"}
    assert cfg.train.frames_per_batch == cfg.env.num_envs * layout.max_steps  # whole episodes per batch
    env = make_training_env(cfg, num_envs=2)
    td = env.rollout(2)
    assert "reward_smooth" in td["next", "agents", "info"].keys()
    baseline = mingle.config([*train_script.overrides(), "arm=baseline", "env.reward.smooth=0"])
    assert baseline.arm == "baseline" and baseline.env.reward.smooth == 0


def test_train_script_runs_end_to_end(train_script, tmp_path, capsys):
    tiny = [
        "env.num_envs=4",
        "env.max_steps=10",
        "train.frames=40",
        "train.frames_per_batch=40",
        "train.minibatch_size=20",
        "train.epochs=1",
        "algo.num_cells=8",
        f"log.dir={tmp_path}",
        "log.name=tiny",
        "log.progress=false",
        "log.tensorboard=false",
        "log.gif=false",
    ]
    report = train_script.main(tiny, episodes=2)
    run = tmp_path / "tiny"
    assert json.loads((run / "evaluation.json").read_text())["mode"]["episodes"] == 2.0
    assert (run / "evaluation.gif").is_file() and (run / "checkpoints" / "final.pt").is_file()
    assert set(report) >= {"mode", "sampled"} and "success" in capsys.readouterr().out
