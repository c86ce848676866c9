"""Trees and forests: Penn brackets (with ids), JSON, drawing, DOT, networkx; the tree bank."""
import pytest
from hypothesis import given, settings, strategies as st

from reasoner.errors import ParseError
from reasoner.macfg import (Forest, Tree, Treebank, episode_from_parser, format_treebank, parse_forest,
                            parse_tree, parse_treebank, parse_triplets, read_treebank, write_treebank)
from reasoner.streams import read_triplets

from pathlib import Path

SEQUENCES = Path(__file__).resolve().parents[2] / "corpora" / "sequences"
LAB = ["sandwich", "eggplant", "bread", "saw_plank", "assemble_plank"]

labels = st.sampled_from(["HP", "AP", "H", "A", "O", "G1", "O2"])
words = st.from_regex(r"[A-Za-z][A-Za-z0-9_]{0,6}", fullmatch=True)
ids = st.one_of(st.none(), st.integers(0, 999))
trees = st.recursive(
    st.builds(lambda l, w, i: Tree(l, (w,), i), labels, words, ids),
    lambda kids: st.builds(lambda l, cs, i: Tree(l, tuple(cs), i), labels, st.lists(kids, min_size=1, max_size=3), ids),
    max_leaves=12)


@settings(max_examples=150, deadline=None)
@given(trees)
def test_penn_and_json_round_trip(tree):
    assert parse_tree(tree.to_penn(ids=True)) == tree
    assert parse_tree(tree.to_penn()) == tree.strip_ids()
    assert Tree.from_json(tree.to_json()) == tree
    g = tree.to_networkx()
    assert g.number_of_nodes() == len(list(tree.subtrees())) + len(tree.leaves())
    assert g.number_of_edges() == g.number_of_nodes() - 1


@settings(max_examples=60, deadline=None)
@given(st.lists(trees, max_size=4))
def test_forest_round_trips(ts):
    f = Forest(tuple(ts))
    assert parse_forest(f.to_penn(ids=True)) == f
    assert parse_forest(f.to_penn(ids=True, dummy=True)) == f
    assert Forest.from_json(f.to_json()) == f


def test_penn_with_ids_and_drawing():
    t = parse_tree("(HP.5 (H.1 LeftHand) (AP.4 (A.3 Grasp1) (O.2 Knife)))")
    assert t.label == "HP" and t.id == 5 and t.children[0] == Tree("H", ("LeftHand",), 1)
    assert str(t) == "(HP (H LeftHand) (AP (A Grasp1) (O Knife)))"
    assert t.draw(ids=True) == "HP.5\n├── H.1 LeftHand\n└── AP.4\n    ├── A.3 Grasp1\n    └── O.2 Knife"
    assert t.leaves() == ["LeftHand", "Grasp1", "Knife"]
    assert t.words == {"LeftHand", "Grasp1", "Knife"}


def test_dot_export_is_a_graphviz_digraph():
    dot = parse_forest("(H LeftHand) (O Kn\"ife)").to_dot(name="f")
    assert dot.startswith("digraph f {") and dot.rstrip().endswith("}")
    assert 'label="Kn\\"ife"' in dot and dot.count("->") == 2


def test_networkx_graph_of_a_forest_has_one_component_per_tree():
    import networkx as nx
    f = parse_forest("(HP (H LeftHand) (AP (A Grasp1) (O Knife))) (O Bread)")
    g = f.to_networkx()
    assert nx.number_weakly_connected_components(g) == 2
    assert {d["word"] for _, d in g.nodes(data=True) if d["word"]} == {"LeftHand", "Grasp1", "Knife", "Bread"}


@pytest.mark.parametrize("text", ["(HP (H x)", "HP (H x))", "(HP (H x)) )", "(DUMMY x)"])
def test_bad_brackets(text):
    with pytest.raises(ParseError):
        parse_forest(text)


def test_tree_json_errors():
    with pytest.raises(ParseError):
        Tree.from_json({"children": []})
    with pytest.raises(ParseError):
        Tree.from_json("{not json")


def test_treebank_round_trip_is_lossless(tmp_path):
    from reasoner.macfg import OnlineParser
    from reasoner.observations import Belief, Triplet
    parser = OnlineParser(lenient=True)
    parser.feed(Triplet(subject="LeftHand", action="Grasp", patient="Knife", start=3, end=9,
                        beliefs={"grasp": Belief({"PoS": 0.9, "PrS": 0.1})}))
    parser.feed(Triplet(subject="Knife", action="FinishedSaw", patient="Plank"))
    bank = Treebank((episode_from_parser("odd_one", parser, {"note": 'with "quotes" and ünïcode'}),
                     episode_from_parser("eggplant", parse_triplets(read_triplets(SEQUENCES / "eggplant.txt")))))
    text = format_treebank(bank)
    again = parse_treebank(text)
    assert again == bank and format_treebank(again) == text
    assert again["odd_one"].entries[1].error.startswith("observation 1 (Knife FinishedSaw Plank)")
    assert again["odd_one"].entries[0].observation.beliefs["grasp"].argmax() == "PoS"
    write_treebank(tmp_path / "x.treebank", bank)
    assert read_treebank(tmp_path / "x.treebank") == bank


def test_shipped_lab_treebank_is_what_the_parser_produces():
    bank = read_treebank(SEQUENCES / "lab.treebank")
    assert bank.names() == LAB
    for name in LAB:
        parser = parse_triplets(read_triplets(SEQUENCES / f"{name}.txt"))
        assert bank[name].forests() == parser.forests(), name
        assert [str(t) for t in bank[name].triplets()] == [str(s.observation) for s in parser.history]
    # every sequence ends with every hand and object as a separate leaf
    for name in LAB:
        assert all(t.is_preterminal for t in bank[name].forests()[-1])


def test_treebank_syntax_error_has_a_line():
    with pytest.raises(ParseError) as info:
        parse_treebank("episode a\n0 LeftHand Grasp Knife => (HP\nend\n", source="bad.treebank")
    assert info.value.source == "bad.treebank" and info.value.line == 2
    with pytest.raises(ParseError, match="used twice"):
        parse_treebank("episode a\nend\nepisode a\nend\n")


def test_episode_names_are_checked_and_made_from_file_stems():
    from reasoner.errors import ValidationError
    from reasoner.macfg.treebank import TreebankEpisode, episode_name
    with pytest.raises(ValidationError, match="not a name"):
        TreebankEpisode("my episode")
    assert episode_name("my episode.v2") == "my_episode_v2" and episode_name("3rd") == "e_3rd"
