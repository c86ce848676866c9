"""Property tests (hypothesis) over generated well-typed terms."""
import itertools

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from reasoner.logic import (All, And, App, Const, E, Eq, Exists, FunctionType, Iff, Imp, Lam, Not,
                            Or, T, Var, alpha_equivalent, alpha_key, equivalent, free_names,
                            infer_types, is_normal, normalize, parse, substitute)

ET = FunctionType(E, T)
EET = FunctionType(E, FunctionType(E, T))
SIG = {"knife": E, "cucumber": E, "bowl": E, "divided": ET, "moved": ET, "cut": EET,
       "connected": EET}
CONSTS = {E: ["knife", "cucumber", "bowl"], ET: ["divided", "moved"], EET: ["cut", "connected"]}
VARNAMES = ["x", "y", "z", "u", "w"]
SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def terms(draw, ty=T, ctx=(), depth=4, free=()):
    """A term of type ``ty``; ``ctx`` holds bound (name, type) pairs, ``free`` free e-variables."""
    in_scope = [n for n, t in ctx if t == ty and all(m != n for m, _ in ctx[ctx.index((n, t)) + 1:])] + ([n for n in free] if ty == E else [])
    leaves = [Const(c) for c in CONSTS.get(ty, [])] + [Var(n) for n in in_scope]
    if depth <= 0 or (leaves and draw(st.integers(0, 3)) == 0):
        if leaves:
            return draw(st.sampled_from(leaves))
    choices = ["redex"]
    if isinstance(ty, FunctionType):
        choices.append("lam")
    if ty == T:
        choices += ["atom", "not", "bin", "quant", "eq"]
    kind = draw(st.sampled_from(choices)) if depth > 0 else None
    d = depth - 1
    if kind == "lam" or (kind is None and isinstance(ty, FunctionType)):
        name = draw(st.sampled_from(VARNAMES))
        return Lam(Var(name), draw(terms(ty.res, ctx + ((name, ty.arg),), max(d, 0), free)))
    if kind == "atom" or kind is None:
        if kind is None and ty != T:
            return draw(st.sampled_from(leaves))
        if draw(st.booleans()):
            return App(Const(draw(st.sampled_from(CONSTS[ET]))), draw(terms(E, ctx, d, free)))
        return App(App(Const(draw(st.sampled_from(CONSTS[EET]))), draw(terms(E, ctx, d, free))),
                   draw(terms(E, ctx, d, free)))
    if kind == "not":
        return Not(draw(terms(T, ctx, d, free)))
    if kind == "bin":
        cls = draw(st.sampled_from([And, Or, Imp, Iff]))
        return cls(draw(terms(T, ctx, d, free)), draw(terms(T, ctx, d, free)))
    if kind == "eq":
        return Eq(draw(terms(E, ctx, d, free)), draw(terms(E, ctx, d, free)))
    if kind == "quant":
        name = draw(st.sampled_from(VARNAMES))
        cls = draw(st.sampled_from([All, Exists]))
        return cls(Var(name), draw(terms(T, ctx + ((name, E),), d, free)))
    # a β-redex of type ty: (λv:σ.body)(arg)
    arg_ty = draw(st.sampled_from([E, ET]))
    name = draw(st.sampled_from(VARNAMES))
    body = draw(terms(ty, ctx + ((name, arg_ty),), d, free))
    return App(Lam(Var(name), body), draw(terms(arg_ty, ctx, d, free)))


def rename_bound(term, counter=None):
    """α-rename every binder to a fresh name (test helper; small terms, recursion is fine)."""
    counter = counter or itertools.count()

    def go(t, env):
        if isinstance(t, Var):
            return env.get(t.name, t)
        if isinstance(t, Const):
            return t
        if isinstance(t, (Lam, All, Exists)):
            new = Var(f"r{next(counter)}")
            return type(t)(new, go(t.body, {**env, t.var.name: new}))
        if isinstance(t, App):
            return App(go(t.fn, env), go(t.arg, env))
        if isinstance(t, Not):
            return Not(go(t.body, env))
        return type(t)(go(t.left, env), go(t.right, env))

    return go(term, {})


@SETTINGS
@given(terms())
def test_print_parse_round_trip(t):
    from reasoner.logic.parser import _parser
    assert parse(str(t)) == t
    assert parse(t.unicode()) == t
    assert _parser().parse(t.unicode()) == t  # lark's own parser builds the same term


@SETTINGS
@given(st.sampled_from([T, ET, EET, E]).flatmap(lambda ty: terms(ty)))
def test_typed_terms_normalise_and_keep_their_type(t):
    before = infer_types(t, SIG).type
    nf = normalize(t)
    assert is_normal(nf)
    infer_types(nf, SIG, expect=before)  # subject reduction (the type may get more general)
    assert alpha_equivalent(normalize(nf), nf)  # idempotent
    assert free_names(nf) <= free_names(t)


@SETTINGS
@given(terms())
def test_normal_form_invariant_under_alpha_renaming(t):
    r = rename_bound(t)
    assert alpha_equivalent(t, r) and alpha_key(t) == alpha_key(r)
    assert alpha_equivalent(normalize(t), normalize(r))


@SETTINGS
@given(terms(T, free=("x", "y"), depth=3), terms(E, free=("x", "y"), depth=2),
       terms(E, free=("y",), depth=2))
def test_substitution_lemma(m, n, l):
    # M[x:=N][y:=L] ≡α M[y:=L][x:=N[y:=L]]   (x ≠ y, x not free in L)
    x, y = Var("x"), Var("y")
    lhs = substitute(substitute(m, x, n), y, l)
    rhs = substitute(substitute(m, y, l), x, substitute(n, y, l))
    assert alpha_equivalent(lhs, rhs)


@SETTINGS
@given(terms(T, free=("x",), depth=3), terms(E, depth=2))
def test_beta_is_substitution(body, arg):
    assert alpha_equivalent(normalize(App(Lam(Var("x"), body), arg)),
                            normalize(substitute(body, Var("x"), arg)))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(terms(T, depth=3))
def test_normal_form_is_logically_equivalent(t):
    assert equivalent(t, normalize(t))


nltk_logic = pytest.importorskip("nltk.sem.logic")


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(terms())
def test_agrees_with_nltk_on_random_terms(t):
    from .test_nltk_differential import from_nltk
    theirs = nltk_logic.Expression.fromstring(str(t))
    assert alpha_equivalent(from_nltk(theirs), t)
    assert alpha_equivalent(from_nltk(theirs.simplify()), normalize(t))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(list("\\λx yPQab().,&|-!=<>¬∧∨→↔∀∃") + ["all ", "exists ", "->",
                                                                    "knife", "<->"]),
                max_size=30).map("".join))
def test_any_text_parses_or_fails_cleanly(text):
    from lark.exceptions import UnexpectedInput

    from reasoner.errors import ParseError
    from reasoner.logic.parser import _parser
    from reasoner.logic.reader import read
    fast = read(text)  # the hand-written reader agrees with lark's own parser
    try:
        slow = _parser().parse(text)
    except UnexpectedInput:
        slow = None
    assert fast == slow
    try:
        t = parse(text)
    except ParseError as err:
        assert err.line is not None and err.column is not None and err.message
    else:
        assert parse(str(t)) == t
