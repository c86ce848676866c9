from dataclasses import FrozenInstanceError
from pathlib import Path

import pytest

from reasoner import logic
from reasoner.ccg import Lexicon, parse_category
from reasoner.errors import CCGParseError, LexiconError, MirrorError, ParseError

SEED = Path(__file__).resolve().parents[2] / "corpora" / "maniac" / "seed.ccg"

SMALL = r"""
# a small lexicon with every kind of statement
combinators > < >B <B
type N : e
type NP : e
type AP : t
start AP
unary N => NP
rule >B @ -0.25
knife := N : knife
cucumber := N : cucumber          # trailing comment
cut := (AP\NP)/NP : \y.\x.(cut(x,y) -> divided(y)) @ 1.5
cut := (AP\NP)/NP : \y.\x.slice(x,y) @ -0.5
"type" := N : type_
generator /object_[0-9]+/ := N : <lower> @ -1.0
"""


@pytest.fixture(scope="module")
def seed():
    return Lexicon.load(SEED)


def test_small_lexicon_statements():
    lex = Lexicon.from_text(SMALL)
    assert lex.rules == (">", "<", ">B", "<B")
    assert [str(c) for c in lex.starts] == ["AP"]
    assert [u.name for u in lex.unary] == ["N=>NP"]
    assert lex.rule_weight == {">B": -0.25}
    cuts = lex.entries_for("cut")
    assert [e.weight for e in cuts] == [1.5, -0.5]
    assert str(cuts[0].semantics) == str(logic.parse(r"\y.\x.(cut(x,y) -> divided(y))"))
    assert str(cuts[0].semantic_type) == "<e,<e,t>>"
    assert lex.entries_for("type")[0].category == parse_category("N")
    gen = lex.lookup("object_014")[0]
    assert (gen.word, str(gen.semantics), gen.weight, gen.generator) == \
        ("object_014", "object_014", -1.0, "object_[0-9]+")
    assert lex.entries_for("Knife") == lex.entries_for("knife")  # case-insensitive fallback


def test_round_trip_is_lossless(seed):
    for lex in (seed, Lexicon.from_text(SMALL)):
        again = Lexicon.from_text(lex.to_text())
        assert again == lex
        assert again.to_text() == lex.to_text()


def test_save_and_load(tmp_path, seed):
    path = seed.save(tmp_path / "copy.ccg")
    assert Lexicon.load(path) == seed


def test_seed_contents(seed):
    for word in ["chopping", "cutting", "stirring", "take_down", "put_on_top", "hiding",
                 "pushing", "uncover", "chop", "cut", "stir", "hide", "push"]:
        (entry,) = [e for e in seed.entries_for(word) if str(e.category) == "(AP\\NP)/NP"]
        assert entry.word == word and str(entry.semantic_type) == "<e,<e,t>>"
        head, _ = logic.uncurry(logic.strip_lambdas(entry.semantics)[1].left
                                if isinstance(logic.strip_lambdas(entry.semantics)[1], logic.Imp)
                                else logic.strip_lambdas(entry.semantics)[1])
        assert head == logic.Const(word)   # the predicate follows the word
    for obj in ["knife", "cucumber", "hand", "cleaver", "spatula", "bucket", "ball", "box",
                "whisk", "peanutbutter", "yogurt"]:
        assert any(str(e.category) == "N" and str(e.semantics) == obj for e in seed.entries_for(obj))


def test_immutable_style(seed):
    bigger = seed.add("mango", "N", "mango", weight=0.5)
    assert bigger is not seed and len(bigger.entries) == len(seed.entries) + 1
    assert not seed.entries_for("mango")
    assert bigger.entries_for("mango")[0].weight == 0.5
    reweighted = bigger.with_weights({bigger.entries_for("mango")[0]: 2.0})
    assert reweighted.entries_for("mango")[0].weight == 2.0 and bigger.entries_for("mango")[0].weight == 0.5
    with pytest.raises(FrozenInstanceError):
        seed.entries = ()
    with pytest.raises(LexiconError, match="category implies e"):
        seed.add("mango", "N", r"\x.mango(x)")


def test_includes(tmp_path):
    (tmp_path / "objects.ccg").write_text("type N : e\nknife := N : knife\n")
    (tmp_path / "main.ccg").write_text('include "objects.ccg"\ntype AP : t\n'
                                       "dull := AP/N : \\x.dull(x)\n")
    lex = Lexicon.load(tmp_path / "main.ccg")
    assert {e.word for e in lex.entries} == {"knife", "dull"}
    (tmp_path / "a.ccg").write_text('include "b.ccg"\n')
    (tmp_path / "b.ccg").write_text('include "a.ccg"\n')
    with pytest.raises(LexiconError, match="include cycle"):
        Lexicon.load(tmp_path / "a.ccg")


def test_malformed_category_position(tmp_path):
    path = tmp_path / "bad.ccg"
    path.write_text("knife := N : knife\ncut := (AP\\NP/NP : \\y.\\x.cut(x,y)\n")
    with pytest.raises(ParseError) as err:
        Lexicon.load(path)
    e = err.value
    assert (e.source, e.line) == (str(path), 2) and e.column >= 15
    assert f"{path}:2:" in str(e) and "^" in str(e)


def test_malformed_semantics_position():
    with pytest.raises(ParseError) as err:
        Lexicon.from_text("type N : e\nknife := N : knife(\n", source="s.ccg")
    e = err.value
    assert e.line == 2 and e.column > 14 and "s.ccg:2:" in str(e)


def test_type_clash_names_both_types():
    # .ccg files read binder bodies with wide scope: the λ-prefix covers the implication
    text = "type N : e\ntype NP : e\ntype AP : t\ncut := (AP\\NP)/NP : \\y.\\x.cut(x,y) -> divided(y)\n"
    (entry,) = Lexicon.from_text(text, source="t.ccg").entries
    assert str(entry.semantics) == "\\y x.(cut(x,y) -> divided(y))"
    text = "type N : e\ntype NP : e\ntype AP : t\ncut := (AP\\NP)/NP : (\\y.\\x.cut(x,y)) -> divided(y)\n"
    with pytest.raises(LexiconError) as err:
        Lexicon.from_text(text, source="t.ccg")
    msg = str(err.value)
    assert "t.ccg:4" in msg and "needs type t" in msg
    with pytest.raises(LexiconError) as err:
        Lexicon.from_text("type N : e\nknife := N : \\x.knife(x)\n", source="t.ccg")
    msg = str(err.value)
    assert "t.ccg:2" in msg and "has type <" in msg and "category implies e" in msg


def test_unknown_token_lists_near_matches(seed):
    plain = seed.without_entries(lambda e: False)
    no_gen = Lexicon(entries=plain.entries, rules=plain.rules, starts=plain.starts,
                     atom_types=plain.atom_types, unary=plain.unary)
    with pytest.raises(CCGParseError) as err:
        no_gen.lookup("cucumbr")
    assert "no lexical entry for 'cucumbr'" in str(err.value) and "cucumber" in str(err.value)


def test_nltk_notation():
    lex = Lexicon.from_text(r"""
        :- S, NP, N   # the first primitive is the target
        Det :: NP/N
        the => Det {\x.the(x)}
        dog => N {dog}
        barks => S\NP[sg] {\x.bark(x)}
        and => var\.,var/.,var {\P Q x.(P(x) & Q(x))}
    """)
    assert [str(c) for c in lex.starts] == ["S"]
    assert str(lex.entries_for("the")[0].category) == "NP/N"
    assert str(lex.entries_for("barks")[0].category) == "S\\NP[sg]"
    assert str(lex.entries_for("and")[0].category) == "(var\\.,var)/.,var"
    assert Lexicon.from_text(lex.to_text()) == lex
    with pytest.raises(LexiconError, match="neither a family nor a primitive"):
        Lexicon.from_text(":- S, NP\nfoo => VP\n")


def test_bad_input_is_a_mirror_error(tmp_path):
    with pytest.raises(MirrorError, match="no such file"):
        Lexicon.load(tmp_path / "missing.ccg")
    with pytest.raises(LexiconError, match="unknown combinator"):
        Lexicon.from_text("combinators > < >Q\n")
    with pytest.raises(ParseError):
        Lexicon.from_text("knife N knife\n")


def test_typed_constants_with_an_at_sign_round_trip():
    """GeoQuery's typed constants are written name@type (river@Lr_tR): an '@' not followed by
    a number is part of the semantics, so a learned GeoQuery lexicon reads back from its text."""
    text = ("rivers := N : river@Lr_tR @ 1.5\n"
            "big := N/N : \\f x.(f(x) & major@Llo_tR(x)) @-0.5\n"
            "small := N/N : \\f.f @ .25\n")
    lex = Lexicon.from_text(text)
    assert [(str(e.semantics), e.weight) for e in lex.entries] == [
        ("river@Lr_tR", 1.5), (r"\f x.(f(x) & major@Llo_tR(x))", -0.5), (r"\f.f", 0.25)]
    assert Lexicon.from_text(lex.to_text()) == lex
