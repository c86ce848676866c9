"""Grammar files: shipped grammars load, print and re-parse; validation names the problem."""
import pytest

from reasoner.errors import GrammarError
from reasoner.macfg import MACFG, PMACFG, Symbol, load_grammar, parse_grammar


def test_shipped_grammars_are_the_spec_rules():
    g = MACFG()
    assert g.start == "HP" and not g.probabilistic
    assert [str(r) for r in g.rules] == ["AP -> A O", "AP -> A HP", "HP -> H AP", "HP -> HP AP",
                                         "H -> @hand", "A -> @action", "O -> @object"]
    p = PMACFG()
    assert p.probabilistic
    assert {str(r) for r in p.rules_for("AP")} == {"AP -> G1 O1 [0.25]", "AP -> G2 O2 [0.25]",
                                                    "AP -> A O2 [0.25]", "AP -> A HP [0.25]"}
    assert [str(s) for s in p.sentence] == ["'LeftHand'", "@left_grasp", "@left_object", "@action",
                                            "'RightHand'", "@right_grasp", "@right_object"]


@pytest.mark.parametrize("name", ["macfg", "pmacfg"])
def test_printed_grammar_parses_back_equal(name):
    g = load_grammar(name)
    assert parse_grammar(str(g)) == g
    assert str(parse_grammar(str(g))) == str(g)


def test_grammar_from_file(tmp_path):
    path = tmp_path / "g.macfg"
    path.write_text("# a comment\nstart S\nS -> X Y\nX -> 'x'\nY -> @y  # trailing comment\n")
    g = load_grammar(path)
    assert g.source == str(path)
    assert g.preterminal_of_word("x") == "X" and g.preterminal_of_slot("y") == "Y"


@pytest.mark.parametrize("text, message", [
    ("start HP\nHP -> H AP\nH -> @hand\n", "'AP' in 'HP -> H AP' has no rules"),
    ("start HP\nHP -> H O\nH -> @hand\nO -> @object\nX -> @x\n", "X not reachable"),
    ("start HP\nHP -> H O [0.5]\nH -> @hand\nO -> @object\n", "sum to 0.5, not 1"),
    ("start HP\nHP -> H O [0.5] | O H\nH -> @hand\nO -> @object\n", "has no probability"),
    ("start HP\nHP -> H\nH -> @hand\n", "unary rule"),
    ("start HP\nHP -> H O O\nH -> @hand\nO -> @object\n", "has 3 symbols"),
    ("HP -> H O\nH -> @hand\nO -> @object\n", "no 'start SYMBOL' line"),
    ("start Q\nHP -> H O\nH -> @hand\nO -> @object\n", "start symbol 'Q' has no rules"),
    ("start HP\nHP -> H O [1]\nH -> @hand [1]\nO -> @object\n", "takes its probabilities from the observation"),
])
def test_validation_errors(text, message):
    with pytest.raises(GrammarError, match=message):
        parse_grammar(text, source="bad.macfg")


def test_syntax_error_has_location_and_caret():
    with pytest.raises(GrammarError) as info:
        parse_grammar("start HP\nHP -> H ( AP\n", source="bad.macfg")
    err = info.value
    assert (err.source, err.line, err.column) == ("bad.macfg", 2, 9)
    assert "^" in str(err)


def test_extension_without_code_a_third_effector():
    g = MACFG().with_rules("H -> 'Gripper'")
    assert g.preterminal_of_word("Gripper") == "H"
    assert Symbol("terminal", "Gripper") in [r.rhs[0] for r in g.rules_for("H")]
    with pytest.raises(GrammarError):
        MACFG().with_rules("HP -> E AP")  # E has no rules


def test_unknown_shipped_grammar():
    with pytest.raises(GrammarError, match="no shipped grammar"):
        load_grammar("nonesuch")


def test_binary_rules_take_nonterminals_only():
    with pytest.raises(GrammarError, match="mixes terminals"):
        parse_grammar("start HP\nHP -> H 'x'\nH -> @hand\n")
