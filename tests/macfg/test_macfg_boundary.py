"""Issue 26: visual sentences are validated once, at the boundary. The trusted constructors
(``belief_from_json``, ``visual_sentence_from_json``) and the long-integer guard of ``load_json``
give the strict path's values, and refuse what it refused with the same message at the same
line and column: each case here is run both ways (the fast path switched off by monkeypatching)."""
import json
import math
import re

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import reasoner.observations as obs
from reasoner import streams
from reasoner.cli import main
from reasoner.errors import MirrorError, ValidationError
from reasoner.observations import (
    Belief,
    Command,
    RobotGrasp,
    VisualSentence,
    belief_from_json,
    command_from_parts,
    visual_sentence_from_json,
)
from reasoner.streams import iter_visual_sentences, load_json

GOOD = {"left_grasp": {"PoS": 0.75, "PoL": 0.25}, "left_object": {"knife": 0.5, "apple": 0.5},
        "action": {"Cut": 1.0}, "right_grasp": {"PrS": 1.0}, "right_object": {"tofu": 0.9, "egg": 0.1}}


def _strict(monkeypatch):
    """Switch the fast paths off: every record goes to pydantic, every text to json.loads."""
    monkeypatch.setattr(obs, "_plain_belief", lambda p: None)
    monkeypatch.setattr(obs, "_plain_visual_sentence", lambda r: None)
    monkeypatch.setattr(streams, "_long_integer", lambda text: True)


def _outcome(fn, *args):
    try:
        value = fn(*args)
    except MirrorError as exc:
        return ("error", type(exc).__name__, exc.message, getattr(exc, "line", None), getattr(exc, "column", None))
    return ("value", value)


def _same_model(a, b):
    assert type(a) is type(b) and a == b and hash(a) == hash(b)
    assert list(a.__dict__) == list(b.__dict__) and a.__pydantic_fields_set__ == b.__pydantic_fields_set__
    assert a.__pydantic_extra__ == b.__pydantic_extra__ and a.__pydantic_private__ == b.__pydantic_private__
    assert a.model_dump_json() == b.model_dump_json() and a.model_dump() == b.model_dump()
    for name, value in a.__dict__.items():
        if isinstance(value, Belief):
            other = b.__dict__[name]
            assert list(value.p.items()) == list(other.p.items())   # same order, same floats
            assert all(type(m) is float for m in other.p.values()) and other.__pydantic_fields_set__ == {"p"}
            assert [math.copysign(1, m) for m in value.p.values()] == [math.copysign(1, m) for m in other.p.values()]


def _same(fast, strict):
    assert fast[0] == strict[0], (fast, strict)
    if fast[0] == "error":
        assert fast == strict
    else:
        _same_model(fast[1], strict[1])


# a mass as a decoded JSON value can be: the ordinary ones and every kind the strict path refuses
masses = st.one_of(
    st.floats(0, 1), st.floats(allow_nan=True, allow_infinity=True), st.integers(-3, 3),
    st.integers(2 ** 53 - 2, 2 ** 53 + 2), st.sampled_from([10 ** 30, -(10 ** 30), 2 ** 63, 10 ** 400]),
    st.booleans(), st.none(), st.text(max_size=3), st.lists(st.floats(0, 1), max_size=2),
    st.just({"x": 1.0}), st.sampled_from([0.0, -0.0, 5e-324, 1e308, 1.7e308, float("nan"), float("inf")]))
labels = st.one_of(st.sampled_from(["PoS", "PoL", "Rest", "knife", "Cut", "p", "", "a b", "é"]), st.text(max_size=4))
beliefs = st.one_of(st.dictionaries(labels, st.floats(0, 10), max_size=6),
                    st.dictionaries(labels, st.one_of(st.floats(-1, 10), st.integers(-2, 5)), min_size=1, max_size=6),
                    st.dictionaries(labels, masses, max_size=5),
                    st.dictionaries(st.just("p"), st.one_of(masses, st.dictionaries(labels, masses, max_size=3)),
                                    max_size=1),
                    masses)


@settings(max_examples=600, deadline=None)
@given(beliefs)
@example({"a": math.inf}).via("an infinite mass")
@example({"a": math.nan, "b": 1.0}).via("NaN after a number")
@example({"a": 1.0, "b": -math.inf}).via("negative infinity")
@example({"a": -0.5, "b": 1.5}).via("negative, positive total")
@example({"a": 1e308, "b": 1e308}).via("finite masses, infinite sum")
@example({"a": math.inf, "b": -math.inf}).via("inf - inf")
@example({"a": 0.0, "b": -0.0}).via("zero total")
@example({"a": True}).via("a boolean")
@example({"p": {"a": 1.0}}).via("the model's form")
@example({"p": 0.5}).via("a label p")
def test_belief_from_json_is_belief(p):
    _same(_outcome(belief_from_json, p), _outcome(Belief, p))


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(0, 1e308), min_size=2, max_size=5), st.lists(st.sampled_from("zyxab"), min_size=5))
def test_unsorted_huge_and_unnormalised_beliefs(values, names):
    p = dict(zip(names, values))
    _same(_outcome(belief_from_json, p), _outcome(Belief, p))
    q = {"b": 0.2, "a": 0.8}   # out of order, already normalised
    assert list(belief_from_json(q).p.items()) == list(Belief(q).p.items()) == [("a", 0.8), ("b", 0.2)]


spans = st.one_of(st.none(), st.integers(-2, 5), st.booleans(), st.floats(-1, 5), st.text(max_size=2))
records = st.fixed_dictionaries(
    {}, optional={"left_grasp": beliefs, "left_object": beliefs, "action": beliefs, "right_grasp": beliefs,
                  "right_object": beliefs, "start": spans, "end": spans,
                  "id": st.one_of(st.none(), st.text(max_size=3), st.integers(0, 3)),
                  "type": st.sampled_from(["visual_sentence", "triplet", 3, None]),
                  "extra": st.integers(0, 1)})


@settings(max_examples=400, deadline=None)
@given(records, st.booleans())
def test_visual_sentence_from_json_is_model_validate(record, complete):
    if complete:   # most records of a file are whole: give every belief, still possibly a bad one
        record = {**{k: v for k, v in GOOD.items() if k not in record}, **record}
    _same(_outcome(visual_sentence_from_json, record),
          _outcome(lambda r: VisualSentence.model_validate({"type": "visual_sentence", **r}), record))


def test_a_valid_record_takes_the_fast_path_and_a_bad_one_the_strict_path(monkeypatch):
    calls = []
    monkeypatch.setattr(VisualSentence, "model_validate", classmethod(lambda cls, d: calls.append(d) or 1))
    assert isinstance(visual_sentence_from_json(GOOD), VisualSentence) and calls == []
    assert visual_sentence_from_json({**GOOD, "start": True}) == 1 and calls[-1]["start"] is True


# ---------------------------------------------------------------------- the reader and the CLI

BAD_LINES = {   # the second line of a file, as text; each refused by the strict path
    "huge int mass and a small one": '{"left_grasp": {"PoS": 123456789012345678901234567890, "PoL": -1}}',
    "huge int past the digit limit": '{"left_grasp": {"PoS": ' + "7" * 5000 + "}}",
    "int span past 64 bits": '{"start": 18446744073709551617, "end": 18446744073709551616}',   # reversed
    "NaN": '{"left_object": {"knife": NaN}}',
    "Infinity": '{"left_object": {"knife": Infinity, "tofu": 1.0}}',
    "1e400": '{"left_object": {"knife": 1e400}}',
    "negative": '{"action": {"Cut": -0.5, "Pour": 1.5}}',
    "zero total": '{"action": {"Cut": 0, "Pour": 0.0}}',
    "empty belief": '{"action": {}}',
    "string mass": '{"action": {"Cut": "1"}}',
    "boolean mass": '{"action": {"Cut": true}}',
    "null mass": '{"action": {"Cut": null}}',
    "list mass": '{"action": {"Cut": [1]}}',
    "belief not an object": '{"action": "Cut"}',
    "empty label": '{"right_object": {"": 1.0}}',
    "span negative": '{"start": -1}',
    "span float": '{"start": 1.5}',
    "span reversed": '{"start": 4, "end": 2}',
    "id not a string": '{"id": 7}',
    "unknown field": '{"speed": 1}',
    "wrong type": '{"type": "triplet"}',
    "missing field": None,
    "JSON syntax": '{"action": {"Cut": 1.0,}}',
    "nested p form": '{"action": {"p": {"Cut": -1}}}',
}


def _file_line(case):
    """A whole record with the case's fields written after the good ones, literally (a repeated
    key: the last one counts, for json and orjson alike), so each number stays as spelled."""
    fragment = BAD_LINES[case]
    if fragment is None:
        return json.dumps({k: v for k, v in GOOD.items() if k != "action"})
    return json.dumps(GOOD)[:-1] + ", " + fragment[1:]


@pytest.mark.parametrize("case", sorted(BAD_LINES))
def test_reader_refuses_as_the_strict_path_did(case, monkeypatch):
    text = json.dumps(GOOD) + "\n" + _file_line(case) + "\n"
    fast = _outcome(lambda: list(iter_visual_sentences(text, "s.jsonl")))
    with monkeypatch.context() as m:
        _strict(m)
        strict = _outcome(lambda: list(iter_visual_sentences(text, "s.jsonl")))
    assert strict[0] == "error" and fast == strict
    assert strict[3] == 2   # named at the line of the record


ACCEPTED = {   # lines the strict path reads (pydantic's lax conversions): the fast one defers to it
    "huge ints": '{"left_grasp": {"PoS": 123456789012345678901234567890, "PoL": 3}, '
                 '"start": 18446744073709551616, "end": 18446744073709551617}',
    "span bool": '{"start": true, "end": 1}',
    "span float": '{"start": 2.0}',
    "int masses": '{"action": {"Cut": 2, "Pour": 9007199254740993}}',
    "duplicate key": '{"action": {"Cut": -1, "Cut": 1}}',
}


@pytest.mark.parametrize("case", sorted(ACCEPTED))
def test_reader_reads_what_the_strict_path_read(case, monkeypatch):
    text = json.dumps(GOOD)[:-1] + ", " + ACCEPTED[case][1:] + "\n"
    fast = list(iter_visual_sentences(text, "s.jsonl"))
    with monkeypatch.context() as m:
        _strict(m)
        strict = list(iter_visual_sentences(text, "s.jsonl"))
    _same_model(fast[0], strict[0])
    if case == "huge ints":
        assert fast[0].left_grasp.p["PoL"] == 3 / 123456789012345678901234567893
        assert (fast[0].start, fast[0].end) == (2 ** 64, 2 ** 64 + 1)   # ints, not orjson's floats


@pytest.mark.parametrize("case", sorted(BAD_LINES))
def test_commands_cli_refuses_as_the_strict_path_did(case, tmp_path, capsys, monkeypatch):
    path = tmp_path / "s.jsonl"
    path.write_text(json.dumps(GOOD) + "\n" + _file_line(case) + "\n", encoding="utf-8")
    fast = (main(["commands", str(path), "--json"]), *capsys.readouterr())
    with monkeypatch.context() as m:
        _strict(m)
        strict = (main(["commands", str(path), "--json"]), *capsys.readouterr())
    assert fast == strict and strict[0] == 2 and strict[1] == ""
    assert strict[2].startswith(f"mirror: error: {path}:2")   # a JSON syntax error adds its caret lines


def test_commands_cli_output_is_the_strict_paths(tmp_path, capsys, monkeypatch):
    import random

    from reasoner.macfg import random_visual_sentence
    rng = random.Random(11)
    lines = [random_visual_sentence(rng).model_dump_json(exclude={"type"}) for _ in range(30)]
    lines.insert(3, json.dumps({"left_grasp": {"PoS": 3, "PoL": 1}, "left_object": {"tofu": 2, "knife": 1},
                                "action": {"Cut": 0.2, "Pour": 0.3}, "right_grasp": {"Rest": 1},
                                "right_object": {"egg": 1}, "id": "s4", "start": 0, "end": 3}))
    path = tmp_path / "s.jsonl"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    fast = (main(["commands", str(path), "--json"]), *capsys.readouterr())
    with monkeypatch.context() as m:
        _strict(m)
        strict = (main(["commands", str(path), "--json"]), *capsys.readouterr())
    assert fast == strict and fast[0] == 0 and len(fast[1].splitlines()) == 31


# ---------------------------------------------------------------------- load_json's guard

_OLD_LONG = re.compile(r"[ \t\n\r:,\[\-][0-9]{19}")
_OLD_LEADING = re.compile(r"[ \t\n\r]*-?[0-9]{19}")


@settings(max_examples=500, deadline=None)
@given(st.text(alphabet=" \t\n\r:,[]{}-+.eE0123456789\"a\u00e9\ud800", max_size=60))
def test_long_integer_guard_flags_whatever_the_regular_expressions_flagged(text):
    if _OLD_LONG.search(text) or _OLD_LEADING.match(text):
        assert streams._long_integer(text)


json_values = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-(10 ** 25), 10 ** 25), st.floats(allow_nan=False, allow_infinity=False),
              st.sampled_from([2 ** 63, -(2 ** 63) - 1, 2 ** 64, 10 ** 19, 1e19, 1.5e300]), st.text(max_size=5)),
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=3), inner, max_size=4)),
    max_leaves=12)


@settings(max_examples=400, deadline=None)
@given(json_values, st.sampled_from([None, 1]), st.sampled_from([(",", ":"), (", ", ": ")]))
def test_load_json_values_are_json_loads_values(value, indent, separators):
    text = json.dumps(value, indent=indent, separators=separators)
    got = load_json(text)
    assert repr(got) == repr(json.loads(text))


def test_guard_sends_integers_past_64_bits_to_json():
    for text in ['{"a": 18446744073709551616}', "[-9223372036854775809]", "99999999999999999999",
                 ' \n-99999999999999999999', '{"a":[1,12345678901234567890]}']:
        assert streams._long_integer(text)
        got = load_json(text)
        assert repr(got) == repr(json.loads(text)) and "." not in repr(got)
    for text in ['{"p": 0.0018725469924416745}', '{"a": "12345678901234567890"}'[:0] + '{"a": 1.5}', "[1, 2]"]:
        assert not streams._long_integer(text)


def test_digit_limit_error_names_the_line(tmp_path):
    text = json.dumps(GOOD) + "\n" + json.dumps(GOOD) + "\n" + '{"start": ' + "1" * 5000 + "}\n"
    with pytest.raises(MirrorError) as info:
        list(iter_visual_sentences(text, "v.jsonl"))
    assert info.value.line == 3 and "digits" in info.value.message


def test_validation_error_type_is_kept():
    with pytest.raises(ValidationError, match="negative"):
        visual_sentence_from_json({**GOOD, "action": {"Cut": -1.0}})


@settings(max_examples=200, deadline=None)
@given(st.lists(st.dictionaries(st.text(max_size=2), json_values, max_size=3), min_size=1, max_size=8),
       st.integers(1, 80), st.sampled_from(["\n", "\r\n"]))
def test_jsonl_blocks_checked_once_read_as_json_reads_each_line(records, block, newline):
    """The guard looks at a block of lines at once; every line still reads as json.loads reads it."""
    text = newline.join(json.dumps(r) for r in records) + newline
    got = list(streams._jsonl_records(streams._blocks(text, block), "<t>"))
    assert [(n, repr(r)) for n, r in got] == [(i, repr(json.loads(json.dumps(r)))) for i, r in enumerate(records, 1)]


names = st.one_of(st.sampled_from(["Grasp", "Ungrasp", "Cut", "LeftHand", "RightHand", "LH", "RH", "knife",
                                   "my knife", "", "3d", "Knife\n", "a-b", "_x"]), st.text(max_size=3))
grasps = st.one_of(st.none(), st.sampled_from(list(RobotGrasp)), st.sampled_from(["PoS", "power_small", "bad", 3]))


@settings(max_examples=500, deadline=None)
@given(names, st.one_of(st.tuples(names, names), st.tuples(names), st.tuples(names, names, names),
                        st.lists(names, max_size=2)), grasps)
@example("Grasp", ("LeftHand", "knife"), RobotGrasp.POWER_SMALL).via("a grasp")
@example("Grasp", ("LH", "knife"), RobotGrasp.POWER_SMALL).via("a hand's short name")
@example("Ungrasp", ("RightHand", "knife"), None).via("an ungrasp")
@example("Cut", ("knife", "tofu"), RobotGrasp.REST).via("a grasp on another action")
@example("Grasp", ("LeftHand", "knife"), None).via("a grasp without its type")
def test_command_from_parts_is_command(action, args, grasp):
    def strict(action, args, grasp):
        return Command(action=action, args=args) if grasp is None else Command(action=action, args=args, grasp=grasp)
    fast, slow = _outcome(command_from_parts, action, args, grasp), _outcome(strict, action, args, grasp)
    _same(fast, slow)
    if fast[0] == "value":
        assert str(fast[1]) == str(slow[1]) and fast[1].hand == slow[1].hand
