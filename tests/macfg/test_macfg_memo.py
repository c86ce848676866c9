"""Issue 26: what the `mirror commands` path remembers between sentences gives what computing
afresh gives — the Viterbi layout plan's shared subtrees and its one-expression scorer, the
reverse parser's memo of subtrees, the commands built from checked parts — and the garbage
collector is left as it was found."""
import gc
import json
import random

import pytest

from reasoner.cli import main
from reasoner.errors import MACFGError
from reasoner.macfg import ViterbiParser, random_visual_sentence, reverse_parse
from reasoner.macfg import commands as commands_module
from reasoner.macfg import viterbi as viterbi_module
from reasoner.macfg.commands import _Reverse, action_labels
from reasoner.macfg.tree import Tree, parse_tree


def _sentences(n, seed):
    rng = random.Random(seed)
    return [random_visual_sentence(rng) for _ in range(n)]


def _fresh_reverse(tree, grammar):
    """Reverse parsing with a new reverse parser (an empty memo)."""
    return _Reverse(None, None, action_labels(grammar)).commands(tree)


@pytest.mark.parametrize("memo", [2, 4096])
def test_planned_trees_and_scores_are_the_charts(memo, monkeypatch):
    monkeypatch.setattr(viterbi_module, "_MEMO", memo)   # a small memo is cleared again and again
    parser, chart_only = ViterbiParser(), ViterbiParser()
    for vs in _sentences(150, 21):
        key = tuple(p.slot if p.slot is not None else id(p) for p in chart_only.positions(vs))
        chart_only._templates[key] = None   # this parser uses the chart for every layout
        ours, theirs = parser.parse(vs)[0], chart_only.parse(vs)[0]
        assert ours.tree == theirs.tree and ours.log_probability == theirs.log_probability
        assert ours.tree.to_penn() == theirs.tree.to_penn() == str(parse_tree(theirs.tree.to_penn()))


def test_planned_subtrees_are_shared_and_equal_to_fresh_ones():
    parser = ViterbiParser()
    a, b = _sentences(2, 22)
    b = b.model_copy(update={"left_grasp": a.left_grasp, "left_object": a.left_object})
    left_a, left_b = parser.parse(a)[0].tree.children[0], parser.parse(b)[0].tree.children[0]
    assert left_a is left_b   # the same words under the same node of the plan: one subtree
    assert left_a == parse_tree(left_a.to_penn())


@pytest.mark.parametrize(("n", "planned"), [(41, True), (45, False)])
def test_a_layout_nested_too_deeply_for_one_expression_is_left_to_the_chart(n, planned):
    from reasoner.macfg.grammar import parse_grammar
    # a right-branching chain of n slots nests n - 1 levels deep: 40 are written as one expression
    rules = [f"S{i} -> X{i} S{i + 1} [1.0]" for i in range(n - 2)] + [f"S{n - 2} -> X{n - 2} X{n - 1} [1.0]"]
    rules += [f"X{i} -> @action" for i in range(n)]
    grammar = parse_grammar("start S0\nsentence " + " ".join(["@action"] * n) + "\n" + "\n".join(rules) + "\n")
    parser = ViterbiParser(grammar)
    vs = _sentences(1, 23)[0]
    assert (parser._layout_template(parser.positions(vs)) is not None) == planned
    best, general = parser.parse(vs)[0], parser.parse(vs, k=1, beam=float("inf"))[0]
    assert best.tree == general.tree and best.log_probability == general.log_probability


@pytest.mark.parametrize("memo", [1, 4096])
def test_reverse_parse_memo_gives_what_a_fresh_parser_gives(memo, monkeypatch):
    monkeypatch.setattr(commands_module, "_MEMO", memo)
    parser = ViterbiParser()
    trees = [parser.parse(vs)[0].tree for vs in _sentences(120, 24)]
    for t in trees + trees[:20]:   # again: every subtree is in the memo now (or was cleared)
        assert reverse_parse(t, grammar=parser.grammar) == _fresh_reverse(t, parser.grammar)


def test_reverse_parse_memo_holds_its_trees_and_refuses_bad_ones_every_time():
    grammar = ViterbiParser().grammar
    bad = parse_tree("(HP (A Cut) (O1 knife) (O2 tofu))")
    for _ in range(2):
        with pytest.raises(MACFGError, match="cannot reverse-parse"):
            reverse_parse(bad, grammar=grammar)
    # trees equal in value but distinct objects get the same commands; a tree gone from memory
    # cannot be mistaken for a new one at its address (the memo holds the tree it answers for)
    text = "(HP (HP (H LeftHand) (AP (G1 PoS) (O1 knife))) (AP (A Cut) (HP (H RightHand) (AP (G2 PrS) (O2 tofu)))))"
    first = reverse_parse(parse_tree(text), grammar=grammar)
    for _ in range(50):
        other = parse_tree(text.replace("knife", "fork"))
        assert [str(c) for c in reverse_parse(other, grammar=grammar)] == [
            "Grasp_PoS(LeftHand, fork)", "Grasp_PrS(RightHand, tofu)", "Cut(fork, tofu)"]
    assert reverse_parse(parse_tree(text), grammar=grammar) == first


def test_reverse_parse_with_grasp_types_is_not_shared():
    tree = Tree.make("HP", (parse_tree("(H LeftHand)"), parse_tree("(AP (A Grasp1) (O knife))")))
    types = {"Grasp1": "PoS"}
    assert [str(c) for c in reverse_parse(tree, grasp_types=types)] == ["Grasp_PoS(LeftHand, knife)"]
    types["Grasp1"] = "PrL"   # the caller's mapping changed: the answer follows it
    assert [str(c) for c in reverse_parse(tree, grasp_types=types)] == ["Grasp_PrL(LeftHand, knife)"]
    with pytest.raises(MACFGError, match="no grasp type"):
        reverse_parse(tree)


def test_commands_leave_the_garbage_collector_unfrozen(tmp_path, capsys):
    path = tmp_path / "s.jsonl"
    path.write_text("".join(vs.model_dump_json(exclude={"type"}) + "\n" for vs in _sentences(5, 25)), encoding="utf-8")
    before = gc.get_freeze_count()
    assert main(["commands", str(path), "--json"]) == 0
    out = capsys.readouterr().out
    assert len(out.splitlines()) == 5 and all("commands" in json.loads(line) for line in out.splitlines())
    assert gc.get_freeze_count() == before
    path.write_text('{"left_grasp": {"PoS": -1}}\n', encoding="utf-8")
    assert main(["commands", str(path), "--json"]) == 2
    capsys.readouterr()
    assert gc.get_freeze_count() == before
    trip = tmp_path / "t.txt"
    trip.write_text("LeftHand Grasp Knife\nKnife Cut Tofu\n", encoding="utf-8")
    assert main(["trees", str(trip)]) == 0 and gc.get_freeze_count() == before


def test_positions_by_the_parsers_layout_are_sentence_positions():
    from reasoner.errors import ValidationError
    from reasoner.macfg.viterbi import sentence_positions
    from reasoner.observations import Belief
    parser = ViterbiParser()
    sentences = _sentences(40, 26)
    sentences.append(sentences[0].model_copy(update={"left_grasp": Belief({"power_small": 0.25, "PoS": 0.25, "rest": 0.5})}))
    for vs in sentences:
        ours = parser.positions(vs)
        assert ours == sentence_positions(vs, parser.grammar, parser._literals)
        assert [p.slot for p in ours] == [None, "left_grasp", "left_object", "action", None, "right_grasp", "right_object"]
    assert parser.positions(sentences[-1])[1].belief == Belief({"PoS": 0.5, "Rest": 0.5})
    bad = sentences[0].model_copy(update={"right_grasp": Belief({"sideways": 1.0})})
    with pytest.raises(ValidationError, match="right_grasp: unknown robot grasp type 'sideways'"):
        parser.positions(bad)


def test_argmax_ties_go_to_the_first_label():
    from reasoner.observations import Belief
    parser = ViterbiParser()
    vs = _sentences(1, 27)[0].model_copy(update={"left_object": Belief({"apple": 0.5, "bowl": 0.5}),
                                                "action": Belief({"Cut": 0.2, "Peel": 0.4, "Pour": 0.4})})
    best = parser.parse(vs)[0]
    assert "(O1 apple)" in best.tree.to_penn() and "(A Peel)" in best.tree.to_penn()
    general = parser.parse(vs, k=1, beam=float("inf"))[0]
    assert best.tree == general.tree and best.log_probability == general.log_probability
