"""One home per idea (issue 24 §4): the on-line learner's WordNet borrowing, GENLEX proposals
and factored entries have their one home in reasoner.ccg.generalize, .genlex and .factored;
each function there gives exactly what the learner's own copy in .online gives on the same
inputs (so the learner can call it instead). The factored lexicon is a view of a Lexicon."""
import pickle
import warnings

import pytest

from reasoner.ccg import factored as factored_module
from reasoner.ccg import genlex, online
from reasoner.ccg import lexicon as lexicon_module
from reasoner.ccg.beam import SKIP
from reasoner.ccg.category import parse_category
from reasoner.ccg.factored import FactoredLexicon, as_factored
from reasoner.ccg.generalize import GeneralizationWarning, borrowed
from reasoner.ccg.lexicon import LexicalEntry, Lexicon
from reasoner.ccg.online import Model, Settings
from reasoner.errors import CCGParseError
from reasoner.spf import TypeHierarchy, read_examples, read_lexicon, read_logical_form
from reasoner.spf.templates import templates as geo_templates

from ..test_pickle import unpickling_another_version
from .conftest import wordnet_or_skip
from .test_online import SEED, TRAIN, TYPES

H = TypeHierarchy.parse(TYPES)


def _seed():
    r = read_lexicon(SEED, H)
    return [LexicalEntry(e.word, e.category, e.semantics, provenance="seed") for e in r.items]


def _examples():
    return list(read_examples(TRAIN, H).items)


def _full(entries):
    """Entries with what equality leaves out (provenance, factors), in order."""
    return [(e, e.provenance, e.parts) for e in entries]


# ------------------------------------------------------------------ WordNet borrowing

SENTENCES = ["what is the populace of ohio", "rivers are in iowa", "what rivers run in ohio",
             "what is the population of new amsterdam", "zzyzx qqq"]


def _model(settings=None):
    settings = settings or Settings(backoff=False)
    lex = online.lexicon_of(_seed())
    weights = {e: 0.5 for e in lex.entries}
    weights[SKIP] = -2.0
    return Model(lex, weights, H, settings)


def test_borrowed_gives_what_the_learners_copy_gives():
    wordnet_or_skip()
    ours, theirs = _model(), _model()
    for text in SENTENCES:
        tokens = text.split()
        extra, weights = online._borrowed(theirs, tokens)
        new, w = borrowed(ours, tokens)
        assert _full(new) == _full(extra.entries if extra is not None else ())
        assert {**ours.weights, **w} == dict(weights)
    assert type(ours.borrower) is type(theirs.borrower)
    off = Settings(backoff=False, wordnet=False)
    assert borrowed(_model(off), ["populace"]) == ([], {}) and online._borrowed(_model(off), ["populace"])[0] is None


def test_borrowed_without_wordnet_warns_once_and_borrows_nothing(monkeypatch, tmp_path):
    monkeypatch.setenv("MIRROR_WORDNET", str(tmp_path))       # an empty folder: no database
    first, second = _model(), _model()
    with pytest.warns(GeneralizationWarning, match="WordNet database file .* is missing") as got:
        assert borrowed(first, ["populace"]) == ([], {})
        assert borrowed(second, ["populace"]) == ([], {})   # another model: no second warning
    assert len(got) == 1 and "unseen words are skipped" in str(got[0].message)
    assert first.borrower is False and second.borrower is False
    lex = Lexicon.from_text("type N : e\ngeneralize wordnet\nknife := N : knife\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")                     # the directive: warned already
        with pytest.raises(CCGParseError, match="no lexical entry for 'spoon'"):
            lex.lookup("spoon")


# ------------------------------------------------------------------ GENLEX proposals

@pytest.mark.parametrize("kind,factored", [(k, f) for k in ("inverse", "template", "inverse|template")
                                            for f in (False, True)] + [("factored", True)])
def test_candidates_of_each_kind(kind, factored):
    """The learner calls genlex.candidates (its own copy is gone; before it went, this test
    checked the two gave the same entries, provenance and factors on these examples)."""
    seed, s = _seed(), Settings()
    lex = FactoredLexicon.from_entries(seed) if factored else online.lexicon_of(seed)
    weights = {e: 0.5 for e in seed}
    heads = [(e.category, e.semantics) for e in seed if e.word == "what"]
    unary = online.unary_rules(s)
    assert online.candidates is genlex.candidates and online.KINDS is genlex.KINDS
    for ex in _examples():
        memo: dict = {}
        got = genlex.candidates(kind, lex, ex, weights, s, factored, memo, heads, None, unary,
                                templates=geo_templates, rules=online.RULES)
        assert got and memo[kind] is got
        kinds = {"inverse": {"inverse"}, "template": {"template"}, "factored": None,
                 "inverse|template": {"inverse", "template", "opener"}}[kind]
        if kinds is not None:
            assert {e.provenance for e in got} <= kinds
        if kind == "inverse":
            assert all(genlex.slashes(e.category) <= s.max_slashes for e in got)
        if factored:
            assert all(e.parts for e in got if e.provenance != "opener")   # heads stay whole


def _theirs(name):
    """The learner's own copy of a helper, or None once it calls the one home instead."""
    return getattr(online, name, None)


def test_the_small_helpers_give_what_the_learners_copies_give():
    seed = _seed()
    assert genlex.KINDS["factored"] == ("factored", "inverse", "template")
    assert [genlex.slashes(parse_category(c)) for c in ("N", "S/NP", "(S\\NP)/NP")] == [0, 1, 2]
    heads = [(e.category, e.semantics) for e in seed if e.word in ("what", "is")]
    tokens = ["what", "is", "the", "area", "of", "iowa"]
    got = genlex.openers(tokens, heads, 3)
    assert [(e.word, str(e.category), e.provenance) for e in got] == [
        (w, c, "opener") for w in ("what", "what is", "what is the") for c in ("S/NP", "NP/NP")]
    if _theirs("_openers") is not None:
        assert _full(got) == _full(online._openers(tokens, heads, 3))
    cands = genlex.template_genlex(tokens, geo_templates(_examples()[2].semantics)) + seed
    mine = as_factored(cands, "template")
    assert len(mine) == len(cands) and all(e.provenance == "template" and e.parts for e in mine)
    assert all(len(e.parts) == (2 if factored_module.slot_constants(e.semantics) else 1) for e in mine)
    if _theirs("_as_factored") is not None:
        assert _full(mine) == _full(online._as_factored(cands, "template"))


# ------------------------------------------------------------------ the factored lexicon as a view

BASE = Lexicon.from_text("""combinators > < >B <B
start S
generalize wordnet
unary N => NP
generator /object_[0-9]+/ := N : <token> @ -1
""")


def _lf(text):
    return read_logical_form(text, H)


def _entry(word, cat, text):
    return LexicalEntry(word, parse_category(cat), _lf(text), provenance="seed")


def test_a_factored_lexicon_reads_as_its_base_lexicon():
    lex = FactoredLexicon.from_entries([_entry("rivers", "N", "river:<r,t>"),
                                        _entry("the", "N/N", "(lambda $0:<e,t> $0)")], base=BASE)
    for name in ("rules", "starts", "unary", "generators", "generalize", "types", "rule_weight"):
        assert getattr(lex, name) == getattr(BASE, name), name
    assert [str(e.category) for e in lex.base.entries] == ["N/N"]      # the slot-free entry
    assert lex.lookup("rivers") == lex.phrase(("rivers",)) == lex.entries_for("rivers")
    assert [e.word for e in lex.lookup("object_7")] == ["object_7"]    # the base's generator
    assert lex.words == ["rivers", "the"] and all(e in lex for e in lex.entries)
    assert not hasattr(lex, "no_such_setting") and not hasattr(lex, "without_entries")
    text = lex.to_text()
    back = Lexicon.from_text(text)
    assert back.unary == BASE.unary and back.generalize == "wordnet"
    assert {(e.word, str(e.category)) for e in back.entries} == {("rivers", "N"), ("the", "N/N")}


def test_from_entries_factors_the_base_entries_too():
    base = BASE.with_entries(LexicalEntry("state", parse_category("N"), _lf("state:<s,t>")))
    lex = FactoredLexicon.from_entries([_entry("rivers", "N", "river:<r,t>")], base=base)
    assert lex.base.entries == () and {e.word for e in lex.entries} == {"rivers", "state"}


def test_a_factored_lexicon_pickles_the_same_and_names_both_versions(monkeypatch):
    lex = FactoredLexicon.from_entries(_seed(), base=BASE)
    back = pickle.loads(pickle.dumps(lex))
    assert back == lex and back is not lex
    assert _full(back.entries) == _full(lex.entries)         # the same entries, the same order
    msg = unpickling_another_version(lex, monkeypatch)
    assert "lexicon pickle format 0" in msg and "re-learn it" in msg
    assert f"lexicon pickle format {lexicon_module.PICKLE_FORMAT}" in msg


def test_resource_is_the_one_warn_once_wordnet_opener(monkeypatch, tmp_path):
    from reasoner.ccg.generalize import resource
    assert resource("thesaurus") is None                     # not a resource generalisation knows
    monkeypatch.setenv("MIRROR_WORDNET", str(tmp_path / "none"))
    with pytest.warns(GeneralizationWarning) as got:
        assert resource("wordnet", "instruct's generalisation", "unseen verbs stay unknown") is None
        assert resource("wordnet") is None
    assert len(got) == 1
    assert "instruct's generalisation needs WordNet, which is not available" in str(got[0].message)
    assert str(got[0].message).endswith("unseen verbs stay unknown")


def test_inverse_genlex_remembers_solutions_without_changing_them(monkeypatch):
    """inverse_genlex solves each (H, G) pair once per search; its entries are those of the
    unremembered search, in the same order, from fewer inverse-λ solutions."""
    seed = _seed()
    lex = online.lexicon_of(seed)
    weights = {e: 0.5 for e in seed}
    plain, solve = genlex._split, genlex.solve_function
    calls = {"remembered": 0, "fresh": 0}
    run = ["remembered"]

    def counted(h, g, **kw):
        calls[run[0]] += 1
        return solve(h, g, **kw)

    monkeypatch.setattr(genlex, "solve_function", counted)
    for ex in _examples()[:6]:
        run[0] = "remembered"
        remembered = genlex.inverse_genlex(lex, ex.tokens, ex.semantics, weights)
        with monkeypatch.context() as m:
            m.setattr(genlex, "_split", lambda h, cat, known, known_left, solved=None:
                      plain(h, cat, known, known_left))
            run[0] = "fresh"
            fresh = genlex.inverse_genlex(lex, ex.tokens, ex.semantics, weights)
        assert _full(remembered) == _full(fresh) and remembered
    assert calls["remembered"] < calls["fresh"]


def test_inverse_genlex_solutions_kept_across_searches(monkeypatch):
    """A ``solved`` dict the caller keeps (the on-line learner: one per training) carries the
    inverse-λ solutions from search to search: the same entries as a search with its own
    memo, and a search repeated (an example of a later epoch) solves nothing again."""
    seed = _seed()
    lex = online.lexicon_of(seed)
    weights = {e: 0.5 for e in seed}
    solve = genlex.solve_function
    calls = []

    def counted(h, g, **kw):
        calls.append((h, g))
        return solve(h, g, **kw)

    monkeypatch.setattr(genlex, "solve_function", counted)
    kept: dict = {}
    firsts = []
    for ex in _examples()[:6]:
        own = genlex.inverse_genlex(lex, ex.tokens, ex.semantics, weights)
        shared = genlex.inverse_genlex(lex, ex.tokens, ex.semantics, weights, solved=kept)
        assert _full(shared) == _full(own) and shared
        firsts.append(_full(own))
    assert kept
    calls.clear()
    for ex, first in zip(_examples()[:6], firsts):
        again = genlex.inverse_genlex(lex, ex.tokens, ex.semantics, weights, solved=kept)
        assert _full(again) == first
    assert calls == []
