"""One owner for each concept: the kinds of world behind one adapter (mingle/adapter.py), and a
world option, a reward term and a metric each declared once and then taken everywhere."""

from __future__ import annotations

import ast
from dataclasses import field, fields, make_dataclass
from pathlib import Path

import pytest
import torch

import mingle
from mingle.curriculum import Stage
from mingle.env import horizon_of, scenario_of
from mingle.training import schema
from mingle.training.config import check_config
from mingle.world import config as world_config
from mingle.world import metrics, rewards

ROOT = Path(__file__).resolve().parents[1]
ADAPTER = ROOT / "mingle" / "adapter.py"
SOURCES = sorted([*(ROOT / "mingle").rglob("*.py"), *(ROOT / "benchmarks").glob("*.py")])
KINDS = {"mingle", "vmas"}
WORLD_WORDS = ("env", "scenario", "world")  # what names a world, a TorchRL env or a VMAS one in the kit's code


def _trees():
    for path in SOURCES:
        if path != ADAPTER:
            yield path.relative_to(ROOT), ast.parse(path.read_text())


def _kind_branch(node: ast.Compare) -> bool:
    """A comparison with a world kind's name or with an ``env``'s ``kind``."""
    for side in (node.left, *node.comparators):
        if isinstance(side, ast.Constant) and side.value in KINDS:
            return True
        if isinstance(side, ast.Attribute) and side.attr == "kind" and "env" in ast.unparse(side.value):
            return True
    return False


def _private(node: ast.AST) -> str | None:
    """A reach-in past a world's public face, what it reaches, else None: ``x._name`` or
    ``getattr(x, "_name")`` on a world (``x`` names an env, a scenario or a world), ``_env``
    on anything, or a private name imported from another module of the kit (``from mingle...``)."""
    if isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__"):
        base = ast.unparse(node.value)
        if node.attr == "_env" or (base not in ("self", "cls") and any(w in base for w in WORLD_WORDS)):
            return ast.unparse(node)
    if isinstance(node, ast.Call) and getattr(node.func, "id", None) in ("getattr", "hasattr") and len(node.args) > 1:
        name, base = node.args[1], ast.unparse(node.args[0])
        if isinstance(name, ast.Constant) and isinstance(name.value, str) and name.value.startswith("_"):
            if name.value == "_env" or (base != "self" and any(w in base for w in WORLD_WORDS)):
                return ast.unparse(node)
    if isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").startswith("mingle"):
        hidden = [a.name for a in node.names if a.name.startswith("_")]
        return f"from {node.module} import {', '.join(hidden)}" if hidden else None
    return None


def test_no_world_kind_branch_outside_the_adapter():
    found = [
        f"{path}:{node.lineno}: {ast.unparse(node)}"
        for path, tree in _trees()
        for node in ast.walk(tree)
        if isinstance(node, ast.Compare) and _kind_branch(node)
    ]
    assert not found, "\n".join(found)


def test_the_branch_finder_finds_a_branch():
    (node,) = [n for n in ast.walk(ast.parse('x = cfg.env.kind == "mingle"')) if isinstance(n, ast.Compare)]
    assert _kind_branch(node)
    (node,) = [n for n in ast.walk(ast.parse("x = world.has_state == True")) if isinstance(n, ast.Compare)]
    assert not _kind_branch(node)


def test_no_private_reach_in_outside_the_adapter():
    found = [
        f"{path}:{getattr(node, 'lineno', '?')}: {hit}"
        for path, tree in _trees()
        for node in ast.walk(tree)
        if (hit := _private(node)) is not None
    ]
    assert not found, "\n".join(found)


@pytest.mark.parametrize(
    "source",
    [
        "env.base_env._env.world.dt",
        'getattr(inner, "_env")',
        "scenario._slots",
        "from mingle.training.ppo import _update",
    ],
)
def test_the_reach_in_finder_finds_one(source):
    assert any(_private(node) for node in ast.walk(ast.parse(source)))


def test_the_reach_in_finder_leaves_own_attributes_alone():
    assert not any(_private(n) for n in ast.walk(ast.parse('self._frames; getattr(self, "_obs", None); fn.__doc__')))


def test_the_adapter_answers_for_both_kinds():
    from mingle.adapter import kind_of, world_kind

    env = mingle.make_env(layout="corridor", n_agents=2, num_envs=2, seed=0)
    kind = kind_of(env)
    assert kind is world_kind({"kind": "mingle"}) and kind.time_step(env) == pytest.approx(0.1)
    assert kind.horizon(env) == horizon_of(env) and kind.metric_options(env)["stuck_s"] == 3.0
    sets = kind.entity_sets(env)
    assert sets["door_centres"].shape == (0, 2) and [p.name for p in sets["parts"]][0] == "robots"
    cfg = mingle.config(["+experiment=tutorial", "env.num_envs=2"])
    vmas = mingle.training.make_training_env(cfg)
    assert kind_of(vmas).name == "vmas" and kind_of(vmas).time_step(vmas) == pytest.approx(0.1)
    with pytest.raises(ValueError, match="it needs env.kind=mingle"):
        kind_of(vmas).entity_sets(vmas)
    with pytest.raises(ValueError, match="env.kind must be one of 'mingle', 'vmas', got 'gym'"):
        world_kind({"kind": "gym"})


def test_the_learners_discount_is_in_the_configuration():
    cfg = mingle.config(["train.gamma=0.95"])
    assert cfg.env.gamma == 0.95 and mingle.training.env_kwargs(cfg)["gamma"] == 0.95
    own = mingle.config(["train.gamma=0.95", "env.gamma=0.9"])  # the world's own, shown as such
    assert mingle.training.env_kwargs(own)["gamma"] == 0.9


def test_a_configuration_is_checked_once(monkeypatch):
    cfg = mingle.config(["env.layout=corridor", "env.n_agents=2"])
    calls = []
    monkeypatch.setattr(world_config.WorldConfig, "from_kwargs", classmethod(lambda c, k: calls.append(k)))
    assert check_config(cfg) is check_config(cfg) and not calls  # config() has checked it
    cfg.env.n_agents = 1
    check_config(cfg)
    assert len(calls) == 1  # changed: checked again


# ------------------------------------------------------------------ declared once, taken everywhere
@pytest.fixture
def calm_option(monkeypatch):
    """A world option ``calm`` (m/s) declared once, as a field with its rule, that stages may change."""
    rule = world_config.number(0, 1, words="a speed in [0.0, 1.0] m/s")
    spec = field(default=0.0, metadata={"rule": rule, "listed": True, "stage": True})
    doc = "Attributes:\n    calm: the top speed (m/s) of a calm robot."  # its meaning, for options_table
    base, namespace = (world_config.WorldConfig,), {"__doc__": doc}
    extended = make_dataclass("WorldConfig", [("calm", float, spec)], bases=base, frozen=True, namespace=namespace)
    monkeypatch.setattr(world_config, "WorldConfig", extended)
    return "calm"


def test_a_world_option_declared_once_is_taken_everywhere(calm_option):
    env = mingle.make_env(layout="open", n_agents=1, num_envs=1, calm=0.5)
    assert scenario_of(env).cfg.calm == 0.5
    with pytest.raises(ValueError, match=r"calm must be a speed in \[0.0, 1.0\] m/s, got 2.0"):
        mingle.make_env(layout="open", n_agents=1, num_envs=1, calm=2.0)
    assert check_config(mingle.config(["+env.calm=0.25"]))
    with pytest.raises(ValueError, match="env.calm must be a speed"):
        mingle.config(["+env.calm=-1.0"])
    derived = {f.name: f for f in fields(schema._mingle_env_config())}  # the schema, derived anew
    assert derived["calm"].metadata["rule"].allowed == "a speed in [0.0, 1.0] m/s"
    assert Stage("slow", {"calm": 0.1}).env["calm"] == 0.1
    cfg = mingle.config(["env.num_envs=2"])
    cfg.curriculum = {"name": "c", "stages": [{"name": "slow", "calm": 0.1}, {"name": "fast", "calm": 3.0}]}
    with pytest.raises(ValueError, match="curriculum stage 'fast': env.calm must be a speed"):
        check_config(cfg)
    row = "| `calm` | `0.0` | a speed in [0.0, 1.0] m/s | the top speed (m/s) of a calm robot. |"
    assert row in world_config.options_table()


def test_without_its_declaration_the_option_is_refused():
    with pytest.raises(ValueError, match="unknown world option"):
        mingle.make_env(layout="open", n_agents=1, num_envs=1, calm=0.5)
    with pytest.raises(ValueError, match="unknown option"):
        Stage("slow", {"calm": 0.1})


@pytest.fixture
def hurry_term():
    """A reward term ``hurry`` declared once, beside its function, as a built-in term is."""

    @rewards.term(0.5, "``-w * d`` (m) while the robot stands still")
    def hurry(v):
        return -v.dist * (v.speed.abs() < 0.01)

    yield "hurry"
    rewards.forget("hurry")


def test_a_reward_term_declared_once_is_taken_everywhere(hurry_term):
    env = mingle.make_env(layout="open", n_agents=1, num_envs=2, seed=0, reward={"hurry": 2.0})
    still = env.full_action_spec_unbatched[("agents", "action")].zero()

    def stand(td):
        return td.set(("agents", "action"), still.expand(*td.batch_size, *still.shape))

    td = env.rollout(3, policy=stand)  # standing still, away from the goal: charged twice its distance
    logged = td["next", "agents", "info", "reward_hurry"].squeeze(-1)
    distance = td["next", "agents", "info", "reward_distance"].squeeze(-1) / 0.1  # -d (m), the default weight
    assert logged.shape == (2, 3, 1) and torch.allclose(logged, 2.0 * distance) and (logged < 0).all()
    assert mingle.DEFAULT_REWARD_WEIGHTS["hurry"] == 0.5
    assert mingle.config(["+env.reward.hurry=2.0"]).env.reward.hurry == 2.0
    assert "``hurry``" in rewards.terms_table() and "while the robot stands still" in rewards.terms_table()


def test_without_its_declaration_the_term_is_refused():
    with pytest.raises(ValueError, match="unknown reward term"):
        mingle.config(["+env.reward.hurry=2.0"])
    assert "hurry" not in rewards.terms_table()


def test_a_metric_declared_once_is_taken_everywhere(monkeypatch):
    near = metrics.StepMetric(lambda v, r: v.dist < 0.5, summary="mean")
    monkeypatch.setitem(metrics.STEP_METRICS, "near_goal", near)
    env = mingle.make_env(layout="open", n_agents=1, num_envs=2, seed=0)
    td = env.rollout(5)
    near_now = td["next", "agents", "info", "near_goal"].squeeze(-1)
    dist = -td["next", "agents", "info", "reward_distance"].squeeze(-1) / 0.1  # m, the default weight
    assert near_now.shape == (2, 5, 1) and torch.equal(near_now, (dist < 0.5).float())
    out = mingle.evaluate(mingle.go_to_goal(env), env, n_episodes=2)
    each = mingle.evaluate_episodes(mingle.go_to_goal(env), env, n_episodes=2)
    assert 0.0 < out["near_goal"] < 1.0 and out["near_goal"] == pytest.approx(each["near_goal"].mean().item())


def test_the_built_in_metrics_are_the_declared_ones():
    env = mingle.make_env(layout="open", n_agents=1, num_envs=1, seed=0)
    info = env.rollout(2)["next", "agents", "info"]
    assert {k for k in info.keys() if not k.startswith("reward_")} == set(metrics.METRIC_KEYS)
    assert {k[7:] for k in info.keys() if k.startswith("reward_")} == set(rewards.TERMS)


def test_the_env_part_is_the_world_options_and_the_run_keys():
    from mingle.adapter import RUN_KEYS, world_options

    keys = [f.name for f in fields(schema.MingleEnvConfig)]
    assert set(keys) - set(world_options()) == set(RUN_KEYS)
    assert [k for k in keys if k not in RUN_KEYS] == world_config.listed_options()
    mingle_yaml = mingle.config().env
    assert set(mingle_yaml) == set(keys)  # configs/env/mingle.yaml sets exactly the schema's keys
