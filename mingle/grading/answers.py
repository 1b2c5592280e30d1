"""Answers as the check process records them (JSON, never pickle), and their grading in this process.

What a student's code produced (an exception's message, a value's text) reaches their feedback
only if it is text of their own cells: a function cannot carry another student's notebook or
the grader's command line out through its error message.
"""

from __future__ import annotations

import re
from typing import Any

from .records import FEEDBACK_TIER

MAX_NUMEL = 10_000  # a bigger answer is reported by its shape, never compared
WITHHELD = "(withheld: not text of your own cells)"


def encode(value: Any, depth: int = 0) -> Any:
    """``value`` as JSON: tensors, arrays, numbers, strings, tuples, lists, sets and dicts; the rest opaque."""
    import numpy as np
    import torch

    if isinstance(value, torch.Tensor):
        if value.numel() > MAX_NUMEL or value.is_complex():
            return {"opaque": f"tensor{tuple(value.shape)} ({value.dtype})"}
        t = value.detach().cpu()
        return {"tensor": t.tolist(), "dtype": str(t.dtype).removeprefix("torch."), "shape": list(t.shape)}
    if isinstance(value, np.ndarray):
        return encode(torch.as_tensor(value), depth) if value.dtype.kind in "biuf" else {"opaque": repr(value)[:500]}
    if isinstance(value, np.generic):
        value = value.item()
    if value is None or isinstance(value, (bool, int, float, str)):
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 2**62:
            return {"opaque": repr(value)[:500]}
        return {"plain": value if not isinstance(value, str) else value[:2000]}
    if depth < 8 and isinstance(value, (tuple, list, set, frozenset, dict)) and len(value) <= 100:
        if isinstance(value, dict):
            return {"dict": [[encode(k, depth + 1), encode(v, depth + 1)] for k, v in value.items()]}
        kind = {tuple: "tuple", list: "list"}.get(type(value), "set")
        items = sorted(value, key=repr) if kind == "set" else value  # sorted: the same JSON every run
        return {kind: [encode(v, depth + 1) for v in items]}
    try:
        text = repr(value)[:500]
    except Exception:
        text = f"<{type(value).__name__}>"
    return {"opaque": text}


class Opaque:
    """An answer that cannot be compared (an object the check never expects): shown as it was."""

    def __init__(self, text: str) -> None:
        self.text = text

    def __repr__(self) -> str:
        return self.text


def decode(data: Any) -> Any:
    """The value :func:`encode` wrote; whatever it cannot read becomes an :class:`Opaque`."""
    import torch

    if not isinstance(data, dict) or len(data) != 1 and "tensor" not in data:
        return Opaque(repr(data)[:500])
    if "tensor" in data:
        dtype = getattr(torch, str(data.get("dtype")), None)
        if not isinstance(dtype, torch.dtype):
            return Opaque(f"tensor of unknown dtype {data.get('dtype')!r}")
        try:
            return torch.tensor(data["tensor"], dtype=dtype).reshape(data["shape"])
        except Exception:
            return Opaque("a tensor that could not be read back")
    (kind, body), *_ = data.items()
    if kind == "plain" and (body is None or isinstance(body, (bool, int, float, str))):
        return body
    if kind in ("tuple", "list", "set", "dict") and isinstance(body, list):
        try:
            if kind == "dict":
                return {decode(k): decode(v) for k, v in body}
            items = [decode(v) for v in body]
            return tuple(items) if kind == "tuple" else items if kind == "list" else set(items)
        except (TypeError, ValueError):  # an unhashable key or member, a pair that is not one
            return Opaque(f"a {kind} that could not be read back")
    return Opaque(str(data.get("opaque", "?"))[:500])


def valid_record(record: Any) -> bool:
    """Whether one line of the answers file has the shape the check process writes."""
    if not isinstance(record, dict) or not isinstance(record.get("key"), str):
        return False
    if "flagged" in record:
        return isinstance(record["flagged"], str)
    if "error" in record:
        return isinstance(record["error"], str) and isinstance(record.get("raised", ""), str)
    answers = record.get("answers")
    return isinstance(answers, list) and all(isinstance(a, dict) for a in answers)


def own(text: str, own_source: str, limit: int = 1000) -> str:
    """``text`` if it is text of the student's cells (or empty), else :data:`WITHHELD`."""
    text = str(text)[:limit]
    return text if not text.strip() or text.strip() in own_source else WITHHELD


def foreign_text(value: Any, own_source: str) -> bool:
    """Whether ``value`` holds a string or an opaque object's text that is not in the student's cells."""
    if isinstance(value, Opaque):
        return value.text not in own_source
    if isinstance(value, str):
        return value not in own_source
    if isinstance(value, dict):
        return any(foreign_text(v, own_source) for item in value.items() for v in item)
    if isinstance(value, (tuple, list, set)):
        return any(foreign_text(v, own_source) for v in value)
    return False


class NoAnswer(BaseException):  # not an Exception: assess() must not report it as the student's error
    def __init__(self, why: str) -> None:
        super().__init__(why)
        self.why = why


class Replay:
    """A stand-in for the student's function that gives back, case by case, what it answered."""

    recorded = True  # what it gives back is already what the check compares (a built part's outputs)

    def __init__(self, answers: list[dict], case_timeout: float, own_source: str) -> None:
        self.answers, self.case_timeout, self.own_source = list(answers), case_timeout, own_source
        self.calls, self.last, self.foreign = 0, None, False

    def __call__(self, *args: Any) -> Any:
        self.calls += 1
        if self.calls > len(self.answers):
            raise NoAnswer("has no answer: the check process stopped before it")
        answer = self.answers[self.calls - 1]
        if "value" in answer:
            self.last = decode(answer["value"])
            self.foreign = foreign_text(self.last, self.own_source)
            return self.last
        if answer.get("not_implemented"):
            raise NotImplementedError
        if answer.get("timeout"):
            raise NoAnswer(f"did not return within {self.case_timeout:g} s")
        kind = re.sub(r"\W", "", str(answer.get("raised", "Exception")))[:60] or "Exception"
        raise type(kind, (Exception,), {})(own(answer.get("message", ""), self.own_source))


def feedback_tier_note() -> str:
    """The line of a failure's feedback that says which hint tier the grader shows."""
    from ..exercises import TIERS

    shown = ", ".join(TIERS[:FEEDBACK_TIER])
    return (
        f"  hints:    the grader shows tier {FEEDBACK_TIER} of {len(TIERS)} ({shown}) to everyone; the "
        f"notebook's check cell adds {', then '.join(TIERS[FEEDBACK_TIER:])} on later failed attempts"
    )


def judge(name: str, record: dict | None, case_timeout: float, claimed_pass: bool, own_source: str) -> tuple[str, str]:
    """(status, message) of one exercise from the record the check process wrote for it."""
    from .. import exercises

    if record is None:
        return "error", f"{name}: the check process stopped before reaching this exercise"
    if "flagged" in record:
        return "flagged", f"{name}: flagged for the instructor: the answer {record['flagged']}"
    if "error" in record:
        raised = record.get("raised", "")
        detail = f"{raised}: {own(record.get('message', ''), own_source)}" if raised else ""
        return "error", f"{name}: {record['error']}{detail}"
    replay = Replay(record["answers"], case_timeout, own_source)
    try:
        result = exercises.assess(name, replay, tier=FEEDBACK_TIER)
        status, message = result.status, result.message
        if result.tier:  # the notebook's note on attempts does not hold here: one tier for all
            message = "\n".join([result.base, *result.hints[: FEEDBACK_TIER - 1], feedback_tier_note()])
    except NoAnswer as stop:
        case = exercises.EXERCISES[name].cases[replay.calls - 1]
        status, message = "error", f"{name}: case {replay.calls} ({case.note}) {stop.why}"
    if status == "failed" and replay.foreign:
        message = re.sub(r"(?m)^(  got:\s+).*$", lambda m: m.group(1) + WITHHELD, message)
    if status != "passed" and claimed_pass:
        message += (
            "\n  note:     the notebook's own check cell printed a pass; this re-check in a clean process did not"
        )
    return status, message
