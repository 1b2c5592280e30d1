"""The shipped teams (and the kept ``doors-4-original``) behave bit for bit as recorded when
each was shipped.

Success, contacts and actions are compared under today's world; the returns under the reward
each team was trained with (for the earlier teams the old one, ``progress`` was
``w (d_prev - d)``, now ``distance_progress``, restored by options).
"""

import pytest
import torch

import mingle

from golden import PATH, TRAINED_UNDER, record

RECORDED = torch.load(PATH, weights_only=True)


def test_every_shipped_team_is_recorded():
    assert set(mingle.list_pretrained()) <= set(RECORDED)


@pytest.mark.parametrize("name", sorted(RECORDED))
def test_shipped_team_is_unchanged(name):
    now, then = record(name), RECORDED[name]
    assert torch.equal(now["actions"], then["actions"])
    assert torch.equal(now["success"], then["success"])
    assert torch.equal(now["contacts"], then["contacts"])


@pytest.mark.parametrize("name", sorted(RECORDED))
def test_returns_under_the_teams_own_signal_are_unchanged(name):
    assert torch.equal(record(name, **TRAINED_UNDER[name])["returns"], RECORDED[name]["returns"])
