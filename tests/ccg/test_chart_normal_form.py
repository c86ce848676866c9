"""The chart's normal form (Eisner 1996, see reasoner/ccg/chart.py): the same (category,
meaning up to α) at every root as the chart of all derivations, on the project's grammars and
corpora and NLTK's doctest grammars; the derivations it keeps are exactly the normal-form ones
of the full chart; probabilities sum over them; syntax-only charts keep every derivation."""
from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from reasoner.ccg import Lexicon, build_chart, derivations, parse
from reasoner.ccg import semantics as S
from reasoner.ccg.pccg import count_derivations

from .test_parse import WEIGHTED  # forward raising and composition, a unary rule

ROOT = Path(__file__).resolve().parents[2]
MANIAC = ROOT / "corpora" / "maniac"

# The benchmark's chained grammar (benchmarks/bench_ccg.py), NLTK notation, NLTK's rule set.
CHAINED = r"""
:- Seq, AP, NP
cut => (AP\NP)/NP {\y x.(cut(x,y) -> divided(y))}
cut => (Seq\NP)/NP {\y x.(cut(x,y) -> divided(y))}
stir => (AP\NP)/NP {\y x.stir(x,y)}
stir => (Seq\NP)/NP {\y x.stir(x,y)}
knife => NP {knife}
cucumber => NP {cucumber}
spoon => NP {spoon}
bowl => NP {bowl}
big => NP/NP {\x.big(x)}
red => NP/NP {\x.red(x)}
wet => NP/NP {\x.wet(x)}
before => (Seq\AP)/Seq {\g f.before(f,g)}
"""
CHAINED_SENTENCES = [
    "knife cut cucumber",
    "big red wet knife cut big cucumber",
    "knife stir bowl before spoon cut cucumber",
    "big knife cut red cucumber before wet spoon stir bowl",
    "knife cut cucumber before spoon stir bowl before big red bowl cut wet knife",
]



def roots(lex, tokens, rules=None, normal_form=None) -> set:
    ch = build_chart(lex, tokens, rules=rules, normal_form=normal_form)
    return {(str(r.cat), S.key(r.sem)) for r in ch.roots()}


def same_roots(lex, tokens, rules=None):
    nf, full = roots(lex, tokens, rules), roots(lex, tokens, rules, normal_form=False)
    assert nf == full, " ".join(tokens) if not isinstance(tokens, str) else tokens
    return nf


def maniac_sentences() -> list[tuple[str, ...]]:
    """Every training triplet and test chain of the MANIAC corpus, and the test chains'
    triplets joined by 'before' (up to four, 15 tokens)."""
    out = []
    for name in ("train.jsonl", "test_chains.jsonl"):
        for line in (MANIAC / name).read_text(encoding="utf-8").splitlines():
            rec = json.loads(line)
            if "tokens" in rec:
                out.append(tuple(rec["tokens"]))
            else:
                trips = [tuple(t["tokens"]) for t in rec["triplets"]]
                out.extend(trips)
                joined: tuple = ()
                for t in trips[:4]:
                    joined = joined + (("before",) if joined else ()) + t
                out.append(joined)
    return out


def test_maniac_roots_unchanged():
    lex = Lexicon.load(MANIAC / "seed.ccg")
    sentences = maniac_sentences()
    assert len(sentences) > 150 and max(len(s) for s in sentences) >= 11
    parsed = 0
    for toks in sentences:
        parsed += bool(same_roots(lex, toks))
    assert parsed == len(sentences)          # the seed parses the whole corpus


@pytest.mark.parametrize("rules", [None, ["nltk"], ["application", ">B", "<B"]])
def test_chained_grammar_roots_unchanged(rules):
    lex = Lexicon.from_text(CHAINED, notation="nltk")
    for text in CHAINED_SENTENCES:
        assert same_roots(lex, text.split(), rules)


def test_weighted_grammar_roots_unchanged():
    lex = Lexicon.from_text(WEIGHTED)
    for text in ["knife cut cucumber", "knife cut cucumber before spoon cut knife",
                 "spoon cut knife before knife cut cucumber before cucumber cut spoon"]:
        assert same_roots(lex, text)
        assert same_roots(lex, text, ["application", "composition", "raising"])


def test_nltk_doctest_grammars_roots_unchanged():
    pytest.importorskip("nltk")
    from .nltk_cases import our_rules, record
    cases = [c for name in ("ccg.doctest", "ccg_semantics.doctest") for c in record(name)
             if c.semantics and "persuade" not in c.tokens]
    assert cases
    for c in cases:
        lex = Lexicon.from_text(c.lexicon, notation="nltk")
        same_roots(lex, c.tokens, our_rules(c.nltk_rules))


def test_crossed_composition_under_modes_is_kept():
    """``(f >B g) >Bx h`` has no right-branching twin when f forbids crossing (``.``): the
    normal form does not constrain crossed composition, so the reading stays."""
    lex = Lexicon.from_text("f := X/.Y : \\y.f(y)\ng := Y/Z : \\z.g(z)\nh := Z\\W : \\w.h(w)\n")
    got = same_roots(lex, "f g h", [">B", ">Bx"])
    assert {c for c, _ in got} == {"X\\W"}


def _nf_ok(d) -> bool:
    """No ``>B`` result is the primary functor of ``>``/``>B``, nor a ``<B`` result that of
    ``<``/``<B``, anywhere in the derivation."""
    if len(d.children) == 2:
        left, right = d.children
        if d.rule in (">", ">B") and left.rule == ">B":
            return False
        if d.rule in ("<", "<B") and right.rule == "<B":
            return False
    return all(_nf_ok(c) for c in d.children)


def _tree(d):
    return (d.rule, str(d.category), S.key(d.semantics), d.span,
            tuple(_tree(c) for c in d.children))


@pytest.mark.parametrize("text, rules", [
    ("big red wet knife cut big cucumber", ["nltk"]),
    ("knife stir bowl before spoon cut cucumber", ["application", "composition"]),
    ("big red knife cut wet bowl", ["application", ">B", "<B", ">T", "<T"]),
])
def test_derivations_are_the_normal_form_ones(text, rules):
    """The chart's derivations are exactly the full chart's normal-form derivations."""
    lex = Lexicon.from_text(CHAINED, notation="nltk")
    nf = build_chart(lex, text.split(), rules=rules)
    full = build_chart(lex, text.split(), rules=rules, normal_form=False)
    kept = sorted(_tree(d) for r in nf.roots() for d in derivations(nf, r, limit=100_000))
    everything = [d for r in full.roots() for d in derivations(full, r, limit=100_000)]
    assert kept == sorted(_tree(d) for d in everything if _nf_ok(d))
    assert len(kept) < len(everything)               # spurious derivations were left out
    assert count_derivations(nf, nf.roots()) == len(kept)


def test_a_composition_chain_counts_once():
    lex = Lexicon.from_text(CHAINED, notation="nltk")
    toks = "big red wet knife cut big cucumber".split()
    (p,) = parse(lex, toks, k=None, rules=["application", "composition"])
    assert p.derivation_count == 1 and str(p.category) in ("AP", "Seq")
    full = build_chart(lex, toks, rules=["application", "composition"], normal_form=False)
    assert count_derivations(full, full.roots()) == 5 * 2   # bracketings of each NP


def test_probabilities_sum_over_normal_form_derivations():
    """P(L | M) = Σ over L's normal-form derivations of exp(score) / Z over all of them."""
    lex = Lexicon.from_text(WEIGHTED)
    sentence = "knife cut cucumber before spoon cut knife"
    ch = build_chart(lex, sentence)
    rw, unary = lex.rule_weight, {u.name: u.weight for u in lex.unary}
    rows = []
    for root in ch.roots():
        for d in derivations(ch, root, limit=1_000_000):
            assert _nf_ok(d)
            score, stack = 0.0, [d]
            while stack:
                n = stack.pop()
                score += n.entry.weight if n.rule == "lex" else rw.get(n.rule, unary.get(n.rule, 0.0))
                stack.extend(n.children)
            rows.append((S.key(root.sem), score))
    z = sum(math.exp(s) for _, s in rows)
    ps = parse(lex, sentence, k=None)
    assert len(ps) == len({k for k, _ in rows}) == 9
    for p in ps:
        want = sum(math.exp(s) for k, s in rows if k == S.key(p.semantics)) / z
        assert p.probability == pytest.approx(want, rel=1e-9)


def test_syntax_only_charts_keep_every_derivation():
    lex = Lexicon.from_text("big := NP/NP\nred := NP/NP\nknife := NP\n")
    toks, rules = "big red knife".split(), ["application", "composition"]
    every = build_chart(lex, toks, rules=rules)
    assert count_derivations(every, every.roots()) == 2     # (big red) knife, big (red knife)
    nf = build_chart(lex, toks, rules=rules, normal_form=True)
    assert count_derivations(nf, nf.roots()) == 1


def test_raised_application_is_the_plain_application():
    """The meaning pass computes ``(λF.F(a))(g)`` as ``g(a)`` (one β-reduction and type check
    for both twins): each such back's item has the meaning and a type the direct
    combination gives."""
    from reasoner.ccg import typecheck as tc
    lex = Lexicon.from_text(CHAINED, notation="nltk")
    toks = ["big", "knife", "cut", "red", "cucumber", "before", "spoon", "stir", "bowl"]
    ch = build_chart(lex, toks, typecheck=True)
    seen = 0
    for it in ch.items:
        for b in it.backs:
            if b.rule not in (">", "<"):
                continue
            left, right = b.children
            if b.rule == ">" and left.backs[0].rule == ">T":
                op = "app<"
            elif b.rule == "<" and right.backs[0].rule == "<T":
                op = "app>"
            else:
                continue
            seen += 1
            assert S.key(it.sem) == S.key(S.combine(op, left.sem, right.sem))
            assert tc.combine(op, left.info, right.info) is not None
    assert seen >= 4


def test_meaning_items_come_children_first():
    lex = Lexicon.load(MANIAC / "seed.ccg")
    ch = build_chart(lex, "knife cut cucumber before spoon stir bowl".split())
    assert ch.ordered and ch.items
    for it in ch.items:
        assert all(c.index < it.index for b in it.backs for c in b.children)
