"""The library's unchecked constructors (``terms.mk_*`` and their copies inlined in the reader and
the normaliser, issue 26) make a node as a mutable twin and then give it its class: what comes
out is an ordinary immutable term, equal to (and hashing as) the one the public constructors make,
and no twin is ever seen."""
import copy
import pickle

import pytest

from reasoner.logic import (
    All,
    And,
    App,
    Const,
    Eq,
    Exists,
    Lam,
    Not,
    Or,
    Var,
    normalize,
    parse,
)
from reasoner.logic.ops import subterms
from reasoner.logic.terms import (
    _AppM,
    _BinaryM,
    _BinderM,
    _LeafM,
    _NotM,
    mk_app,
    mk_binary,
    mk_binder,
    mk_leaf,
    mk_not,
)

TWINS = (_AppM, _BinaryM, _BinderM, _LeafM, _NotM)
x, f, a = Var("x"), Const("f"), Const("a")


@pytest.mark.parametrize("made, public", [
    (mk_app(f, x), App(f, x)),
    (mk_binary(And, x, a), And(x, a)),
    (mk_binary(Or, x, a), Or(x, a)),
    (mk_binary(Eq, x, a), Eq(x, a)),
    (mk_binder(Lam, x, mk_app(f, x)), Lam(x, App(f, x))),
    (mk_binder(All, x, x), All(x, x)),
    (mk_binder(Exists, x, x), Exists(x, x)),
    (mk_leaf(Var, "y"), Var("y")),
    (mk_leaf(Const, "knife"), Const("knife")),
    (mk_not(x), Not(x)),
])
def test_made_nodes_are_the_public_kind(made, public):
    assert type(made) is type(public) and made == public and hash(made) == hash(public)
    assert made._size == public._size and repr(made) == repr(public)
    with pytest.raises(AttributeError):
        made._hash = 0
    with pytest.raises(AttributeError):
        del made._size
    assert pickle.loads(pickle.dumps(made)) == made and copy.deepcopy(made) is made


def test_parsed_and_normalised_terms_hold_no_twin():
    texts = [r"(\M N F.M(N(F)))(\F x.F(F(F(x))), \F x.F(F(x)))", r"(\x.(p(x) & q(x) & r(x)))(a)",
             r"all x.(f(g(h(x))) -> -exists y.(x = y | x != y))", r"(\x.ff(x))((\x.ff(x))(obj))"]
    for text in texts:
        for term in (parse(text), normalize(parse(text)), parse(text, scope="wide")):
            kinds = {type(t) for t in subterms(term)}
            assert not kinds & set(TWINS), text
            for t in subterms(term):
                with pytest.raises(AttributeError):
                    t._hash = 0
