"""The shipped teams (and the kept ``doors-4-original``) behave as recorded when each was shipped.

Success, contacts and actions are compared under today's world; the returns under the reward
each team was trained with (for the earlier teams the old one, ``progress`` was
``w (d_prev - d)``, now ``distance_progress``, restored by options).

The records travel between machines, and floating-point rounding in matrix products differs
between CPUs (instruction sets, oneDNN/MKL code paths), so each field is compared to a tolerance.
Measured between the Intel Xeon that made the records and an AMD EPYC (2 cores, one thread,
torch 2.13.0): actions differ by at most 7.4e-5 over the first 50 steps, whole-episode
returns by up to 0.63 (of about 37: 300 steps of a chaotic multi-robot system amplify the
rounding), success and contacts not at all. The 50-step
rewards (``early_returns``) were recorded on the AMD machine and not yet compared on another CPU;
the actions' agreement bounds their drift far below their tolerance. The tolerances leave a
margin of more than 10x on the actions; the mutation tests at the end show that
one-line changes to the reward, the observation and the actor's input order all fail them.
Bit-for-bit comparison is kept where both sides run on the same machine
(``test_a_team_is_bitwise_repeatable_on_one_machine``).
"""

import pytest
import torch

import mingle
import mingle.world.scenario as scenario_module

from golden import PATH, TRAINED_UNDER, record

RECORDED = torch.load(PATH, weights_only=True)
ACTION_ATOL = 1e-3  # of speed (m/s, up to 0.22) and turn rate (rad/s, up to 2.84); measured across CPUs: 7.4e-5
EARLY_RETURN_ATOL = 1e-3  # reward summed over the first 50 steps (a 10% change of the time cost moves it 0.05)
RETURN_ATOL = 2.0  # whole-episode return (about 37); measured across CPUs: 0.63
MAX_FLIPS = 1  # episodes whose success or contact count may differ, of 8 (measured: 0)


def differences(now: dict, then: dict) -> list[str]:
    """The fields of ``now`` that differ from the record ``then`` beyond their tolerance."""
    out = []
    for key in ("success", "contacts"):
        flips = int((now[key] != then[key]).sum()) if key in now else 0
        if flips > MAX_FLIPS:
            out.append(f"{key} differs in {flips} episodes > {MAX_FLIPS}")
    for key, atol in (("actions", ACTION_ATOL), ("early_returns", EARLY_RETURN_ATOL), ("returns", RETURN_ATOL)):
        gap = (now[key] - then[key]).abs().max().item() if key in now else 0.0
        if gap > atol:
            out.append(f"{key} differ by up to {gap:.3g} > {atol}")
    return out


def behaviour(name: str) -> dict:
    """What is compared under today's world: actions, success, contacts."""
    return {k: v for k, v in record(name).items() if k in ("actions", "success", "contacts")}


def signal(name: str) -> dict:
    """What is compared under the team's own reward: the 50-step and the whole-episode returns."""
    return {k: v for k, v in record(name, **TRAINED_UNDER[name]).items() if k.endswith("returns")}


def test_every_shipped_team_is_recorded():
    assert set(mingle.list_pretrained()) <= set(RECORDED)
    assert all("early_returns" in r for r in RECORDED.values())


@pytest.mark.parametrize("name", sorted(RECORDED))
def test_shipped_team_is_unchanged(name):
    assert differences(behaviour(name), RECORDED[name]) == []


@pytest.mark.parametrize("name", sorted(RECORDED))
def test_returns_under_the_teams_own_signal_are_unchanged(name):
    assert differences(signal(name), RECORDED[name]) == []


def test_a_team_is_bitwise_repeatable_on_one_machine():
    first, second = record("doors-4"), record("doors-4")
    assert all(torch.equal(first[k], second[k]) for k in first)


# One-line changes the tolerances must catch, on the team trained under today's signal.


def test_a_changed_reward_weight_fails(monkeypatch):
    monkeypatch.setitem(mingle.world.config.DEFAULT_REWARD_WEIGHTS, "time", 0.011)  # was 0.01
    assert any("early_returns" in d for d in differences(signal("doors-4"), RECORDED["doors-4"]))


def test_a_changed_observation_fails(monkeypatch):
    observe = scenario_module.MingleScenario._observations

    def goal_one_cm_further(self, v):  # goal_distance + 0.01 m
        obs = observe(self, v)
        obs[..., self.observation_layout()["goal_distance"]] += 0.01
        return obs

    monkeypatch.setattr(scenario_module.MingleScenario, "_observations", goal_one_cm_further)
    assert any("actions" in d for d in differences(behaviour("doors-4"), RECORDED["doors-4"]))


def test_a_changed_input_order_fails(monkeypatch):
    build = scenario_module.MingleScenario._build_observation_parts

    def speed_after_turn_rate(self):
        parts = build(self)
        i = [p.name for p in parts].index("speed")
        parts[i], parts[i + 1] = parts[i + 1], parts[i]
        return parts

    monkeypatch.setattr(scenario_module.MingleScenario, "_build_observation_parts", speed_after_turn_rate)
    assert any("actions" in d for d in differences(behaviour("doors-4"), RECORDED["doors-4"]))
