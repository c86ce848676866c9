"""Logical-form features: argument labels, and the learner using them to choose a reading that
its lexical weights alone cannot (inline data written for these tests, not GeoQuery)."""
import pytest

from reasoner.spf import TypeHierarchy, read_examples, read_lexicon, read_logical_form, same_meaning
from reasoner.ccg.lexicon import LexicalEntry
from reasoner.ccg.lf_features import lf_features, lf_score
from reasoner.ccg.online import Settings, predict, train

H = TypeHierarchy.parse("(\n(i e)\n(lo e)\n(s lo)\n(c lo)\n(r lo)\n)")


def lf(text):
    return read_logical_form(text, H)


def test_arguments_are_labelled_by_type_restriction_and_head():
    f = lf_features(lf("(lambda $0:e (and:<t*,t> (river:<r,t> $0) (loc:<lo,<lo,t>> $0 iowa:s)))"))
    assert f[("rel", "loc", "river", "s")] == 1
    assert f[("arg", "loc", 1, "s")] == 1
    assert not any(k[:2] == ("arg", "river") for k in f)   # a restriction does not label itself
    g = lf_features(lf("(argmax:<<e,t>,<<e,i>,e>> (lambda $0:e (state:<s,t> $0)) "
                       "(lambda $1:e (population:<lo,i> $1)))"))
    assert g[("rel", "argmax", "λstate", "λpopulation")] == 1
    eta = lf_features(lf("(argmax:<<e,t>,<<e,i>,e>> state:<s,t> population:<lo,i>)"))
    assert eta == g                                     # labels do not depend on η-form
    n = lf_features(lf("(lambda $0:e (and:<t*,t> (city:<c,t> $0) (major:<lo,t> $0) "
                       "(not:<t,t> (loc:<lo,<lo,t>> $0 iowa:s))))"))
    assert n[("conj", "city", "major")] == 1 and n[("not", "loc")] == 1
    assert lf_features(lf("(lambda $0:e (and:<t*,t> (city:<c,t> $0) true:t))"))[("bare", "true")] == 1


def test_lf_score_sums_weights_times_counts():
    m = lf("(lambda $0:e (and:<t*,t> (river:<r,t> $0) (loc:<lo,<lo,t>> $0 iowa:s)))")
    w = {("rel", "loc", "river", "s"): 2.0, ("arg", "loc", 1, "s"): -0.5}
    assert lf_score(m, w) == pytest.approx(1.5)
    assert lf_score(m, {}) == 0.0


SEED = """
what :- S/NP : (lambda $0:e $0)
is :- NP/NP : (lambda $0:e $0)
the :- NP/NP : (lambda $0:e $0)
of :- NP/NP : (lambda $0:e $0)
population :- NP/NP : (lambda $0:e (population:<lo,i> $0))
length :- NP/NP : (lambda $0:e (size:<lo,i> $0))
mississippi :- NP : mississippi:s
mississippi :- NP : mississippi_river:r
"""
TRAIN = """what is the population of mississippi
(population:<lo,i> mississippi:s)

what is the length of mississippi
(size:<lo,i> mississippi_river:r)
"""


@pytest.mark.parametrize("use_lf", [True, False])
def test_the_learner_reads_an_ambiguous_name_by_what_takes_it(use_lf):
    seed = [LexicalEntry(e.word, e.category, e.semantics, provenance="seed")
            for e in read_lexicon(SEED, H).items]
    examples = list(read_examples(TRAIN, H).items)
    m = train(examples, seed, H, Settings(genlex="inverse", epochs=4, lf_features=use_lf,
                                          lf_rate=1.0, backoff=False))
    right = [same_meaning(predict(m, ex.tokens).sem, ex.semantics) for ex in examples]
    # one word, two readings, two contexts: lexical weights can be right in only one of them
    assert right == [True, True] if use_lf else sum(right) == 1


def test_margin_updates_right_parses_that_win_narrowly():
    seed = [LexicalEntry(e.word, e.category, e.semantics, provenance="seed")
            for e in read_lexicon(SEED, H).items]
    examples = list(read_examples(TRAIN, H).items)
    plain = train(examples, seed, H, Settings(genlex="inverse", epochs=3, backoff=False))
    wide = train(examples, seed, H, Settings(genlex="inverse", epochs=3, backoff=False,
                                             margin=5.0))
    assert all("margin_updates" not in e for e in plain.log)
    assert sum(e.get("margin_updates", 0) for e in wide.log) > 0
