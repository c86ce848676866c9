"""The two normalisers of ``reasoner.logic.normal`` (issue 26): the recursive fast path
(``_normalize_fast``) and the stack machine it falls back to past ``FAST_DEPTH``
(``_normalize``) give the same normal form — the same tree with the same binder names, ``repr``
for ``repr`` — and the same errors, on NLTK's doctest expressions, the fuzz seeds, generated
terms and terms around the depth where one hands over to the other."""
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from reasoner.errors import NormalizationError, ParseError
from reasoner.logic import App, Const, Lam, Not, Var, normal, normalize, parse
from reasoner.logic.normal import FAST_DEPTH, _normalize, _normalize_fast

from .test_properties import terms

STEPS, SIZE = normal.DEFAULT_MAX_STEPS, normal.DEFAULT_MAX_SIZE


def both(term, max_steps=STEPS, max_size=SIZE):
    """(fast result or error, machine result or error), each as (repr, error message)."""
    out = []
    for fn in (_normalize_fast, _normalize):
        try:
            t = fn(term, max_steps, max_size)
            out.append((repr(t), t._size, None))
        except NormalizationError as exc:
            out.append((None, None, exc.message))
    return out


def same(term, **kw):
    fast, machine = both(term, **kw)
    assert fast == machine, term


def test_nltk_doctest_expressions():
    pytest.importorskip("nltk")
    from .test_nltk_differential import CORPUS
    checked = 0
    for text in CORPUS:
        try:
            term = parse(text)
        except ParseError:  # texts NLTK accepts and we refuse: tested in test_nltk_differential
            continue
        same(term)
        checked += 1
    assert checked > 100


def test_fuzz_seeds_and_capture():
    texts = [r"(\x.f(x))(a)", r"(\f.\x.f(f(x)))(\y.g(y))", r"(\x y.x(y))(y)", r"(\x.\y.y(x))(y)(x)",
             r"(\x.\x1.\x2.r(x,x1,x2))(x1)", r"(\M N F.M(N(F)))(\F x.F(F(x)), \F x.F(F(F(x))))",
             r"all x.(\y.exists x.r(x,y))(x)", r"(\P.-P(a) & (P(b) | P(c)))(\z.q(z) -> s(z))",
             r"(\x.g(x,x))((\x.g(x,x))((\x.g(x,x))(a)))", r"\x.(\y.y)(\z.x(z))", r"(\x.x)(all y.p(y))(a)"]
    for text in texts:
        same(parse(text))
        same(parse(text, scope="wide"))


def test_bounds_give_the_same_errors():
    omega = parse(r"(\x.x(x))(\x.x(x))")
    same(omega, max_steps=50)
    same(parse(r"(\x.g(x,x))(" * 12 + "a" + ")" * 12), max_size=100)
    same(parse(r"(\f.\x.f(f(f(x))))(\y.h(y,y))(a)"), max_size=10)


def _chain(n):
    t = Const("obj")
    f = Lam(Var("x"), App(Const("ff"), Var("x")))
    for _ in range(n):
        t = App(f, t)
    return t


def _negations(n):
    """n negations around a redex: each one a nested call of the fast path."""
    t = App(Lam(Var("x"), App(Const("ff"), Var("x"))), Const("obj"))
    for _ in range(n):
        t = Not(t)
    return t


@pytest.mark.parametrize("n", [FAST_DEPTH - 1, FAST_DEPTH, FAST_DEPTH + 1, 3 * FAST_DEPTH])
def test_around_the_hand_over(n):
    term = _negations(n)
    want = _normalize(term, STEPS, SIZE)
    assert normalize(term) == want and repr(normalize(term)) == repr(want)
    if n > FAST_DEPTH:
        with pytest.raises(normal._TooDeep):
            _normalize_fast(term, STEPS, SIZE)
    else:
        assert repr(_normalize_fast(term, STEPS, SIZE)) == repr(want)


def test_chains_take_no_depth():
    """The last argument of a neutral spine is normalised in a loop: a chain of 10,000 redexes
    stays on the fast path, the same normal form as the machine's."""
    term = _chain(10_000)
    nf = _normalize_fast(term, STEPS, SIZE)
    assert nf._size == 2 * 10_000 + 1 and str(nf).startswith("ff(ff(")
    assert nf == _normalize(term, STEPS, SIZE)


def test_deep_terms_still_normalise():
    nf = normalize(_negations(10_000))
    assert nf._size == 10_000 + 3 and str(nf).startswith("--")


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(terms(depth=5, free=("u", "w")))
def test_generated_terms(term):
    same(term)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(terms(depth=5), st.integers(1, 30))
def test_generated_terms_small_bounds(term, bound):
    same(term, max_steps=bound)
    same(term, max_size=bound)


def test_a_caller_near_the_recursion_limit_gets_the_machine():
    """Called with little of Python's stack left, the fast path's RecursionError hands over."""
    import sys
    term = _negations(FAST_DEPTH - 10)
    want = repr(_normalize(term, STEPS, SIZE))
    frame, depth = sys._getframe(), 0
    while frame is not None:
        frame, depth = frame.f_back, depth + 1

    def deep(k):
        return repr(normalize(term)) if k == 0 else deep(k - 1)
    assert deep(sys.getrecursionlimit() - depth - 60) == want


def _church(n):
    return r"(\F x." + "F(" * n + "x" + ")" * n + ")"


# β-steps that leave an application and no arguments, where the fast path's weak-head loop stops
# and goes back to its test for a neutral head (issue 26): Church arithmetic (the body of a numeral
# under a read-back F), a body whose head is a closure, arguments left after the λs, a variable
# bound to a read-back variable, a redex inside an argument
EARLY_STOP = [
    rf"(\M N F.M(N(F)))({_church(6)},{_church(6)})",
    rf"(\M N F.M(N(F)))({_church(2)},{_church(3)})(g)(a)",
    rf"(\M N.N(M))({_church(2)}, {_church(3)})",
    rf"(\M N F x.M(F)(N(F)(x)))({_church(2)}, {_church(3)})",
    r"(\x.x(a))(\y.y)", r"(\f.f(f(a)))(\y.g(y, y))", r"(\f x.f(x))(\y.y)(b)",
    r"(\x.\y.x(y))(\z.h(z))(c)", r"(\x.x)(\y.f(y))(c)", r"(\x y.y(x))(a)(\z.z(z))",
    r"(\F.F(F(\x.x)))(\g.\y.g(g(y)))", r"\y.(\f.f(y, f(y, y)))(\u v.k(u, (\w.w)(v)))",
    r"(\x.(\y.y(x))(\z.z))(a) & (\p.p(b))(\q.-q)",
]


def _steps_needed(term):
    """The least step bound under which the stack machine normalises ``term``."""
    bound = 1
    while True:
        try:
            _normalize(term, bound, SIZE)
            return bound
        except NormalizationError:
            bound += 1


@pytest.mark.parametrize("text", EARLY_STOP)
def test_a_step_that_leaves_an_application(text):
    """Both normalisers give the same normal form and count the same β-steps: each succeeds under
    the least bound the machine needs and fails, with the same message, under one step less."""
    term = parse(text)
    same(term)
    same(parse(text, scope="wide"))
    need = _steps_needed(term)
    same(term, max_steps=need)
    fast, machine = both(term, max_steps=need - 1)
    assert fast == machine and fast[2] is not None and "exceeded" in fast[2]


def test_church_product():
    """6 × 6 by Church numerals (the benchmark's row): F applied 36 times, the binders F and x."""
    nf = normalize(parse(EARLY_STOP[0]))
    assert str(nf) == r"\F x." + "F(" * 36 + "x" + ")" * 36
    assert nf == _normalize(parse(EARLY_STOP[0]), STEPS, SIZE)
