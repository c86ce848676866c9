"""``category.unify``'s occurs check: a variable is never bound to a category it occurs in
(directly, through the bindings, on either side), so the bindings are never cyclic and
``substitute`` ends; where no variable occurs in what it meets, the bindings are those of a
plain recursive unification (the code before the check, kept here as the reference). The
unification is iterative: a category thousands of levels deep does not overflow the stack."""
from __future__ import annotations

import itertools
import random

import pytest

from reasoner.ccg import Atom, CatVar, Functor, parse_category
from reasoner.ccg.category import MODE, occurs_in, substitute, unify

NP, S = Atom("NP"), Atom("S")
V0, V1 = CatVar(0), CatVar(1)


def _reference(p, t, subs: dict) -> bool:
    """The recursive unification without an occurs check (what ``unify`` did before it on
    categories with a variable; without one, unify's ground and plain paths must agree with it).
    Its ``_`` meets any mode without binding the mode variable: it is the reference on categories
    without a ``_`` slash only (``_`` is checked against NLTK in ``test_chart_combinations``)."""
    while p.is_var and p.ident in subs:
        p = subs[p.ident]
    while t.is_var and t.ident in subs:
        t = subs[t.ident]
    if p.is_var:
        if not (t.is_var and t.ident == p.ident):
            subs[p.ident] = t
        return True
    if p.is_atom:
        return t.is_atom and p.name == t.name and all(f in t.features for f in p.features)
    if t.is_var:
        subs[t.ident] = p
        return True
    if not t.is_functor:
        return False
    modes_ok = p.modes == t.modes or p.modes == "_" or t.modes == "_"
    return p.slash == t.slash and modes_ok and _reference(p.result, t.result, subs) and \
        _reference(p.arg, t.arg, subs)


def _cyclic(subs: dict) -> bool:
    return any(occurs_in(v, c, subs) for v, c in subs.items() if v != MODE and not c.is_var)


def test_a_variable_never_binds_to_a_category_it_occurs_in():
    assert unify(V0, Functor(S, "/", V0)) is None                      # var against S/var
    assert unify(Functor(S, "/", V0), V0) is None                      # the functor side
    assert unify(V0, parse_category("(S\\NP)/(S/var)")) is None        # deeper inside
    # through a binding: var1 is S/var0, so var0 cannot become var1
    given = {1: Functor(S, "/", V0)}
    assert unify(V0, V1, given) is None
    assert given == {1: Functor(S, "/", V0)}                          # the caller's dict untouched
    # inside a functor: S/var0 against S/(NP/var0)
    assert unify(Functor(S, "/", V0), Functor(S, "/", Functor(NP, "/", V0))) is None
    # a binding made earlier in the same unification: (var0/var0) against ((S/var0)/var1)
    assert unify(Functor(V0, "/", V0), Functor(Functor(S, "/", V1), "/", V1)) is None


def test_variables_that_do_not_occur_still_bind():
    assert unify(V0, V0) == {}
    assert unify(V0, Functor(S, "/", V1)) == {0: Functor(S, "/", V1)}
    assert unify(Functor(S, "/", V1), V0) == {0: Functor(S, "/", V1)}
    assert unify(V0, V1, {1: Functor(S, "/", NP)}) == {1: Functor(S, "/", NP), 0: Functor(S, "/", NP)}
    s = unify(Functor(V0, "/", V0), Functor(Functor(S, "/", NP), "/", V1))
    assert s is not None and substitute(V1, s) == Functor(S, "/", NP)


def test_the_variable_mode_meets_any_mode_with_or_without_variables():
    # (it binds the mode variable, as NLTK's Direction.can_unify does: to the other side's modes,
    # '_' when both are '_')
    for other, mode in (("S/NP", ""), ("S/,NP", ","), ("S/.NP", "."), ("S/_NP", "_")):
        assert unify(parse_category("S/_NP"), parse_category(other)) == {MODE: mode}, other
        assert unify(parse_category(other), parse_category("S/_NP")) == {MODE: mode}, other
        assert unify(parse_category("S/_var"), parse_category(other)) == {0: NP, MODE: mode}, other
    assert unify(parse_category("S/_NP"), parse_category("S\\NP")) is None      # the direction still counts
    assert unify(parse_category("S/,NP"), parse_category("S/.NP")) is None
    assert not parse_category("S/_NP").plain and parse_category("S/,NP").plain


def test_a_variable_mode_argument_parses_as_in_nltk():
    chart = pytest.importorskip("nltk.ccg.chart")
    nltk_lexicon = pytest.importorskip("nltk.ccg.lexicon")
    from reasoner.ccg import Lexicon, parse
    text = ":- S, NP\nf => S/(S/_NP)\ng => S/NP\nh => S/(S/NP)\nk => S/_NP\n"
    ours = Lexicon.from_text(text)
    parser = chart.CCGChartParser(nltk_lexicon.fromstring(text), chart.DefaultRuleSet)
    for words in (["f", "g"], ["h", "k"], ["f", "k"], ["h", "g"]):
        assert len(parse(ours, words, k=5)) == len(list(parser.parse(words))) == 1, words


def test_unify_equals_the_recursive_reference_where_nothing_occurs():
    atoms = [NP, S, Atom("S", ("dcl",)), V0, V1]
    small = list(atoms)
    for res, arg in itertools.product(atoms, repeat=2):
        for slash, modes in itertools.product("/\\", ("", ",", ".")):
            small.append(Functor(res, slash, arg, modes))
    rng = random.Random(5)
    cats = small + [Functor(rng.choice(small), rng.choice("/\\"), rng.choice(small)) for _ in range(300)]
    failed_occurs = agreed = 0
    for p, t in [(rng.choice(cats), rng.choice(cats)) for _ in range(20_000)] + list(
            itertools.product(small, repeat=2)):
        ref: dict = {}
        try:
            ok = _reference(p, t, ref)
            cyclic = ok and _cyclic(ref)
        except RecursionError:   # it went round a cyclic binding it had made
            ok = cyclic = True
        got = unify(p, t)
        if cyclic:   # the reference bound a variable to a category it occurs in: refused now
            assert got is None, (str(p), str(t))
            failed_occurs += 1
        elif ok:
            assert got == ref, (str(p), str(t))
            agreed += 1
        else:
            assert got is None, (str(p), str(t))
        if got is not None:
            assert not _cyclic(got)
            assert not any(occurs_in(v, substitute(c, got), {}) for v in got for c in (p, t))
    assert agreed > 1_000 and failed_occurs > 50      # (the set exercises both)


def test_the_variable_mode_binds_alike_with_and_without_variables():
    """Every path of ``unify`` gives one answer where a ``_`` slash occurs: a pair of ground
    categories, and the same pair as the results of functors whose arguments bind a variable
    (``X/var`` against ``Y/NP``), bind the mode variable alike and accept alike."""
    atoms = [NP, S, Atom("S", ("dcl",))]
    small = list(atoms)
    for res, arg in itertools.product(atoms, repeat=2):
        for slash, modes in itertools.product("/\\", ("", ",", ".", "_")):
            small.append(Functor(res, slash, arg, modes))
    rng = random.Random(9)
    cats = small + [Functor(rng.choice(small), rng.choice("/\\"), rng.choice(small), rng.choice(("", "_", ",")))
                    for _ in range(300)]

    def variant(c):        # c with some of its slashes' modes changed: pairs that often unify
        if not c.is_functor:
            return c
        modes = rng.choice(("", ",", ".", "_")) if rng.random() < 0.5 else c.modes
        return Functor(variant(c.result), c.slash, variant(c.arg), modes)

    bound = refused = 0
    pairs = [(rng.choice(cats), rng.choice(cats)) for _ in range(3_000)]
    pairs += [(c, variant(c)) for c in cats for _ in range(8)]
    for p, t in pairs:
        got = unify(p, t)
        with_var = unify(Functor(p, "/", V0), Functor(t, "/", NP))
        assert (got is None) == (with_var is None), (str(p), str(t))
        if got is not None:
            assert with_var == {**got, 0: NP}, (str(p), str(t))
            bound += MODE in got
        refused += got is None and (p.has_vmode or t.has_vmode)
    assert bound > 500 and refused > 500


def test_a_bound_variable_mode_is_written_in_place_of_every_variable_mode():
    """As NLTK: the first mode bound (result, slash, then argument) is the one kept; where a
    functor's result and slash bound it, its argument's ``_`` slashes are read as bound; the
    category substituted gets it for every ``_`` of its own, not inside a variable's category."""
    cat = parse_category
    s = unify(cat("(S/_NP)/_NP"), cat("(S/,NP)/.NP"))
    assert s == {MODE: ","} and substitute(cat("S\\_NP"), s) == cat("S\\,NP")
    assert unify(cat("S/_(NP/_NP)"), cat("S/,(NP/.NP)")) is None       # the argument read as bound
    assert unify(cat("S/_(NP/_NP)"), cat("S/,(NP/,NP)")) == {MODE: ","}
    assert unify(cat("S/(NP/_NP)"), cat("S/(NP/.NP)")) == {MODE: "."}
    assert unify(cat("S/_NP"), cat("S/_NP")) == {MODE: "_"}
    assert substitute(cat("S\\_NP"), {MODE: "_"}) == cat("S\\_NP")
    # (the values NLTK gives, ``FunctionalCategory.can_unify`` and ``substitute`` on the same
    # categories): a variable met after the binding is bound to its category read as bound ...
    s = unify(cat("S/_var"), cat("S/,(NP/_NP)"))
    assert s == {0: cat("NP/,NP"), MODE: ","}
    assert substitute(cat("(S\\_var)/_NP"), s) == cat("(S\\,(NP/,NP))/,NP")
    # ... one met before it to the category as it is, which substitute puts in as it is
    s = unify(cat("var/_NP"), cat("(NP/_NP)/,NP"))
    assert s == {0: cat("NP/_NP"), MODE: ","}
    assert substitute(cat("var\\_NP"), s) == cat("(NP/_NP)\\,NP")
    assert substitute(cat("S/_NP"), {}) == cat("S/_NP") and substitute(cat("S/NP"), s) == cat("S/NP")


def test_deep_categories_do_not_overflow():
    depth = 5_000
    pat, tgt = V0, NP
    for _ in range(depth):
        pat, tgt = Functor(pat, "/", NP), Functor(tgt, "/", NP)
    assert unify(pat, tgt) == {0: NP}
    assert unify(V0, Functor(tgt, "\\", pat)) is None                 # var0 at the bottom of pat
    assert occurs_in(0, pat, {}) and not occurs_in(1, pat, {})


def test_cyclic_bindings_given_by_the_caller_are_refused_and_the_checks_end():
    for cyclic in ({0: V1, 1: V0}, {1: Functor(S, "/", V1)}, {0: Functor(S, "/", V1), 1: Functor(NP, "\\", V0)}):
        with pytest.raises(ValueError, match="cyclic bindings: variable"):
            unify(V0, V1, dict(cyclic))
        assert not occurs_in(2, Functor(V0, "/", V1), cyclic)    # ends on a cycle it does not find
        assert occurs_in(1, V1, cyclic)
    # substitute follows a cycle of variables a bounded number of steps (to one of them)
    assert substitute(V0, {0: V1, 1: V0}).is_var
    assert substitute(Functor(S, "/", V0), {0: V1, 1: V0}).is_functor
