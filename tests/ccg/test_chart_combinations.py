"""The chart's category combinations: ``combinators.combinations`` (one pass over the rules a
pair can meet, a fused path for plain categories) gives exactly what each rule of
``combinators._combine`` gives, in the order of the rules, on every pair of a systematic set
of categories (slashes, modes, nesting, features and variables)."""
from __future__ import annotations

import itertools
import random

import pytest

from reasoner.ccg import Atom, CatVar, Functor, parse_category
from reasoner.ccg.category import rename_vars, unify
from reasoner.ccg.combinators import (
    BINARY_RULES,
    NLTK_RULES,
    _combine,
    combinations,
    raised_against,
)

from .nltk_cases import nltk_clean, nltk_text


def _reference(rules, left, right) -> tuple:
    out = []
    for rule in rules:
        if rule not in BINARY_RULES:
            continue
        res = _combine(rule, left, right)
        if res is not None:
            out.append((rule, res[0], res[1]))
    return tuple(out)


def _categories() -> list:
    atoms = [Atom("NP"), Atom("S"), Atom("S", ("dcl",)), CatVar(0)]
    small = list(atoms)
    for res, arg in itertools.product(atoms, repeat=2):
        for slash, modes in itertools.product("/\\", ("", ",", ".", "_")):
            small.append(Functor(res, slash, arg, modes))
    big = []
    rng = random.Random(7)
    for _ in range(400):
        res, arg = rng.choice(small), rng.choice(small)
        big.append(Functor(res, rng.choice("/\\"), arg, rng.choice(("", ",", "."))))
    return small + big


def test_combinations_equal_the_rules_one_by_one():
    cats = _categories()
    rng = random.Random(11)
    pairs = [(a, b) for a in cats[:40] for b in cats[:40]]
    pairs += [(rng.choice(cats), rng.choice(cats)) for _ in range(20_000)]
    # pairs that do combine, built on purpose: X/Y with Y, Y|Z, and substitution shapes
    for a, b in itertools.product(cats[:40], repeat=2):
        pairs += [(Functor(a, "/", b), b), (b, Functor(a, "\\", b)),
                  (Functor(a, "/", b), Functor(b, "/", a)), (Functor(b, "\\", a), Functor(a, "\\", b)),
                  (Functor(a, "/", b), Functor(b, "\\", a)), (Functor(b, "/", a), Functor(a, "\\", b)),
                  (Functor(Functor(a, "/", b), "/", Atom("NP")), Functor(b, "/", Atom("NP"))),
                  (Functor(b, "/", Atom("NP")), Functor(Functor(a, "\\", b), "/", Atom("NP")))]
    # (as in a chart: each entry owns its category variable, so the two sides never share one)
    pairs = [(rename_vars(a, 1), rename_vars(b, 2)) for a, b in pairs]
    made = 0
    for rules in (BINARY_RULES, NLTK_RULES, (">", "<"), ("<B", ">B"), ("<Sx", ">S", ">Bx")):
        for left, right in pairs:
            got = combinations(rules, left, right)
            assert got == _reference(rules, left, right), (rules, str(left), str(right))
            made += bool(got)
    assert made > 5_000           # (the set exercises every rule)
    for rule in BINARY_RULES:      # each rule met by plain pairs (the fused path) and others
        assert any(a.plain and b.plain and combinations((rule,), a, b) for a, b in pairs), rule
        assert any(not (a.plain and b.plain) and combinations((rule,), a, b)
                   for a, b in pairs), rule


def test_plain_categories_unify_by_equality():
    np_, s = parse_category("NP"), parse_category("S\\NP")
    assert np_.plain and s.plain and not parse_category("S[dcl]").plain
    assert not CatVar(0).plain and not Functor(CatVar(0), "/", np_).plain
    assert unify(np_, parse_category("NP")) == {} and unify(np_, s) is None
    assert unify(parse_category("S"), parse_category("S[dcl]")) == {}     # (features: not plain)


def test_raising_equals_nltks_type_raise():
    """``raised_against`` (what the chart calls) against NLTK's own type raising as its chart
    applies it (``ForwardTypeRaiseRule``/``BackwardTypeRaiseRule`` call ``ForwardT.combine(left,
    right)`` and ``BackwardT.combine(left, right)``, never their ``can_combine``, which names
    undefined variables): ``>T`` raises the left category against the right one, ``<T`` the
    right against the left, on every primitive-or-variable category against every category of
    the set (variables, features, modes, nesting). The rule decides only which neighbour is
    raised: ``raised_against`` takes no rule."""
    combinator = pytest.importorskip("nltk.ccg.combinator")
    lexicon = pytest.importorskip("nltk.ccg.lexicon")

    made: dict = {}

    def nltk_cat(c):
        if c not in made:
            made[c] = lexicon.augParseCategory(nltk_text(c), ["NP", "S"], {})[0]
        return made[c]

    def theirs(rule, left, right):
        fn = combinator.ForwardT if rule == ">T" else combinator.BackwardT
        return [nltk_clean(str(r)) for r in fn.combine(nltk_cat(left), nltk_cat(right))]

    cats = _categories()
    raised = 0
    for x, other in itertools.product(cats[:12], cats):
        ours = raised_against(x, other)
        ours = [] if ours is None else [nltk_text(ours)]
        assert ours == theirs(">T", x, other), (">T", str(x), str(other))
        assert ours == theirs("<T", other, x), ("<T", str(other), str(x))
        raised += bool(ours)
    assert raised > 300            # (the set raises often)


def test_the_variable_mode_carries_into_results_as_in_nltk(monkeypatch):
    """Where a ``_`` slash meets a slash of concrete modes, the mode variable is bound and the
    result's ``_`` slashes get the modes (``(S/_NP)/(NP/_NP)`` applied to ``NP/,NP`` is ``S/,NP``),
    and an argument read under a mode bound before it refuses other modes: our application and
    composition give what NLTK's combinators give (``can_combine`` then ``combine``, as its chart
    calls them), on pairs of categories without variables (NLTK's differ there only by its lack of
    an occurs check and of bindings followed through variables) of every mode, nested, made to
    combine. NLTK compared with the slash's direction checked too (see ``test_nltk_differential``);
    its forward and backward composition also compose crossed where a ``.`` forbids it, so there
    ours are a subset of its."""
    api = pytest.importorskip("nltk.ccg.api")
    combinator = pytest.importorskip("nltk.ccg.combinator")
    lexicon = pytest.importorskip("nltk.ccg.lexicon")
    shipped = api.Direction.can_unify
    monkeypatch.setattr(api.Direction, "can_unify",
                        lambda self, other: None if self.dir() != other.dir() else shipped(self, other))
    theirs_of = {">": combinator.ForwardApplication, "<": combinator.BackwardApplication,
                 ">B": combinator.ForwardComposition, "<B": combinator.BackwardComposition}
    ours_of = {">": (">",), "<": ("<",), ">B": (">B", ">Bx"), "<B": ("<B", "<Bx")}
    made: dict = {}

    def nltk_cat(c):
        if c not in made:
            made[c] = lexicon.augParseCategory(nltk_text(c), ["NP", "S"], {})[0]
        return made[c]

    atoms = [Atom("NP"), Atom("S"), Atom("S", ("dcl",))]
    modes = ("", ",", ".", "_")
    small = atoms + [Functor(r, sl, a, m) for r, a in itertools.product(atoms, repeat=2)
                     for sl, m in itertools.product("/\\", modes)]
    rng = random.Random(13)

    def variant(c):
        if not c.is_functor:
            return c
        return Functor(variant(c.result), c.slash, variant(c.arg), rng.choice(modes) if rng.random() < 0.5 else c.modes)

    pairs = []
    for _ in range(3_000):
        x, y, z = rng.choice(small), rng.choice(small), rng.choice(small)
        m1, m2 = rng.choice(modes), rng.choice(modes)
        pairs += [(Functor(x, "/", y, m1), variant(y)), (variant(y), Functor(x, "\\", y, m1)),
                  (Functor(x, "/", y, m1), Functor(variant(y), rng.choice("/\\"), z, m2)),
                  (Functor(variant(y), rng.choice("/\\"), z, m2), Functor(x, "\\", y, m1))]
    carried = refused = 0
    for left, right in pairs:
        for rule, comb in theirs_of.items():
            nl, nr = nltk_cat(left), nltk_cat(right)
            theirs = ({nltk_clean(str(c)) for c in comb.combine(nl, nr)} if comb.can_combine(nl, nr)
                      else set())
            ours = {nltk_text(res[0]) for r in ours_of[rule] if (res := _combine(r, left, right))}
            if rule in (">", "<"):
                assert ours == theirs, (rule, str(left), str(right))
            else:
                assert ours <= theirs, (rule, str(left), str(right))
            carried += any("_" not in c for c in ours) and "_" in str(left) + str(right)
        refused += not combinations(NLTK_RULES, left, right) and (left.has_vmode or right.has_vmode)
    assert carried > 500 and refused > 500         # (the set binds the mode often, and refuses)
