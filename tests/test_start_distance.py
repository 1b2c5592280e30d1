"""``start_distance``: robots start at a chosen distance from their own goals (the stages of a
reverse curriculum), clear of walls and of each other; refused where it cannot hold."""

import pytest
import torch

import mingle
from mingle.curriculum import STAGE_OPTIONS
from mingle.world.geometry import point_segment_distance


def scenario(**kw):
    return mingle.scenario_of(mingle.make_env(layout="corridor", n_agents=3, num_envs=64, seed=0, **kw))


@pytest.mark.parametrize("band", [(0.3, 0.6), (1.0, 1.5)])
def test_every_start_lies_in_the_band_clear_of_walls_and_robots(band):
    sc = scenario(start_distance=band)
    pos = sc.view.pos  # [B, N, 2]
    d = (pos - sc.goals).norm(dim=-1)
    assert d.min() >= band[0] - 1e-5 and d.max() <= band[1] + 1e-5
    gaps = torch.cdist(pos, pos) + torch.eye(3) * 10
    assert gaps.min() >= 2 * sc.spec.radius  # no two robots overlap
    walls = torch.tensor(sc.layout.walls, dtype=torch.float32)
    clearance = point_segment_distance(pos.reshape(-1, 2), walls[:, 0], walls[:, 1]).amin(-1)
    assert clearance.min() >= sc.spec.radius
    assert not sc.view.contact_agent.any() and not sc.view.contact_wall.any()


def test_without_the_option_the_layouts_start_regions_and_their_draws_are_kept():
    a, b = scenario(), scenario(start_distance=None)
    assert torch.equal(a.view.pos, b.view.pos) and torch.equal(a.goals, b.goals)
    near = scenario(start_distance=(0.3, 0.6))
    assert torch.equal(near.goals, a.goals)  # the goals' draws come first and are unchanged
    assert (a.view.pos - a.goals).norm(dim=-1).mean() > 1.0  # the corridor's usual starts are far


def test_a_band_no_place_reaches_takes_the_nearest():
    sc = scenario(start_distance=(50.0, 60.0))  # farther than the arena allows
    d = (sc.view.pos - sc.goals).norm(dim=-1)
    assert d.min() > 1.0  # as far as the arena goes, not on the goal


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"start_distance": (0.6, 0.3)}, "start_distance must be a pair"),
        ({"start_distance": (0.0, 0.3)}, "start_distance must be a pair"),
        ({"start_distance": (0.3, float("nan"))}, "start_distance must be a pair"),
        (
            {"start_distance": (0.3, 0.6), "layout": "doors_clutter"},
            "start_distance must be None in a world with obstacles",
        ),
    ],
)
def test_bad_bands_and_worlds_with_obstacles_are_refused(options, match):
    with pytest.raises(ValueError, match=match):
        mingle.make_env(**{"layout": "corridor", "n_agents": 2, "num_envs": 2, **options})


def test_a_curriculum_stage_may_set_it():
    assert "start_distance" in STAGE_OPTIONS
    cfg = mingle.config(["+env.start_distance=[0.3,0.6]", "env.layout=corridor", "env.n_agents=2"])
    assert tuple(mingle.training.env_kwargs(cfg)["start_distance"]) == (0.3, 0.6)
