"""Differential test against nltk.sem.logic over every expression in NLTK's own logic.doctest.

For each expression NLTK parses we check: our parse is α-equal to NLTK's (converted), NLTK
parses our canonical print back to the same term, the free variables agree, and our β-normal
form is α-equal to NLTK's ``simplify()``. Deliberate differences are listed in ``WE_ACCEPT``.
"""
import ast
import doctest
from pathlib import Path

import pytest

from reasoner.errors import ParseError

nltk_logic = pytest.importorskip("nltk.sem.logic")

from reasoner.logic import (All, And, App, Eq, Exists, Iff, Imp, Lam, Not, Or, Var, alpha_equivalent,
                            free_names, make_name, normalize, parse)

DOCTEST = Path(nltk_logic.__file__).resolve().parent.parent / "test" / "logic.doctest"

# NLTK rejects these, we accept them on purpose: any name may be bound (our binder turns the
# constant into a variable in its scope) and any name may be applied (types decide, not names).
WE_ACCEPT = {
    r"\walk.walk(x)": "a constant-looking name may be λ-bound",
    r"all walk.walk(john)": "a constant-looking name may be quantified",
    r"x(john)": "an individual-variable-looking name may be applied (type inference decides)",
}


def _corpus() -> list[str]:
    """Every string literal given to read_expr/fromstring/tlp.parse or listed as an example."""
    found: list[str] = []
    parser = doctest.DocTestParser()
    for ex in parser.get_examples(DOCTEST.read_text(encoding="utf-8")):
        try:
            tree = ast.parse(ex.source)
        except SyntaxError:
            continue
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and node.args and isinstance(node.args[0], ast.Constant) \
                    and isinstance(node.args[0].value, str):
                f = node.func
                name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
                owner = getattr(f.value, "id", "") if isinstance(f, ast.Attribute) else ""
                if name == "read_expr" or (name == "fromstring" and owner == "Expression") or (
                        name == "parse" and owner == "tlp"):
                    found.append(node.args[0].value)
            if isinstance(node, ast.Assign) and isinstance(node.value, ast.List) and any(
                    getattr(t, "id", "") == "examples" for t in node.targets):
                found.extend(e.value for e in node.value.elts if isinstance(e, ast.Constant))
    return list(dict.fromkeys(found))


CORPUS = _corpus()


def from_nltk(expr, bound=frozenset()):
    """Convert an NLTK expression to our term (small terms: recursion is fine here)."""
    L = nltk_logic
    if isinstance(expr, L.ApplicationExpression):
        return App(from_nltk(expr.function, bound), from_nltk(expr.argument, bound))
    if isinstance(expr, L.LambdaExpression):
        v = expr.variable.name
        return Lam(Var(v), from_nltk(expr.term, bound | {v}))
    if isinstance(expr, L.AllExpression):
        v = expr.variable.name
        return All(Var(v), from_nltk(expr.term, bound | {v}))
    if isinstance(expr, L.ExistsExpression):
        v = expr.variable.name
        return Exists(Var(v), from_nltk(expr.term, bound | {v}))
    if isinstance(expr, L.NegatedExpression):
        return Not(from_nltk(expr.term, bound))
    for cls, ours in ((L.AndExpression, And), (L.OrExpression, Or), (L.ImpExpression, Imp),
                      (L.IffExpression, Iff), (L.EqualityExpression, Eq)):
        if isinstance(expr, cls):
            return ours(from_nltk(expr.first, bound), from_nltk(expr.second, bound))
    if isinstance(expr, L.AbstractVariableExpression):
        name = expr.variable.name
        return Var(name) if name in bound else make_name(name)
    raise AssertionError(f"unknown NLTK expression {type(expr).__name__}")


def nltk_parse(text):
    try:
        return nltk_logic.Expression.fromstring(text)
    except nltk_logic.LogicalExpressionException:
        return None


def test_corpus_is_the_whole_doctest():
    assert len(CORPUS) >= 100
    assert r"\x.\y.sees(x,y)(john)(mary)" in CORPUS


@pytest.mark.parametrize("text", CORPUS)
def test_against_nltk(text):
    theirs = nltk_parse(text)
    if theirs is None:
        if text in WE_ACCEPT:
            parse(text)  # we accept it (see WE_ACCEPT for why)
        else:
            with pytest.raises(ParseError) as info:  # NLTK's malformed examples: we reject too
                parse(text)
            assert info.value.line is not None and info.value.column is not None
        return
    ours = parse(text)
    assert alpha_equivalent(ours, from_nltk(theirs)), (str(ours), str(theirs))
    back = nltk_parse(str(ours))
    assert back is not None and alpha_equivalent(from_nltk(back), ours), str(ours)
    assert parse(ours.unicode()) == ours
    assert free_names(ours) == {v.name for v in theirs.free()}
    nf = normalize(ours)
    assert alpha_equivalent(nf, from_nltk(theirs.simplify())), (str(nf), str(theirs.simplify()))


def test_the_listed_differences_are_real():
    for text in WE_ACCEPT:
        assert text in CORPUS and nltk_parse(text) is None


# -- types: NLTK's type checker (LogicParser(type_check=True)) on the doctest's typed examples --

def _typed_corpus() -> list[tuple[str, dict]]:
    found = []
    for ex in doctest.DocTestParser().get_examples(DOCTEST.read_text(encoding="utf-8")):
        try:
            tree = ast.parse(ex.source)
        except SyntaxError:
            continue
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and \
                    node.func.attr == "parse" and getattr(node.func.value, "id", "") == "tlp" and \
                    node.args and isinstance(node.args[0], ast.Constant):
                sig = {}
                if len(node.args) > 1 and isinstance(node.args[1], ast.Dict):
                    sig = {k.value: v.value for k, v in zip(node.args[1].keys, node.args[1].values)}
                elif len(node.args) > 1:
                    continue  # a signature computed at run time
                found.append((node.args[0].value, sig))
    return list(dict.fromkeys((t, tuple(sorted(s.items()))) for t, s in found))


TYPED = _typed_corpus()

# NLTK's checker types every individual-variable-looking name (x, y, c…) as e; we do not (a
# λ-bound f or g may be an action phrase of type t, as in \f g.before(f,g)), so we accept:
WE_TYPE = {
    r"\x y.see(x,y)(\x.man(x))": "x, y are not forced to type e",
}


def _nltk_type_to_ours(text: str):
    from reasoner.logic import parse_type
    return parse_type(text)  # each NLTK '?' becomes a distinct type variable


@pytest.mark.parametrize("text, sig", TYPED)
def test_types_against_nltk(text, sig):
    from reasoner.errors import LogicTypeError
    from reasoner.logic import infer_types
    sig = dict(sig)
    try:
        theirs = nltk_logic.LogicParser(type_check=True).parse(text, sig or None)
    except (nltk_logic.TypeException, nltk_logic.InconsistentTypeHierarchyException):
        if text in WE_TYPE:
            infer_types(parse(text), sig)  # we type it (see WE_TYPE)
        else:
            with pytest.raises(LogicTypeError):
                infer_types(parse(text), sig)
        return
    # our type and NLTK's must agree wherever both are determined (NLTK's '?' is unknown)
    infer_types(parse(text), sig, expect=_nltk_type_to_ours(str(theirs.type)))


def test_typed_corpus_is_there():
    assert len(TYPED) >= 30 and set(WE_TYPE) <= {t for t, _ in TYPED}
