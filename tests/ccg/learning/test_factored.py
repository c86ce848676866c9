"""The factored lexicon (lexemes × templates) and the IBM Model 1 association, on inline data."""
from reasoner.ccg.beam import SKIP
from reasoner.ccg.category import parse_category
from reasoner.spf import TypeHierarchy, read_examples, read_logical_form, same_meaning
from reasoner.ccg.cooccurrence import association, ibm_model1
from reasoner.ccg.factored import (FactoredLexicon, Lexeme, factor, instantiate, shape,
                                   slot_constants)
from reasoner.ccg.lexicon import LexicalEntry
from reasoner.ccg.online import parse
from reasoner.spf.types import constant_type

H = TypeHierarchy.parse("(\n(i e)\n(lo e)\n(s lo)\n(c lo)\n(r lo)\n)")


def lf(text):
    return read_logical_form(text, H)


def entry(words, cat, text):
    return LexicalEntry(words, parse_category(cat), lf(text), provenance="seed")


def test_shape_writes_every_subtype_of_e_as_e():
    loc = lf("loc:<lo,<lo,t>>").name
    assert shape(constant_type(loc)) == "<e,<e,t>>"
    assert shape(constant_type(lf("texas:s").name)) == "e"


def test_factor_abstracts_domain_constants_and_keeps_logical_ones():
    e = entry("largest", "NP/N",
              "(lambda $0:<e,t> (argmax:<<e,t>,<<e,i>,e>> $0 size:<lo,i>))")
    lx, t = factor(e)
    assert lx.words == ("largest",) and len(lx.constants) == 1
    assert lx.constants[0].startswith("size@")
    assert t.shapes == ("<e,e>",) and "argmax" in str(t.meaning) and "slot0" in str(t.meaning)
    back = instantiate(lx, t)
    assert same_meaning(back.semantics, e.semantics) and back.category == e.category
    assert back.parts == (lx, t)


def test_slot_constants_are_in_preorder_and_distinct():
    m = lf("(lambda $0:e (and:<t*,t> (state:<s,t> $0) (next_to:<lo,<lo,t>> $0 texas:s)"
           " (state:<s,t> $0)))")
    names = [c.split("@")[0] for c in slot_constants(m)]
    assert names == ["state", "next_to", "texas"]


def test_instantiate_refuses_mismatched_shapes():
    _, t = factor(entry("rivers", "N", "river:<r,t>"))
    assert instantiate(Lexeme(("texas",), (lf("texas:s").name,)), t) is None


def test_a_lexeme_meets_every_template_of_its_shape():
    lex = FactoredLexicon.from_entries([
        entry("rivers", "N", "river:<r,t>"),
        entry("major", "N/N", "(lambda $0:<e,t> (lambda $1:e (and:<t*,t> ($0 $1) (major:<lo,t> $1))))"),
        entry("the", "N/N", "(lambda $0:<e,t> $0)"),
        entry("what", "S/N", "(lambda $0:<e,t> $0)"),
    ])
    # rivers learnt as N also reads as the N/N modifier that major taught
    cats = {str(e.category) for e in lex.phrase(("rivers",))}
    assert cats == {"N", "N/N"}
    # slot-free entries stay whole: "the" does not become "what"
    assert {str(e.category) for e in lex.phrase(("the",))} == {"N/N"}
    want = lf("(lambda $0:e (and:<t*,t> (river:<r,t> $0) (major:<lo,t> $0)))")
    items = parse(lex, "what the major rivers".split(), {SKIP: -5.0})
    assert items and same_meaning(items[0].sem, want)
    assert items[0].features()[SKIP] == 0
    # the parse counts lexeme and template features beside the entry
    feats = items[0].features()
    assert any(isinstance(f, Lexeme) and f.words == ("rivers",) for f in feats)


def test_with_entries_is_a_copy_and_candidates_are_new_lexemes():
    lex = FactoredLexicon.from_entries([entry("rivers", "N", "river:<r,t>")])
    target = lf("(lambda $0:e (and:<t*,t> (state:<s,t> $0) (river:<r,t> $0)))")
    cands = lex.candidate_lexemes(("states", "rivers"), target, max_words=1)
    assert Lexeme(("rivers",), (lf("river:<r,t>").name,)) not in cands   # known already
    assert Lexeme(("states",), (lf("state:<s,t>").name,)) in cands
    bigger = lex.with_entries(*lex.entries_for(cands))
    assert bigger is not lex and len(bigger.entries) > len(lex.entries)
    assert lex.phrase(("states",)) == ()


def test_ibm_model1_aligns_words_with_their_constants():
    pairs = [("rivers in texas".split(), ["river", "loc", "texas"]),
             ("rivers in ohio".split(), ["river", "loc", "ohio"]),
             ("cities in ohio".split(), ["city", "loc", "ohio"]),
             ("cities in texas".split(), ["city", "loc", "texas"])]
    t = ibm_model1(pairs, iterations=20)
    assert max(("river", "loc", "texas", "ohio", "city"), key=lambda c: t.get(("rivers", c), 0)) == "river"
    assert max(("river", "loc", "texas", "ohio", "city"), key=lambda c: t.get(("ohio", c), 0)) == "ohio"
    for w in ("rivers", "in", "ohio"):
        total = sum(p for (w2, _), p in t.items() if w2 == w)
        assert abs(total - 1.0) < 1e-9           # t(. | w) is a distribution


def test_association_reads_constants_from_examples():
    ex = read_examples("rivers in ohio\n(lambda $0:e (and:<t*,t> (river:<r,t> $0)"
                       " (loc:<lo,<lo,t>> $0 ohio:s)))\n", H).items
    t = association(ex)
    assert t and all(0 <= p <= 1 for p in t.values())
    assert ibm_model1([]) == {}
