"""``observations._KNOWN_LABELS``: a decoded belief whose label tuple was already found to be
non-empty ``str`` labels in sorted order skips those checks, and gives exactly what ``Belief``
gives (labels, order, float masses) on its first and its later occurrences; a bad mass is still
refused as ``Belief`` refuses it; the memo is bounded; Python values (not decoded JSON) keep
the full checks (a ``str`` subclass label becomes a ``str``, as pydantic makes it)."""
from __future__ import annotations

import json
import math

import pytest

import reasoner.observations as obs
from reasoner.errors import MirrorError
from reasoner.observations import (
    Belief,
    VisualSentence,
    belief_from_json,
    visual_sentence_from_json,
)


def _outcome(fn, p):
    try:
        b = fn(p)
    except MirrorError as exc:
        return ("error", type(exc).__name__, exc.message)
    assert all(type(k) is str for k in b.p) and all(type(m) is float for m in b.p.values())
    return ("value", list(b.p.items()), b.__pydantic_fields_set__, hash(b))


@pytest.fixture
def fresh(monkeypatch):
    memo: dict = {}
    monkeypatch.setattr(obs, "_KNOWN_LABELS", memo)
    return memo


CASES = [
    {"PoL": 0.25, "PoS": 0.75},                     # sorted, normalised (what a Belief writes)
    {"PoL": 1.0, "PoS": 3.0},                       # sorted, not normalised
    {"PoS": 0.75, "PoL": 0.25},                     # out of order: never remembered
    {"PoL": 1, "PoS": 3},                           # int masses (made floats)
    {"PoL": 0.0, "PoS": -0.0},                      # zero total: refused
    {"PoL": -0.5, "PoS": 1.5},                      # a negative mass: refused
    {"PoL": math.nan, "PoS": 1.0},                  # NaN: refused
    {"PoL": True, "PoS": 0.5},                      # a boolean: refused
    {"PoL": 1e308, "PoS": 1e308},                   # an infinite sum of finite masses
]


def test_decoded_beliefs_with_known_labels_are_belief(fresh):
    for _ in range(3):   # first sight (checked, remembered) and later ones (known)
        for p in CASES:
            assert _outcome(belief_from_json, p) == _outcome(Belief, p), p
    assert list(fresh) == [("PoL", "PoS")]


def test_a_record_of_known_labels_is_model_validate(fresh):
    good = {"left_grasp": {"PoL": 0.25, "PoS": 0.75}, "left_object": {"apple": 0.5, "knife": 0.5},
            "action": {"Cut": 1.0}, "right_grasp": {"PoL": 0.5, "PoS": 0.5}, "right_object": {"egg": 2.0, "tofu": 2.0}}
    for record in (good, good, {**good, "right_grasp": {"PoL": 1.0, "PoS": -1.0}}, good):
        record = json.loads(json.dumps(record))
        try:
            fast = visual_sentence_from_json(record)
        except MirrorError as exc:
            fast = ("error", exc.message)
        try:
            strict = VisualSentence.model_validate({"type": "visual_sentence", **record})
        except MirrorError as exc:
            strict = ("error", exc.message)
        assert fast == strict
        if not isinstance(fast, tuple):
            assert fast.model_dump_json() == strict.model_dump_json()
            assert [list(getattr(fast, n).p.items()) for n in obs._SENTENCE_BELIEFS] == \
                   [list(getattr(strict, n).p.items()) for n in obs._SENTENCE_BELIEFS]
    assert set(fresh) == {("PoL", "PoS"), ("apple", "knife"), ("Cut",), ("egg", "tofu")}


def test_the_memo_is_bounded(fresh, monkeypatch):
    monkeypatch.setattr(obs, "_KNOWN_LABELS_MAX", 3)
    for n in range(10):
        p = {f"a{n}": 0.5, f"b{n}": 0.5}
        assert _outcome(belief_from_json, p) == _outcome(Belief, p)
    assert len(fresh) == 3
    long = {"x" * (obs._KNOWN_LABELS_CHARS + 1): 1.0}
    fresh.clear()
    assert _outcome(belief_from_json, long) == _outcome(Belief, long) and not fresh


def test_python_values_keep_the_full_checks(fresh):
    class Label(str):
        pass

    assert _outcome(belief_from_json, {"a": 0.5, "b": 0.5})[0] == "value" and ("a", "b") in fresh
    vs = VisualSentence(left_grasp={Label("a"): 0.5, "b": 0.5}, left_object={"knife": 1.0}, action={"Cut": 1.0},
                        right_grasp={"Rest": 1.0}, right_object={"tofu": 1.0})
    assert [type(k) for k in vs.left_grasp.p] == [str, str]       # as pydantic makes it
    for bad in ({"a": 0.5, "": 0.5}, {1: 0.5, 2: 0.5}):
        assert _outcome(belief_from_json, bad) == _outcome(Belief, bad)
