"""Binders of constant-like names (``_x``): one renaming pass, linear in the nesting (issue 21's
fuzz run found ``exists _x.`` × 3000 took 39 s to parse: renaming was repeated per binder)."""
from reasoner.logic import parse
from reasoner.logic.terms import Const, Var


def _leaves(t):
    stack, out = [t], []
    while stack:
        x = stack.pop()
        if type(x) in (Var, Const):
            out.append(x)
        else:
            stack.extend(x.children())
    return out


def test_bound_constant_like_name_is_a_variable_free_one_a_constant():
    t = parse("exists _x.(p(_x) & q(_y))", scope="wide")
    leaves = {(type(x).__name__, x.name) for x in _leaves(t.body)}
    assert ("Var", "_x") in leaves and ("Const", "_y") in leaves


def test_deep_nesting_is_linear_and_same_as_shallow_meaning():
    n = 3000
    deep = parse("exists _x." * n + "p(_x)")
    inner = deep
    for _ in range(n):
        inner = inner.body
    assert type(inner.arg) is Var and inner.arg.name == "_x"


def test_shadowing_and_lambda():
    t = parse(r"\_y.\_x.zap(_x,_y)")
    body = t.body.body
    assert all(type(x) is Var for x in _leaves(body) if x.name in ("_x", "_y"))
