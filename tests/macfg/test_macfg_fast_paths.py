"""The fast paths of issue 26 give what the plain ones gave: streamed `mirror trees` output,
lazily split lines, validated-once triplets, orjson-read JSON, cached Penn brackets."""
import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reasoner.cli import main
from reasoner.errors import ParseError
from reasoner.macfg import OnlineParser, simulate_episode
from reasoner.macfg.tree import Tree, parse_tree
from reasoner.observations import Triplet
from reasoner.streams import (
    _lines,
    iter_triplets_from_text,
    load_json,
    parse_triplet_line,
    triplets_from_text,
)


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from(["a", "bb ", "\n", "\r", "\r\n", "\x0b", "\u2028", "\x1c"]), max_size=40).map("".join),
       st.integers(1, 8))
def test_lines_are_splitlines(text, block):
    assert list(_lines(text, block)) == text.splitlines()


def test_triplet_lines_validated_once_are_equal_to_validated_ones():
    text = "LeftHand Grasp Knife\nleft Grasp Knife\nLeftHand Grasp Knife 3 4\nLeftHand Grasp Knife\n"
    got = triplets_from_text(text)
    assert got == list(iter_triplets_from_text(text))
    want = [Triplet(subject="LeftHand", action="Grasp", patient="Knife", start=0, end=0),
            Triplet(subject="left", action="Grasp", patient="Knife", start=1, end=1),
            Triplet(subject="LeftHand", action="Grasp", patient="Knife", start=3, end=4),
            Triplet(subject="LeftHand", action="Grasp", patient="Knife", start=3, end=3)]
    assert got == want and [hash(t) for t in got] == [hash(t) for t in want]
    # a span read from a line is still checked when the names were seen before
    with pytest.raises(Exception, match="before start"):
        parse_triplet_line("LeftHand Grasp Knife 5 4")
    with pytest.raises(Exception, match="not a name"):
        parse_triplet_line("LeftHand Gr@sp Knife")


@pytest.mark.parametrize("text", ['{"a": NaN}', "[1e400]", "1" * 30, "-9223372036854775809",
                                  '{"n": 18446744073709551616}', '{"a": 1, "a": 2}', '"\\ud800"',
                                  '{"p": 0.32755892922119056}', "[1, 2]", "[0.0018725469924416745]",
                                  '{"a":12345678901234567890}', "[1,\n-12345678901234567890]", " 1234567890123456789",
                                  '{"a": 1.5e0000000000000000000001}', '["12345678901234567890"]'])
def test_load_json_gives_json_values(text):
    got, want = load_json(text), json.loads(text)
    assert repr(got) == repr(want) and type(got) is type(want)


@pytest.mark.parametrize("text", ["[1, 2,]", '{"a": }', '{"a": 1} x', "[" * 100_000])
def test_load_json_gives_json_errors(text):
    with pytest.raises(ParseError) as info:
        load_json(text, "<t>")
    try:
        json.loads(text)
    except json.JSONDecodeError as exc:
        assert info.value.message == f"not valid JSON: {exc.msg}" and info.value.column == exc.colno
    except RecursionError:
        assert "nested too deeply" in info.value.message


def _penn(t, ids):  # the uncached printer
    head = f"{t.label}.{t.id}" if ids and t.id is not None else t.label
    return f"({head} " + " ".join(c if isinstance(c, str) else _penn(c, ids) for c in t.children) + ")"


def test_cached_penn_brackets_are_the_printed_ones():
    parser = OnlineParser()
    for t in simulate_episode(400, seed=3):
        forest = parser.feed(t)
        for tree in forest:
            assert tree.to_penn() == _penn(tree, False) and tree.to_penn(ids=True) == _penn(tree, True)
        assert forest.to_penn() == " ".join(_penn(x, False) for x in forest)
    t = parse_tree("(HP (H LeftHand) (AP (A Grasp1) (O Knife)))")
    assert str(t) == "(HP (H LeftHand) (AP (A Grasp1) (O Knife)))" and Tree("X", ()).to_penn() == "(X)"


def test_trees_streamed_output_is_the_whole_history(tmp_path, capsys):
    stream = simulate_episode(300, seed=1)
    path = tmp_path / "s.txt"
    path.write_text("".join(f"{t.subject} {t.action} {t.patient}\n" for t in stream), encoding="utf-8")
    parser = OnlineParser()
    parser.feed_all(triplets_from_text(path.read_text(encoding="utf-8")))
    code, out, err = run(capsys, "trees", str(path))
    assert code == 0 and err == ""
    assert out.splitlines() == [s.forest.to_penn() for s in parser.history]
    code, out, _ = run(capsys, "trees", str(path), "--format", "json")
    assert code == 0 and [json.loads(line)["index"] for line in out.splitlines()] == list(range(300))


def test_trees_error_late_in_a_long_stream_prints_nothing(tmp_path, capsys):
    """Output is spooled until the stream parsed: an error at the end leaves stdout empty."""
    stream = simulate_episode(5000, seed=2)
    path = tmp_path / "s.txt"
    path.write_text("".join(f"{t.subject} {t.action} {t.patient}\n" for t in stream) + "LeftHand Grasp\n",
                    encoding="utf-8")
    code, out, err = run(capsys, "trees", str(path))
    assert code == 2 and out == "" and "5001" in err and err.count("\n") == 1
    path.write_text("".join(f"{t.subject} {t.action} {t.patient}\n" for t in stream) + "Knife Cut Knife\n",
                    encoding="utf-8")
    code, out, err = run(capsys, "trees", str(path))
    assert code == 2 and out == "" and "both 'Knife'" in err


def test_commands_read_one_at_a_time_print_nothing_on_a_late_error(tmp_path, capsys):
    import random

    from reasoner.macfg import ViterbiParser, random_visual_sentence, reverse_parse
    rng = random.Random(4)
    sentences = [random_visual_sentence(rng) for _ in range(40)]
    lines = [vs.model_dump_json(exclude={"type"}) for vs in sentences]
    path = tmp_path / "vs.jsonl"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    code, out, err = run(capsys, "commands", str(path), "--json")
    parser = ViterbiParser()
    want = []
    for vs in sentences:
        best = parser.parse(vs)[0]
        want.append({"tree": best.tree.to_penn(), "probability": best.probability,
                     "commands": [str(c) for c in reverse_parse(best.tree, grammar=parser.grammar)]})
    assert code == 0 and err == "" and [json.loads(line) for line in out.splitlines()] == want
    bad = json.loads(lines[0])
    bad["action"] = {"Cut": -1.0}
    path.write_text("\n".join(lines + [json.dumps(bad)]) + "\n", encoding="utf-8")
    code, out, err = run(capsys, "commands", str(path), "--json")
    assert code == 2 and out == "" and ":41" in err and "negative" in err and err.count("\n") == 1


def _random_sentences(n, seed):
    import random

    from reasoner.macfg import random_visual_sentence
    rng = random.Random(seed)
    return [random_visual_sentence(rng) for _ in range(n)]


def test_viterbi_trees_carry_their_printed_penn_brackets():
    """The 1-best path makes each tree's Penn brackets as it builds it: they are the brackets a
    tree without them prints, and the trees are the general k-best path's."""
    from reasoner.macfg import ViterbiParser
    parser = ViterbiParser()
    for vs in _random_sentences(60, 5):
        best = parser.parse(vs)[0]
        again = parse_tree(best.tree.to_penn())
        assert again == best.tree and again.to_penn() == best.tree.to_penn() == _penn(best.tree, False)
        general = parser.parse(vs, k=1, beam=float("inf"))[0]   # the general chart (no shortcut)
        assert general.tree == best.tree and general.log_probability == best.log_probability


def test_literal_cells_are_per_parser_and_the_computed_ones():
    from reasoner.macfg import ViterbiParser
    from reasoner.macfg.viterbi import Position
    parser = ViterbiParser()
    for pos in parser._literals.values():
        cell = parser._literal_cells[id(pos)]
        assert cell == {lhs: entries[0] for lhs, entries in parser._lexical(pos, 1).items()}
    # an equal literal position made by the caller is not the parser's: it is computed, the same
    words = ["LeftHand", Position.word("PoS"), "knife", "Cut", Position.word("RightHand"), "PoS", "tofu"]
    assert parser.parse(words) == parser.parse(words, k=1, beam=float("inf"))


def test_reverse_parse_shares_commands_and_refuses_bad_names_every_time():
    from reasoner.errors import ValidationError
    from reasoner.macfg import ViterbiParser, reverse_parse
    from reasoner.macfg.commands import _command
    from reasoner.observations import Command
    parser = ViterbiParser()
    for vs in _random_sentences(30, 6):
        tree = parser.parse(vs)[0].tree
        first, second = reverse_parse(tree, grammar=parser.grammar), reverse_parse(tree, grammar=parser.grammar)
        assert first == second and all(a is b for a, b in zip(first, second))
        assert [Command.parse(str(c)) for c in first] == first
    for _ in range(2):
        with pytest.raises(ValidationError, match="argument 'my knife' is not a name"):
            _command("Cut", ("my knife", "tofu"))


def test_commands_cli_refuses_a_label_that_is_no_name(tmp_path, capsys):
    vs = _random_sentences(1, 7)[0]
    record = json.loads(vs.model_dump_json(exclude={"type"}))
    record["left_object"] = {"my knife": 1.0}
    path = tmp_path / "vs.jsonl"
    path.write_text(json.dumps(record) + "\n" + json.dumps(record) + "\n", encoding="utf-8")
    code, out, err = run(capsys, "commands", str(path), "--json")
    assert code == 2 and out == "" and "sentence 1" in err and "'my knife' is not a name" in err
    assert err.count("\n") == 1


def test_layout_template_gives_the_charts_tree_and_score():
    """A visual sentence's layout has one derivation under the shipped grammar: its tree and its
    score, added up in the chart's order, are the chart's (the very same float)."""
    from reasoner.macfg import ViterbiParser
    parser = ViterbiParser()
    sentences = _random_sentences(200, 8)
    assert parser._layout_template(parser.positions(sentences[0])) is not None
    chart_only = ViterbiParser()
    for vs in sentences:
        chart_only._templates[tuple(p.slot if p.slot is not None else id(p)
                                    for p in chart_only.positions(vs))] = None
        ours, theirs = parser.parse(vs)[0], chart_only.parse(vs)[0]
        assert ours.tree == theirs.tree and ours.log_probability == theirs.log_probability
        assert ours.tree.to_penn() == theirs.tree.to_penn()


def test_an_ambiguous_layout_has_no_template():
    from reasoner.macfg import ViterbiParser
    from reasoner.macfg.grammar import parse_grammar
    grammar = parse_grammar("""start S
sentence @left_object @action @right_object
S -> X C [0.5] | A Y [0.5]
X -> A B [1.0]
Y -> B C [1.0]
A -> @left_object
B -> @action
C -> @right_object
""")
    parser = ViterbiParser(grammar)
    for vs in _random_sentences(20, 9):
        assert parser._layout_template(parser.positions(vs)) is None
        best = parser.parse(vs)[0]
        general = parser.parse(vs, k=1, beam=float("inf"))[0]
        assert best.tree == general.tree and best.log_probability == general.log_probability


@settings(max_examples=200, deadline=None)
@given(st.text(), st.floats(allow_nan=True, allow_infinity=True), st.lists(st.text(), max_size=4))
def test_commands_json_line_is_json_dumps(tree, probability, commands):
    from reasoner.macfg.cli import _json_line
    want = json.dumps({"tree": tree, "probability": probability, "commands": commands}) + "\n"
    assert _json_line(tree, probability, commands) == want


_MASSES = st.sampled_from([0.0, 0.25, 0.5, 0.5, 1.0, 1e-300, 3.0])


def _belief_of(labels):
    return st.lists(_MASSES, min_size=len(labels), max_size=len(labels)).filter(lambda ms: sum(ms) > 0).map(
        lambda ms: dict(zip(labels, ms)))


@settings(max_examples=300, deadline=None)
@given(_belief_of(["PoS", "PrL", "Rest"]), _belief_of(["knife", "bowl", "tofu"]), _belief_of(["Cut", "Stir"]),
       st.one_of(_belief_of(["PrS", "PoL"]), _belief_of(["power_small", "PoS", "rest"])), _belief_of(["tofu", "knife"]))
def test_visual_sentences_read_off_their_beliefs_are_the_charts(lg, lo, ac, rg, ro):
    """The 1-best parse of a visual sentence read from its beliefs by the layout's one derivation
    (ties, zero masses, grasp synonyms) is the chart's: the same tree and the same float."""
    from reasoner.macfg import ViterbiParser
    from reasoner.observations import Belief, VisualSentence
    vs = VisualSentence(left_grasp=Belief(lg), left_object=Belief(lo), action=Belief(ac),
                        right_grasp=Belief(rg), right_object=Belief(ro))
    parser = ViterbiParser()
    parser.parse(_random_sentences(1, 3)[0])          # finds the layout's derivation
    assert parser._visual_template
    fast = parser.parse(vs)
    chart = parser.parse(vs, k=1, beam=float("inf"))  # the general chart
    positions = parser.parse(parser.positions(vs))    # positions, not a visual sentence
    assert [(p.tree, p.log_probability) for p in fast] == [(p.tree, p.log_probability) for p in chart] \
        == [(p.tree, p.log_probability) for p in positions]
    assert [p.tree.to_penn() for p in fast] == [p.tree.to_penn() for p in chart]


def test_reverse_parser_is_reverse_parse():
    from reasoner.macfg import ViterbiParser, load_grammar, reverse_parse
    from reasoner.macfg.commands import reverse_parser
    from reasoner.macfg.tree import Forest
    grammar = load_grammar("pmacfg")
    parser, reverse = ViterbiParser(grammar), reverse_parser(grammar)
    trees = [parser.parse(vs)[0].tree for vs in _random_sentences(50, 11)]
    for tree in trees:
        assert reverse(tree) == reverse_parse(tree, grammar=grammar)
    assert reverse(Forest(tuple(trees[:3]))) == reverse_parse(Forest(tuple(trees[:3])), grammar=grammar)
