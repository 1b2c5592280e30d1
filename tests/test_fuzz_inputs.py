"""Bad input is refused before any work starts, by a ``ValueError`` naming the option and the value.

Every option of :class:`WorldConfig`, every checked key of the typed configuration and every
argument of ``make_env`` gets values of each kind of trouble (wrong type, NaN, inf, negative,
empty, huge) and values inside its range. What to expect is worked out here from the range
each option declares (its :class:`~mingle.world.config.Rule`: kind, bounds, choices), not by
calling the rule's own check: inside, accepted; outside, refused and named. A validation that
refused everything fails as surely as one that let NaN through.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from collections.abc import Mapping
from dataclasses import fields
from pathlib import Path

import pytest
import torch
from omegaconf import OmegaConf

import mingle
from mingle.env import ARGUMENTS, check_arguments
from mingle.training.config import check_config
from mingle.training.evaluation import json_safe
from mingle.training.schema import TOP_LEVEL, AlgoConfig, LogConfig, MingleEnvConfig, TrainConfig, VmasEnvConfig, typed
from mingle.world.config import DEFAULT_REWARD_WEIGHTS, Rule, WorldConfig, available_devices

ROOT = Path(__file__).resolve().parents[1]
NAN, INF = float("nan"), float("inf")


def good_term(v):
    return -v.dist


TROUBLE = {  # kind of trouble -> values; a composite option gets them inside it too
    "wrong type": ["abc", [1.0], True, 1.5],
    "nan": [NAN],
    "inf": [INF, -INF],
    "negative": [-1, -0.5],
    "empty": ["", [], {}, None],
    "huge": [2**70, 1e300],
}


# ------------------------------------------------------------------ the expectation
def _number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _in_bounds(rule: Rule, x) -> bool:
    """What ``rule``'s declared kind and bounds allow, worked out here."""
    if rule.kind == "int" and not (isinstance(x, int) and not isinstance(x, bool)):
        return False
    if not _number(x):
        return False
    above = x > rule.low if rule.low_open else x >= rule.low
    below = x < rule.high if rule.high_open else x <= rule.high
    return above and below


def expected(rule: Rule, x) -> bool:
    """Whether ``x`` lies inside the range ``rule`` declares."""
    if x is None:
        return rule.optional
    if rule.kind in ("int", "float"):
        return _in_bounds(rule, x)
    if rule.kind == "bool":
        return isinstance(x, bool)
    if rule.kind == "choice":
        return isinstance(x, str) and x in rule.choices
    if rule.kind == "layout":
        return isinstance(x, str) and x in mingle.list_layouts()
    if rule.kind == "device":
        return isinstance(x, (str, torch.device)) and str(x) in available_devices()
    if rule.kind == "pair":
        return (
            isinstance(x, (list, tuple)) and len(x) == 2 and all(_in_bounds(rule.item, v) for v in x) and x[0] <= x[1]
        )
    if rule.kind == "sectors":
        pairs = isinstance(x, (list, tuple)) and all(isinstance(s, (list, tuple)) and len(s) == 2 for s in x)
        return pairs and all(_in_bounds(rule.item, v) for s in x for v in s)
    if rule.kind == "weights":
        return isinstance(x, Mapping) and all(
            k in DEFAULT_REWARD_WEIGHTS and _in_bounds(rule.item, v) for k, v in x.items()
        )
    if rule.kind == "terms":
        return isinstance(x, Mapping) and all(v is good_term and k not in DEFAULT_REWARD_WEIGHTS for k, v in x.items())
    raise AssertionError(f"no expectation for kind {rule.kind!r}")


# ------------------------------------------------------------------ the values
def inside(rule: Rule, default) -> list:
    """Values inside the declared range: its ends where they are included, a middle, the default."""
    out = [] if default is None and not rule.optional else [default]
    if rule.kind in ("int", "float"):
        lo = rule.low if math.isfinite(rule.low) else -1000.0
        hi = rule.high if math.isfinite(rule.high) else max(lo, 0) + 1000.0
        mid = (lo + hi) / 2 if rule.kind == "float" else int((lo + hi) // 2)
        out += [mid] + [lo] * (not rule.low_open and math.isfinite(rule.low))
        out += [hi] * (not rule.high_open and math.isfinite(rule.high))
        out += [int(lo) + 1] * (rule.kind == "float" and int(lo) + 1 < hi)  # an int where a float is asked
    kinds = {
        "bool": [True, False],
        "choice": list(rule.choices),
        "layout": [
            n for n in mingle.list_layouts() if WorldConfig(layout=n, n_agents=1).max_agents >= 4
        ],  # 4: the default team
        "device": ["cpu", torch.device("cpu")],
        "pair": [(0.5, 0.5), [1.0, 4.0]],
        "sectors": [(), [(10.0, 20.0)], ((350.0, 10.0), (-90.0, -45.0))],
        "weights": [{}, {"goal": 0.0}, {"goal": -2.5, "time": 0.05}],
        "terms": [{}, {"mine": good_term}],
    }
    return out + kinds.get(rule.kind, []) + [None] * rule.optional


def troubled(rule: Rule) -> list:
    """Every kind of trouble, as the option itself and, for a composite, inside it."""
    plain = [v for values in TROUBLE.values() for v in values]
    nested = [v for v in plain if not isinstance(v, (list, dict))]
    if rule.kind == "pair":
        return plain + [(v, v) for v in nested] + [(1.0, v) for v in nested] + [(2.0, 1.0), (1.0,), (1.0, 2.0, 3.0)]
    if rule.kind == "sectors":
        return plain + [[(v, 10.0)] for v in nested] + [[v] for v in nested] + [5, [(1.0, 2.0, 3.0)]]
    if rule.kind == "weights":
        return plain + [{"goal": v} for v in nested] + [{"speed": 1.0}, {5: 1.0}]
    if rule.kind == "terms":
        bad = ["os:system", "builtins:print", "torch:zeros_like", "no.such.module:f", "math:nosuch", 5, None]
        bad += [lambda v: v.dist[:, 0], lambda v, w: v.dist, lambda v: 1.0, lambda v: 1 / 0, print]
        return plain + [{"t": b} for b in bad] + [{"goal": good_term}]
    return plain


def cases(rule: Rule, default) -> list:
    seen, out = set(), []
    for value in inside(rule, default) + troubled(rule):
        key = repr(value)
        if key not in seen:
            seen.add(key)
            out.append(value)
    return out


def named(err: Exception, name: str, value) -> bool:
    """The message names the option and the value (as Python writes it, or as its parts are written)."""
    text = str(err)
    shown = {repr(value), str(value), repr(list(value)) if isinstance(value, tuple) else ""} - {""}
    if isinstance(value, int) and not isinstance(value, bool):
        shown.add(repr(float(value)))  # a huge integer where a float is asked, as OmegaConf converts it
    if callable(value) or isinstance(value, Mapping):  # a term: its name and what it is
        shown |= {"reward_terms[", "reward term", repr(dict(value)) if isinstance(value, Mapping) else ""}
    return name.split(".")[-1] in text and any(s in text for s in shown if s)


def judge(build, name: str, rule: Rule, value, tally: dict, misses: list) -> None:
    """Call ``build(value)`` and compare with what ``rule``'s range says."""
    want = expected(rule, value)
    try:
        build(value)
        got, err = True, None
    except ValueError as caught:
        got, err = False, caught
    except Exception as caught:  # noqa: BLE001 - any other exception is a miss
        misses.append(f"{name}={value!r}: {type(caught).__name__}: {caught}")
        return
    if got != want:
        misses.append(f"{name}={value!r}: expected {'accepted' if want else 'refused'}, got {err or 'accepted'}")
    elif err is not None and not named(err, name, value):
        misses.append(f"{name}={value!r}: refused without naming it: {err}")
    tally["accepted" if got else "refused"] += 1


# ------------------------------------------------------------------ the world's options
WORLDS = ({}, {"layout": "clutter"}, {"layout": "intersection", "n_agents": 4})  # ranges that depend on the layout


def test_every_world_option_takes_its_range_and_refuses_the_rest():
    torch.set_num_threads(1)
    tally, misses = {"accepted": 0, "refused": 0}, []
    for f in fields(WorldConfig):
        for context in WORLDS:
            if f.name in context:
                continue
            rule = f.metadata["rule"]
            rule = rule.derive(WorldConfig(**context)) if rule.derive else rule
            default = getattr(WorldConfig(**context), f.name)
            for value in cases(rule, default):
                judge(lambda v, n=f.name, c=context: WorldConfig(**{**c, n: v}), f.name, rule, value, tally, misses)
    assert not misses, "\n".join(misses)
    assert tally["accepted"] >= 150 and tally["refused"] >= 900, tally


def test_make_env_arguments_take_their_range_and_refuse_the_rest():
    tally, misses = {"accepted": 0, "refused": 0}, []
    defaults = {"num_envs": 64, "seed": 0, "device": "cpu", "horizon_as_terminal": False}
    for name, rule in ARGUMENTS.items():
        for value in cases(rule, defaults[name]) + ["cuda:99", "nosuch", torch.device("meta")] * (name == "device"):
            judge(lambda v, n=name: check_arguments(**{**defaults, n: v}), name, rule, value, tally, misses)
    assert not misses, "\n".join(misses)
    assert tally["accepted"] >= 10 and tally["refused"] >= 40, tally


@pytest.mark.parametrize(
    "options",
    [
        {"n_agents": 24},
        {"layout": "clutter", "n_obstacles": 12},
        {"goal_spacing": WorldConfig().max_goal_spacing},
        {"door_period": (1.0, 1.0), "lidar_occluded": [(170.0, 190.0)], "reward": {"goal": -1.0}},
        {"reward_terms": {"mine": good_term}, "reward": {"mine": 0.5}, "safety_gain": 0.5, "seed": 2**32 - 1},
    ],
)
def test_values_at_the_ends_of_their_ranges_build_and_step(options):
    torch.set_num_threads(1)
    env = mingle.make_env(num_envs=2, **options)
    td = env.rollout(3)
    assert (
        torch.isfinite(td["next", "agents", "observation"]).all()
        and torch.isfinite(td["next", "agents", "reward"]).all()
    )


@pytest.mark.parametrize(
    "options, name",
    [
        ({"n_agents": 10**6}, "n_agents"),
        ({"goal_spacing": 100}, "goal_spacing"),
        ({"door_period": (1, INF)}, "door_period"),
        ({"reward": {"goal": NAN}}, "reward"),
        ({"reward_terms": {"t": "os:system"}}, "reward_terms"),
        ({"safety_gain": 0.0}, "safety_gain"),
        ({"lidar_occluded": [(NAN, 10.0)]}, "lidar_occluded"),
        ({"seed": 2**70}, "seed"),
        ({"device": "cuda:99"}, "device"),
    ],
)
def test_make_env_refuses_before_it_builds_anything(options, name, monkeypatch):
    import mingle.env as env_module

    def no_world(*args, **kwargs):
        raise AssertionError("the world was built before the options were checked")

    monkeypatch.setattr(env_module, "VmasEnv", no_world)
    with pytest.raises(ValueError, match=name):
        mingle.make_env(num_envs=1, **options)


def test_device_names_what_this_machine_has():
    with pytest.raises(ValueError, match=r"device must be a torch device available here \(cpu"):
        mingle.make_env(num_envs=1, device="cuda:99" if not torch.cuda.is_available() else "cuda:999")


# ------------------------------------------------------------------ the typed configuration
PARTS = {"train": TrainConfig, "algo": AlgoConfig, "log": LogConfig, "env": MingleEnvConfig}
SLACK = {  # keys set so that each key's own range is all that limits it (frames >= frames_per_batch, ...)
    "train.frames": {"train.frames_per_batch": 1, "train.minibatch_size": 1, "env.num_envs": 1},
    "train.frames_per_batch": {"train.frames": 10**12, "train.minibatch_size": 1, "env.num_envs": 1},
    "train.minibatch_size": {"train.frames": 10**12, "train.frames_per_batch": 10**8},
    "env.num_envs": {"train.frames": 10**12, "train.frames_per_batch": 10**6, "train.minibatch_size": 1},
}


def _config_with(base: dict, key: str, value):
    data = json.loads(json.dumps(base))
    for k, v in {**SLACK.get(key, {}), key: value}.items():
        node = data
        *path, last = k.split(".")
        for p in path:
            node = node[p]
        node[last] = v
    return OmegaConf.create(data, flags={"allow_objects": True})


def test_every_typed_key_takes_its_range_and_refuses_the_rest():
    torch.set_num_threads(1)
    base = OmegaConf.to_container(mingle.config(), resolve=True)
    tally, misses = {"accepted": 0, "refused": 0}, []
    keys = {
        f"{part}.{f.name}": (f.metadata.get("rule"), base[part][f.name])
        for part, cls in PARTS.items()
        for f in fields(cls)
    }
    keys.update({k: (rule, base[k]) for k, rule in TOP_LEVEL.items()})
    for key, (rule, default) in keys.items():
        if rule is None:
            continue
        rule = rule.derive(WorldConfig()) if rule.derive else rule
        for value in cases(rule, default):
            judge(lambda v, k=key: check_config(_config_with(base, k, v)), key, rule, value, tally, misses)
    assert not misses, "\n".join(misses)
    assert tally["accepted"] >= 150 and tally["refused"] >= 500, tally


def test_every_vmas_key_takes_its_range_and_refuses_the_rest():
    base = {"kind": "vmas", "scenario": "navigation", "n_agents": 3, "num_envs": 8, "max_steps": 100}
    tally, misses = {"accepted": 0, "refused": 0}, []
    for f in fields(VmasEnvConfig):
        rule = f.metadata.get("rule")
        if rule is None:
            continue
        for value in cases(rule, base.get(f.name)):
            judge(lambda v, n=f.name: typed(VmasEnvConfig, {**base, n: v}), f.name, rule, value, tally, misses)
    assert not misses, "\n".join(misses)
    assert tally["accepted"] >= 10 and tally["refused"] >= 50, tally


@pytest.mark.parametrize(
    "override, name",
    [
        ("+env.reward.goal=nan", "env.reward"),
        ("+env.door_period=[1,inf]", "env.door_period"),
        ("+env.door_period=[1,2,3]", "env.door_period"),
        ("+env.safety_gain=-1", "env.safety_gain"),
        ("+env.lidar_occluded=5", "env.lidar_occluded"),
        ("+env.goal_spacing=100", "env.goal_spacing"),
        ("+env.reward_terms={t: 'os:system'}", "env.reward_terms"),
        ("algo.name=dqn", "algo.name"),
        ("env.n_agents=1000000", "env.n_agents"),
        ("env.reward=null", "env.reward"),
        ("train=5", "train"),
        ("seed=-1", "seed"),
        ("seed=abc", "seed"),
        ("seed=nan", "seed"),
        ("seed=1180591620717411303424", "seed"),
        ("seed=1.5", "seed"),
        ("device=nosuch", "device"),
        ("device=cuda:99", "device"),
    ],
)
def test_a_bad_override_is_refused_by_name(override, name):
    with pytest.raises(ValueError, match=name.replace(".", r"\.")) as caught:
        mingle.config([override])
    assert override.split("=", 1)[1].strip("[]{}").split(",")[0].split(":")[0].strip("' ") in str(caught.value)


@pytest.mark.parametrize("override", ["+env.reward.goal=nan", "seed=1.5", "device=cuda:99", "train=5", "algo.name=dqn"])
def test_the_command_line_says_one_line_and_exits_2(override):
    run = subprocess.run(
        [sys.executable, "-m", "mingle", "train", override, "log.progress=false"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
        env={**__import__("os").environ, "OMP_NUM_THREADS": "1"},
    )
    lines = run.stderr.strip().splitlines()
    assert run.returncode == 2 and len(lines) == 1 and "Traceback" not in run.stderr, run.stderr
    assert override.split("=")[0].lstrip("+").split(".")[-1] in lines[0] and "error" in lines[0]


# ------------------------------------------------------------------ checkpoints and JSON
@pytest.mark.parametrize("what", ["text", "empty", "folder", 5, None, 1.5, ["doors-4"]])
def test_load_policy_refuses_what_is_not_a_checkpoint(what, tmp_path):
    if what == "text":
        (tmp_path / "x.pt").write_text("not a checkpoint")
        what = tmp_path / "x.pt"
    elif what == "empty":
        (tmp_path / "x.pt").write_bytes(b"")
        what = tmp_path / "x.pt"
    elif what == "folder":
        what = tmp_path
    with pytest.raises(ValueError, match="checkpoint"):
        mingle.load_policy(what)
    with pytest.raises(ValueError, match="checkpoint"):
        mingle.load_checkpoint(what)


def test_load_policy_refuses_a_bad_device_or_env():
    with pytest.raises(ValueError, match="device"):
        mingle.load_policy("doors-4", device="cuda:99" if not torch.cuda.is_available() else "cuda:999")
    with pytest.raises(ValueError, match="env must be a TorchRL environment"):
        mingle.load_policy("doors-4", env=5)


def test_nan_metrics_are_written_as_null():
    data = {"mode": {"time_to_goal_s": NAN, "success_rate": 0.0}, "runs": [INF, 1.0], "t": torch.tensor(NAN)}
    text = json.dumps(json_safe(data), allow_nan=False)
    assert json.loads(text) == {"mode": {"time_to_goal_s": None, "success_rate": 0.0}, "runs": [None, 1.0], "t": None}
