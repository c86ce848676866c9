"""solve_function's ``limit`` (the first solutions of the full search, in its order) and its
candidates remembered per H (the same solutions as computed afresh)."""
import pytest
from hypothesis import given
from hypothesis import strategies as st

from reasoner.logic import (
    Lam,
    Var,
    abstract_occurrences,
    alpha_key,
    normalize,
    parse,
    solve_function,
)
from reasoner.logic.ops import subterms
from reasoner.logic.unify import _function_candidates

from .test_properties import SETTINGS, terms

HS = [
    "cut(knife,cucumber) -> divided(cucumber)",
    r"exists x.(cut(knife,x) & moved(x) & connected(x,bowl) & divided(cucumber))",
    r"answer(\x.state(x) & loc(x,usa) & next_to(x,texas) & next_to(x,utah))",
    r"count(\x.river(x) & traverse(x,colorado)) = count(\y.river(y) & traverse(y,texas))",
    r"\x.largest(\y.city(y) & loc(y,x)) & state(x) & loc(x,usa)",
]


def _gs(h):
    """Arguments G to try against H: each distinct subterm of H, and each with one of its
    closed subterms abstracted (a G that is a λ-term, matched as an instance)."""
    out = {}
    for s in subterms(h):
        out.setdefault(alpha_key(s), s)
        for c in subterms(s):
            if c is not s and not c.children() and c.__class__.__name__ == "Const":
                lam = Lam(Var("z9"), abstract_occurrences(s, c, Var("z9")))
                out.setdefault(alpha_key(lam), lam)
    return list(out.values())


def _keys(fs):
    return [alpha_key(f) for f in fs]


def _assert_prefixes(h, g):
    full = solve_function(h, g)
    for n in range(len(full) + 2):
        assert _keys(solve_function(h, g, limit=n)) == _keys(full[:n])
    assert [str(f) for f in solve_function(h, g, limit=2)] == [str(f) for f in full[:2]]
    return len(full)


@pytest.mark.parametrize("text", HS)
def test_limited_search_is_the_full_searchs_prefix(text):
    h = normalize(parse(text))
    for g in _gs(h):
        _assert_prefixes(h, g)


@pytest.mark.parametrize("h, g", [(HS[2], r"\z.next_to(x,z)"), (HS[2], r"\a b.next_to(a,b)"),
                                  (HS[3], r"\p.count(p)")])
def test_limit_cuts_a_search_with_several_solutions(h, g):
    h, g = normalize(parse(h)), parse(g)
    assert _assert_prefixes(h, g) >= 2


@SETTINGS
@given(terms(), st.data())
def test_limited_search_prefix_property(h, data):
    h = normalize(h)
    subs = list(subterms(h))
    g = data.draw(st.sampled_from(subs))
    if data.draw(st.booleans()):
        leaves = [c for c in subterms(g) if not c.children()]
        c = data.draw(st.sampled_from(leaves))
        g = Lam(Var("z9"), abstract_occurrences(g, c, Var("z9")))
    _assert_prefixes(h, g)


def test_candidates_remembered_give_the_same_solutions():
    h = normalize(parse(HS[1]))
    g = parse("cucumber")
    _function_candidates.cache_clear()
    fresh = [str(f) for f in solve_function(h, g)]
    again = [str(f) for f in solve_function(normalize(parse(HS[1])), g)]  # equal H, another object
    assert fresh == again and fresh
    assert _function_candidates.cache_info().hits >= 1
    cands = [s for s, _ in _function_candidates(h)]
    assert len({alpha_key(s) for s in cands}) == len(cands)  # distinct up to α
    assert [s._size for s in cands] == sorted((s._size for s in cands), reverse=True)


@pytest.mark.parametrize("bad", [-1, 1.5, "2"])
def test_limit_must_be_a_non_negative_int(bad):
    with pytest.raises(ValueError, match="limit"):
        solve_function(parse("divided(cucumber)"), parse("cucumber"), limit=bad)


@SETTINGS
@given(terms(), st.data())
def test_candidates_skipped_by_their_key_do_not_match(h, data):
    """solve_function skips a candidate whose rigid key differs from G's body's: match would
    have failed on it (None or outside the fragment)."""
    from reasoner.errors import UnificationError
    from reasoner.logic.ops import uncurry
    from reasoner.logic.unify import _rigid_key, match
    h = normalize(h)
    g = data.draw(st.sampled_from(list(subterms(h))))
    leaves = [c for c in subterms(g) if not c.children()]
    c = data.draw(st.sampled_from(leaves))
    g = normalize(Lam(Var("z9"), abstract_occurrences(g, c, Var("z9"))))
    gvars, body = [], g
    while isinstance(body, Lam):
        gvars.append(body.var)
        body = body.body
    head = uncurry(body)[0]
    if not gvars or (isinstance(head, Var) and head in gvars):
        return
    for s, key in _function_candidates(h):
        assert key == _rigid_key(s)
        if key != _rigid_key(body):
            try:
                assert match(body, s, gvars) is None
            except UnificationError:
                pass
