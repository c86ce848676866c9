"""The beam chart, GENLEX and the on-line learner of reasoner.ccg on a tiny geography written
for these tests (not GeoQuery), read by the GeoQuery adapter (reasoner.spf)."""
import pytest

from reasoner.ccg.beam import SKIP, TYPE_SHIFTS
from reasoner.ccg.category import parse_category
from reasoner.ccg.genlex import inverse_genlex, template_genlex
from reasoner.ccg.lexicon import LexicalEntry
from reasoner.ccg.online import Settings, evaluate, parse, predict, train
from reasoner.ccg.online import lexicon_of as Lexicon
from reasoner.spf import TypeHierarchy, read_examples, read_lexicon, read_logical_form, same_meaning
from reasoner.spf.errors_kinds import error_kind
from reasoner.spf.templates import templates


def Entry(words, category, meaning, origin=None):
    return LexicalEntry(" ".join(words), category, meaning, provenance=origin)


TYPES = "(\n(i e)\n(lo e)\n(s lo)\n(c lo)\n(r lo)\n)"
SEED = """
what :- S/NP : (lambda $0:e $0)
is :- NP/NP : (lambda $0:e $0)
the :- NP/NP : (lambda $0:e $0)
of :- NP/NP : (lambda $0:e $0)
in :- PP/NP : (lambda $0:e (lambda $1:e (loc:<lo,<lo,t>> $1 $0)))
are :- (S\\NP)/PP : (lambda $0:<e,t> $0)
rivers :- S/(S\\NP) : (lambda $0:<e,t> (lambda $1:e (and:<t*,t> (river:<r,t> $1) ($0 $1))))
ohio :- NP : ohio:s
iowa :- NP : iowa:s
new amsterdam :- NP : new_amsterdam:c
"""
TRAIN = """what is the population of ohio
(population:<lo,i> ohio:s)

what is the population of new amsterdam
(population:<lo,i> new_amsterdam:c)

what is the area of iowa
(area:<lo,i> iowa:s)

rivers are in iowa
(lambda $0:e (and:<t*,t> (river:<r,t> $0) (loc:<lo,<lo,t>> $0 iowa:s)))
"""


@pytest.fixture(scope="module")
def h():
    return TypeHierarchy.parse(TYPES)


@pytest.fixture(scope="module")
def seed(h):
    r = read_lexicon(SEED, h)
    assert r.skipped == 0
    return [LexicalEntry(e.word, e.category, e.semantics, provenance="seed") for e in r.items]


@pytest.fixture(scope="module")
def examples(h):
    return list(read_examples(TRAIN, h).items)


def test_multiword_entry_and_skipping(h, seed):
    lex = Lexicon(seed)
    items = parse(lex, "what town new amsterdam".split(), {SKIP: -1.0})
    assert items and str(items[0].sem) == "new_amsterdam@c"
    assert items[0].features()[SKIP] == 1          # "town" has no entry: skipped once
    assert parse(lex, "what town new amsterdam".split(), {}, skip=False) == []


def test_constrained_parse_keeps_only_target_constants(h, seed):
    lex = Lexicon(seed)
    want = read_logical_form("(lambda $0:e (and:<t*,t> (river:<r,t> $0) (loc:<lo,<lo,t>> $0 ohio:s)))", h)
    free = parse(lex, "rivers are in ohio".split(), {})
    assert any(same_meaning(it.sem, want) for it in free)
    other = read_logical_form("(lambda $0:e (and:<t*,t> (river:<r,t> $0) (loc:<lo,<lo,t>> $0 iowa:s)))", h)
    kept = parse(lex, "rivers are in ohio".split(), {}, target=other)
    assert kept and all("ohio" not in str(it.sem) for it in kept)   # "ohio" only skipped
    assert parse(lex, "rivers are in ohio".split(), {}, target=other, skip=False) == []


def test_template_genlex_proposes_the_function_word(h, examples):
    ex = examples[0]
    cands = template_genlex(ex.tokens, templates(ex.semantics))
    pop = read_logical_form("(lambda $0:e (population:<lo,i> $0))", h)
    assert any(e.words == ("population",) and str(e.category) == "NP/NP"
               and same_meaning(e.semantics, pop) for e in cands)


def test_inverse_genlex_splits_known_items_off(h, seed, examples):
    ex = examples[0]                      # "what is the population of ohio"
    cands = inverse_genlex(Lexicon(seed), ex.tokens, ex.semantics, {}, max_words=2)
    pop = read_logical_form("(lambda $0:e (population:<lo,i> $0))", h)
    found = {(" ".join(e.words), str(e.category)) for e in cands if same_meaning(e.semantics, pop)}
    assert ("population", "NP/NP") in found or ("population of", "NP/NP") in found


def test_learner_generalises_a_new_word(h, seed, examples):
    for kind in ("template", "inverse", "inverse+template"):
        model = train(examples, seed, h, Settings(genlex=kind, epochs=2))
        test = read_examples("what is the population of iowa\n(population:<lo,i> iowa:s)\n", h).items
        res = evaluate(model, list(test))
        assert res.recall == 1.0 and res.precision == 1.0, kind
        it = predict(model, "what is the area of ohio".split())
        assert it is not None and str(it.sem) == "area@Llo_iR(ohio@s)"


def test_error_kinds(h, examples):
    ex = examples[0]
    assert error_kind(ex, None) == "no parse"

    class It:                              # a prediction with the wrong function
        sem = read_logical_form("(area:<lo,i> ohio:s)", h)
    assert error_kind(ex, It()) == "population read as area"
    cat = parse_category("NP")
    assert cat.is_atom


COUNTS = TRAIN + """
how many rivers are in iowa
(count:<<e,t>,i> (lambda $0:e (and:<t*,t> (river:<r,t> $0) (loc:<lo,<lo,t>> $0 iowa:s))))

how many rivers are in ohio
(count:<<e,t>,i> (lambda $0:e (and:<t*,t> (river:<r,t> $0) (loc:<lo,<lo,t>> $0 ohio:s))))
"""


def test_genlex_keeps_aggregates_with_their_words_and_invents_no_combinators(h, seed):
    examples = list(read_examples(COUNTS, h).items)
    model = train(examples, seed, h, Settings(epochs=2))
    learnt = [e for e in model.lexicon.entries if e.provenance not in ("seed",)]
    assert learnt
    from reasoner.spf import lf_key
    from reasoner.logic import constant_counts
    seed_free = {(e.category, lf_key(e.semantics)) for e in seed if not constant_counts(e.semantics)}
    for e in learnt:
        consts = constant_counts(e.semantics)
        assert consts or (e.category, lf_key(e.semantics)) in seed_free, \
            f"constant-free entry in a shape the seed lacks: {e}"
        if any(c.startswith("count@") for c in consts):
            assert {"how", "many"} & set(e.words), f"count given to {e}"
    res = evaluate(model, examples)
    assert res.recall == 1.0
    # every epoch logs which training pairs GENLEX could not reach
    assert all("unreachable_at" in s for s in model.log)


def test_backoff_pairs_a_learnt_word_with_another_template(h):
    from reasoner.ccg.online import Model
    entries = [Entry(("list",), parse_category("S/N"), read_logical_form("(lambda $0:<e,t> $0)", h)),
               Entry(("rivers",), parse_category("N"), read_logical_form("river:<r,t>", h)),
               Entry(("major",), parse_category("N/N"), read_logical_form(
                   "(lambda $0:<e,t> (lambda $1:e (and:<t*,t> ($0 $1) (major:<lo,t> $1))))", h))]
    weights = {e: 1.0 for e in entries}
    weights[SKIP] = -3.0
    for backoff, want in ((False, None), (True, "major@Llo_tR")):
        model = Model(Lexicon(entries), dict(weights), h, Settings(backoff=backoff))
        it = predict(model, ("list", "major"))      # major is only ever N/N here
        assert (it and str(it.sem)) == want or (it is None and want is None)
    assert str(predict(model, ("list", "major", "rivers")).sem).count("major") == 1


def test_roots_setting_limits_the_answer_category(h, seed):
    lex = Lexicon(seed)
    from reasoner.ccg.online import Model
    np_only = Model(lex, {SKIP: -1.0}, h, Settings(roots="S", backoff=False))
    anything = Model(lex, {SKIP: -1.0}, h, Settings(roots="S NP N", backoff=False))
    assert predict(np_only, ("ohio",)) is None
    assert str(predict(anything, ("ohio",)).sem) == "ohio@s"
    with pytest.raises(ValueError):
        train([], seed, h, Settings(genlex="nonsense"))


def test_a_new_word_may_take_a_combinator_the_seed_has(h, seed):
    examples = list(read_examples(TRAIN + """
list the population of iowa
(population:<lo,i> iowa:s)
""", h).items)
    model = train(examples, seed, h, Settings(epochs=2, skip_weight=-5.0))
    got = {str(e.category) for e in model.lexicon.entries if e.words == ("list",)}
    assert got == {"S/NP"}                       # as "what :- S/NP : λx.x" in the seed
    it = predict(model, "list the area of ohio".split())
    assert it is not None and str(it.sem) == "area@Llo_iR(ohio@s)"


def test_answers_take_the_types_training_answers_have(h, seed, examples):
    from reasoner.ccg.online import Model, _answer_type_ok, answer_types
    from reasoner.spf.logical_form import check_types
    m = train(examples, seed, h, Settings(genlex="inverse", epochs=1))
    assert m.answer_types == answer_types(examples, h) == {"i", "<r,t>"}
    ty = lambda text: check_types(read_logical_form(text, h), h)   # noqa: E731
    assert _answer_type_ok(ty("(population:<lo,i> iowa:s)"), m)
    assert _answer_type_ok(ty("(lambda $0:e (state:<s,t> $0))"), m)          # any set
    assert not _answer_type_ok(ty("(loc:<lo,<lo,t>> ohio:s iowa:s)"), m)      # a truth value
    assert not _answer_type_ok(ty("iowa:s"), m)                              # no answer was an s
    off = Model(m.lexicon, m.weights, h, Settings(answer_types=False), answer_types=m.answer_types)
    assert _answer_type_ok(ty("iowa:s"), off)


def test_typed_chart_keeps_well_typed_items_in_the_beam(h):
    from reasoner.spf.logical_form import WellTyped
    lf = lambda s: read_logical_form(s, h)                       # noqa: E731
    city = Entry(("city",), parse_category("N"), lf("city:<c,t>"))
    as_state = Entry(("big",), parse_category("N/N"), lf(
        "(lambda $0:<e,t> (lambda $1:e (and:<t*,t> ($0 $1) (state:<s,t> $1))))"))
    as_major = Entry(("big",), parse_category("N/N"), lf(
        "(lambda $0:<e,t> (lambda $1:e (and:<t*,t> ($0 $1) (major:<lo,t> $1))))"))
    lex, w = Lexicon([city, as_state, as_major]), {city: 0.0, as_state: 2.0, as_major: 1.0}
    typed = WellTyped(h)
    plain = parse(lex, ("big", "city"), w, beam=2, skip=False)
    assert "state" in str(plain[0].sem) and not typed(plain[0].sem)   # a city that is a state
    kept = parse(lex, ("big", "city"), w, beam=2, skip=False, typed=typed)
    assert len(kept) == 1 and "major" in str(kept[0].sem) and typed(kept[0].sem)
    assert typed.memo                                              # answers are remembered
    import pickle
    assert pickle.loads(pickle.dumps(typed)).memo == {}


def test_backoff_replaces_a_parse_that_skips_words(h):
    from reasoner.ccg.online import Model
    lf = lambda s: read_logical_form(s, h)                       # noqa: E731
    entries = [Entry(("list",), parse_category("S/N"), lf("(lambda $0:<e,t> $0)")),
               Entry(("rivers",), parse_category("N"), lf("river:<r,t>")),
               Entry(("iowa",), parse_category("NP"), lf("iowa:s")),
               Entry(("in",), parse_category("PP/NP"), lf(       # "in" learnt only as PP/NP
                   "(lambda $0:e (lambda $1:e (loc:<lo,<lo,t>> $1 $0)))")),
               Entry(("near",), parse_category("(N\\N)/NP"), lf(
                   "(lambda $0:e (lambda $1:<e,t> (lambda $2:e (and:<t*,t> ($1 $2) "
                   "(next_to:<lo,<lo,t>> $2 $0)))))"))]
    weights = {e: 1.0 for e in entries}
    weights[SKIP] = -3.0
    got = {}
    for backoff in (False, True):
        model = Model(Lexicon(entries), dict(weights), h,
                      Settings(backoff=backoff, wordnet=False, unary=""))   # no PP => N\N
        got[backoff] = predict(model, "list rivers in iowa".split())
    assert str(got[False].sem) == "river@Lr_tR" and got[False].features()[SKIP] == 2
    assert got[True].features()[SKIP] == 0
    assert same_meaning(got[True].sem, lf(
        "(lambda $0:e (and:<t*,t> (river:<r,t> $0) (loc:<lo,<lo,t>> $0 iowa:s)))"))


def test_unary_rule_lets_a_prepositional_phrase_modify_a_noun(h):
    from reasoner.ccg.online import unary_rules
    lf = lambda s: read_logical_form(s, h)                       # noqa: E731
    lex = Lexicon([Entry(("list",), parse_category("S/N"), lf("(lambda $0:<e,t> $0)")),
                   Entry(("rivers",), parse_category("N"), lf("river:<r,t>")),
                   Entry(("iowa",), parse_category("NP"), lf("iowa:s")),
                   Entry(("in",), parse_category("PP/NP"), lf(
                       "(lambda $0:e (lambda $1:e (loc:<lo,<lo,t>> $1 $0)))"))])
    words = "list rivers in iowa".split()
    assert parse(lex, words, {SKIP: -5.0})[0].features()[SKIP] == 2     # no rule: skip 2
    pp = TYPE_SHIFTS["pp"]
    best = parse(lex, words, {SKIP: -5.0, ("rule", pp.name): -0.5}, unary=(pp,))[0]
    assert same_meaning(best.sem, lf(
        "(lambda $0:e (and:<t*,t> (river:<r,t> $0) (loc:<lo,<lo,t>> $0 iowa:s)))"))
    assert best.features()[("rule", pp.name)] == 1 and best.features()[SKIP] == 0
    assert pp not in best.entries() and best.score == pytest.approx(-0.5)
    assert unary_rules(Settings(unary="pp vp")) == (pp, TYPE_SHIFTS["vp"])
    with pytest.raises(ValueError, match="unknown unary"):
        unary_rules(Settings(unary="pp nonsense"))


def test_type_raising_composes_a_subject_with_its_verb(h):
    lf = lambda s: read_logical_form(s, h)                       # noqa: E731
    lex = Lexicon([Entry(("states",), parse_category("N"), lf("state:<s,t>")),
                   Entry(("that",), parse_category("PP/(S/NP)"), lf("(lambda $0:<e,t> $0)")),
                   Entry(("iowa",), parse_category("NP"), lf("iowa:s")),
                   Entry(("borders",), parse_category("(S\\NP)/NP"), lf(
                       "(lambda $0:e (lambda $1:e (next_to:<lo,<lo,t>> $1 $0)))"))])
    words = "states that iowa borders".split()
    assert parse(lex, words, {SKIP: -9.0}, skip=False, unary=(TYPE_SHIFTS["pp"],)) == []
    best = parse(lex, words, {SKIP: -9.0}, skip=False, unary=(TYPE_SHIFTS["pp"], TYPE_SHIFTS["tr"]))[0]
    assert same_meaning(best.sem, lf(
        "(lambda $0:e (and:<t*,t> (state:<s,t> $0) (next_to:<lo,<lo,t>> iowa:s $0)))"))
    assert best.features()[("rule", TYPE_SHIFTS["tr"].name)] == 1
    assert best.features()[("rule", TYPE_SHIFTS["pp"].name)] == 1


def test_backoff_gives_a_sentence_head_the_other_head_categories(h):
    from reasoner.ccg.online import Model
    lf = lambda s: read_logical_form(s, h)                       # noqa: E731
    show = Entry(("show",), parse_category("S/N"), lf("(lambda $0:<e,t> $0)"))
    what = Entry(("what",), parse_category("S/NP"), lf("(lambda $0:e $0)"))
    ohio = Entry(("ohio",), parse_category("NP"), lf("ohio:s"))
    weights = {show: 1.0, what: 1.0, ohio: 1.0, SKIP: -3.0}
    for backoff, want in ((False, None), (True, "ohio@s")):
        model = Model(Lexicon([show, what, ohio]), dict(weights), h,
                      Settings(backoff=backoff, wordnet=False))
        it = predict(model, ("show", "ohio"))        # "show" is only ever S/N here
        assert (it is None and want is None) or str(it.sem) == want
    assert it.score == pytest.approx(1.0 - model.settings.backoff_cost + 1.0)


def test_a_model_pickles_and_one_of_another_version_names_both(h, seed, examples, monkeypatch):
    import pickle

    from reasoner.ccg import lexicon as ccg_lexicon
    from reasoner.errors import LearningError, LexiconError
    model = train(examples, seed, h, Settings(epochs=1))
    back = pickle.loads(pickle.dumps(model))
    assert [str(predict(back, ex.tokens).sem) for ex in examples] == \
        [str(predict(model, ex.tokens).sem) for ex in examples]
    monkeypatch.setattr(ccg_lexicon, "PICKLE_FORMAT", 0)
    old = pickle.dumps(model)
    monkeypatch.undo()
    with pytest.raises((LearningError, LexiconError)) as info:   # its lexicon's stamp is read first
        pickle.loads(old)
    assert "lexicon pickle format 0" in info.value.message
    assert f"lexicon pickle format {ccg_lexicon.PICKLE_FORMAT}" in info.value.message
