"""Headless rendering: frames, doors, GIF rollouts and argument checks."""

import numpy as np
import pytest
import torch
from PIL import Image

from mingle import make_env, scenario_of
from mingle.render import Renderer, render_frame, render_rollout

NUM_ENVS, N_AGENTS = 2, 2


@pytest.fixture
def env():
    return make_env(layout="doors", n_agents=N_AGENTS, num_envs=NUM_ENVS, seed=0)


def _forward(env, steps: int) -> None:
    """Drive every robot straight ahead at 0.22 m/s for ``steps`` steps."""
    td = env.reset()
    for _ in range(steps):
        td["agents", "action"] = torch.tensor([0.22, 0.0]).expand(NUM_ENVS, N_AGENTS, 2).clone()
        env.step(td)


def test_frame_is_an_rgb_image_with_content(env):
    env.reset()
    img = render_frame(env)
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert img.shape[0] > 100 and img.shape[1] > 100
    colours = np.unique(img.reshape(-1, 3), axis=0)
    assert len(colours) > 10  # background, walls, doors, robots, goals, beams


def test_frame_changes_when_robots_move(env):
    env.reset()
    renderer = Renderer(scenario_of(env), show_lidar=False)
    before = renderer.frame()
    _forward(env, 5)
    after = renderer.frame()
    renderer.close()
    assert before.shape == after.shape
    arena = slice(30, None)  # below the title, whose clock changes anyway
    assert (before[arena] != after[arena]).any(axis=-1).sum() > 50


def test_closed_and_open_doors_look_different(env):
    env.reset()
    scenario = scenario_of(env)
    renderer = Renderer(scenario, show_lidar=False)  # beams would differ too: test the doors alone
    scenario.door_open[:] = False
    closed = renderer.frame()
    scenario.door_open[:] = True
    opened = renderer.frame()
    assert (closed != opened).any()


def test_lidar_can_be_hidden(env):
    env.reset()
    assert (render_frame(env, show_lidar=True) != render_frame(env, show_lidar=False)).any()


def test_render_rollout_writes_gif_and_returns_rollout(env, tmp_path):
    steps = 5
    path = tmp_path / "sub" / "run.gif"
    td = render_rollout(env, steps=steps, path=path, env_index=1, fps=10)
    assert td.batch_size == torch.Size([NUM_ENVS, steps])
    assert ("next", "agents", "reward") in td.keys(True)
    with Image.open(path) as gif:
        assert gif.format == "GIF"
        assert gif.n_frames == steps + 1
        assert gif.info["duration"] == 100
        assert gif.size == render_frame(env).shape[1::-1]
    assert sorted(p.name for p in path.parent.iterdir()) == ["run.gif"]  # no temporary file left behind


def test_render_rollout_defaults_to_max_steps(tmp_path):
    env = make_env(layout="doors", n_agents=1, num_envs=1, seed=0, max_steps=3)
    td = render_rollout(env, path=tmp_path / "ep.gif", show_lidar=False)
    assert td.batch_size == torch.Size([1, 3])
    with Image.open(tmp_path / "ep.gif") as gif:
        assert gif.n_frames == 4


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"steps": 0}, "steps"),
        ({"steps": -3}, "steps"),
        ({"steps": 2.5}, "steps"),
        ({"steps": True}, "steps"),
        ({"fps": 0}, "fps"),
        ({"fps": -1.0}, "fps"),
        ({"fps": float("nan")}, "fps"),
        ({"env_index": NUM_ENVS}, "env_index"),
        ({"env_index": -1}, "env_index"),
    ],
)
def test_bad_arguments_name_the_parameter(env, tmp_path, kwargs, name):
    with pytest.raises(ValueError, match=name):
        render_rollout(env, path=tmp_path / "x.gif", **{"steps": 2, **kwargs})
    assert not (tmp_path / "x.gif").exists()


def test_render_frame_rejects_bad_env_index(env):
    env.reset()
    with pytest.raises(ValueError, match=r"env_index.*0\.\.1"):
        render_frame(env, env_index=5)
