"""CCG combinators at the level of categories, each naming the semantic operation it implies.

Binary rules (left, right) → result, with the semantics built by :mod:`.semantics`:

=======  =====================================  ===========================
``>``    X/Y  Y      ⇒ X                         f(a)
``<``    Y    X\\Y   ⇒ X                         f(a)
``>B``   X/Y  Y/Z    ⇒ X/Z                       λz.f(g(z))
``<B``   Y\\Z X\\Y   ⇒ X\\Z                      λz.f(g(z))
``>Bx``  X/Y  Y\\Z   ⇒ X\\Z    (crossed)         λz.f(g(z))
``<Bx``  Y/Z  X\\Y   ⇒ X/Z     (crossed)         λz.f(g(z))
``>S``   (X/Y)/Z  Y/Z      ⇒ X/Z                 λz.f(z)(g(z))
``<Sx``  Y/Z  (X\\Y)/Z     ⇒ X/Z                 λz.f(z)(g(z))
``>T``   X  (T\\X)|…  ⇒ raise X to T/(T\\X)       λF.F(a)
``<T``   (T/X)|…  X   ⇒ raise X to T\\(T/X)       λF.F(a)
=======  =====================================  ===========================

Type raising is triggered by a neighbour, as in NLTK: a primitive category is raised against
the innermost functor of an adjacent category of two or more arguments. Slash modes restrict
rules: ``,`` forbids composition and substitution, ``.`` forbids the crossed rules. The rule
set of a grammar is a tuple of these names (``DEFAULT_RULES``, ``NLTK_RULES``, ...).
"""
from __future__ import annotations

from functools import lru_cache

from .category import Category, Functor, innermost, substitute, unify

BINARY_RULES = (">", "<", ">B", "<B", ">Bx", "<Bx", ">S", "<Sx")
RAISING_RULES = (">T", "<T")
ALL_RULES = BINARY_RULES + RAISING_RULES

APPLICATION_RULES = (">", "<")
COMPOSITION_RULES = (">B", "<B", ">Bx", "<Bx")
SUBSTITUTION_RULES = (">S", "<Sx")
#: The rule set equivalent to NLTK's ``chart.DefaultRuleSet``.
NLTK_RULES = APPLICATION_RULES + COMPOSITION_RULES + SUBSTITUTION_RULES + RAISING_RULES
#: The thesis's rules: application only.
DEFAULT_RULES = APPLICATION_RULES

RULE_SETS = {
    "application": APPLICATION_RULES,
    "composition": COMPOSITION_RULES,
    "substitution": SUBSTITUTION_RULES,
    "raising": RAISING_RULES,
    "nltk": NLTK_RULES,
    "all": ALL_RULES,
}

# semantic operations: how the result's meaning is built from (left, right)
APP_LEFT_FN = "app<"      # left is the function: L(R)
APP_RIGHT_FN = "app>"     # right is the function: R(L)
COMP_LEFT_FN = "comp<"    # λz.L(R(z))
COMP_RIGHT_FN = "comp>"   # λz.R(L(z))
SUB_LEFT_FN = "sub<"      # λz.L(z)(R(z))
SUB_RIGHT_FN = "sub>"     # λz.R(z)(L(z))


_INTERNED: dict = {}


def intern(cat: Category) -> Category:
    """One shared object per distinct category (equality checks become identity checks)."""
    return _INTERNED.setdefault(cat, cat)


def expand_rules(names) -> tuple[str, ...]:
    """Rule names and set names (``nltk``, ``composition``) → a tuple of rule names in
    canonical order. Unknown names raise ``ValueError`` naming them."""
    chosen = set()
    for name in names:
        if name in RULE_SETS:
            chosen.update(RULE_SETS[name])
        elif name in ALL_RULES:
            chosen.add(name)
        else:
            raise ValueError(f"unknown combinator {name!r} (known: {' '.join(ALL_RULES)}; "
                             f"sets: {' '.join(RULE_SETS)})")
    return tuple(r for r in ALL_RULES if r in chosen)


@lru_cache(maxsize=200_000)
def combine_all(rules: tuple, left: Category, right: Category) -> tuple:
    """``(rule, result, op)`` for every rule of ``rules`` that combines (left, right)
    (:func:`combinations`, memoised)."""
    return combinations(rules, left, right)


#: What each binary rule needs of the pair before it is tried: 1 a forward left functor, 2 a
#: backward right functor, 4 both categories functors (see :func:`_combine`).
_NEEDS = {">": 1, "<": 2, ">B": 5, ">Bx": 5, ">S": 5, "<Sx": 5, "<B": 6, "<Bx": 6}


def combinations(rules: tuple, left: Category, right: Category) -> tuple:
    """``(rule, result, op)`` for every rule of ``rules`` that combines (left, right), in the
    order of ``rules`` (results interned); not memoised. Each rule needs a forward functor on
    the left or a backward one on the right, so a pair with neither is answered at once."""
    lf, rf = left.is_functor, right.is_functor
    have = ((1 if lf and left.slash == "/" else 0) | (2 if rf and right.slash == "\\" else 0))
    if not have:
        return ()
    if left.plain and right.plain:
        return _plain_combinations(rules, left, right, have, lf, rf)
    if lf and rf:
        have |= 4
    out = []
    for rule in rules:
        need = _NEEDS.get(rule)
        if need is None or need & have != need:
            continue
        res = _RULES[rule](left, right)
        if res is not None:
            out.append((rule, intern(res[0]), res[1]))
    return tuple(out)


def _plain_combinations(rules, left, right, have, lf, rf) -> tuple:
    """:func:`combinations` of two plain categories (no variable, no feature: unifying is
    equality, substituting the identity), the rules of :func:`_combine` in one pass (checked
    against it by ``tests/ccg/test_chart_combinations.py``). Equality is tested on the cached
    hashes first (most pairs differ)."""
    found = []
    if have & 1:                                  # X/Y on the left
        y = left.arg
        yh = y._hash
        if yh == right._hash and (y is right or y == right):
            found.append((">", left.result, APP_LEFT_FN))
        if rf:
            rr = right.result
            compose = "," not in left.modes and "," not in right.modes
            if compose and yh == rr._hash and (y is rr or y == rr):
                if right.slash == "/":
                    found.append((">B", Functor(left.result, "/", right.arg, right.modes),
                                  COMP_LEFT_FN))
                elif "." not in left.modes and "." not in right.modes:
                    found.append((">Bx", Functor(left.result, "\\", right.arg, right.modes),
                                  COMP_LEFT_FN))
            if compose and right.slash == "/":
                fr = left.result                  # >S: (X/Y)/Z  Y/Z
                if (fr.is_functor and fr.slash == "/" and y.is_atom and fr.arg == rr
                        and y == right.arg):
                    found.append((">S", Functor(fr.result, "/", right.arg, right.modes),
                                  SUB_LEFT_FN))
                if (rr.is_functor and rr.slash == "\\" and right.arg.is_atom  # <Sx: Y/Z (X\Y)/Z
                        and "." not in left.modes and "." not in right.modes
                        and rr.arg == left.result and right.arg == y):
                    found.append(("<Sx", Functor(rr.result, "/", y, left.modes), SUB_RIGHT_FN))
    if have & 2:                                  # X\Y on the right
        y = right.arg
        yh = y._hash
        if yh == left._hash and (y is left or y == left):
            found.append(("<", right.result, APP_RIGHT_FN))
        if lf:
            lr = left.result
            if (yh == lr._hash and (y is lr or y == lr) and "," not in left.modes
                    and "," not in right.modes):
                if left.slash == "\\":
                    found.append(("<B", Functor(right.result, "\\", left.arg, left.modes),
                                  COMP_RIGHT_FN))
                elif "." not in left.modes and "." not in right.modes:
                    found.append(("<Bx", Functor(right.result, "/", left.arg, left.modes),
                                  COMP_RIGHT_FN))
    if not found:
        return ()
    if len(found) > 1:
        order = {r: n for n, r in enumerate(rules)}
        found.sort(key=lambda f: order.get(f[0], len(order)))
    return tuple((r, intern(c), op) for r, c, op in found if r in rules)


def _combine(rule: str, left: Category, right: Category):
    fn = _RULES.get(rule)
    return None if fn is None else fn(left, right)


def _fwd_app(left, right):                  # >: X/Y  Y  ⇒ X
    if left.is_functor and left.slash == "/":
        s = unify(left.arg, right)
        if s is not None:
            return substitute(left.result, s), APP_LEFT_FN
    return None


def _bwd_app(left, right):                  # <: Y  X\Y  ⇒ X
    if right.is_functor and right.slash == "\\":
        s = unify(right.arg, left)
        if s is not None:
            return substitute(right.result, s), APP_RIGHT_FN
    return None


def _fwd_comp(left, right, crossed_rule: bool):   # >B, >Bx: X/Y  Y|Z  ⇒ X|Z
    if not (left.is_functor and right.is_functor) or left.slash != "/":
        return None
    if not (left.can_compose and right.can_compose):
        return None
    crossed = right.slash == "\\"
    if crossed != crossed_rule or (crossed and not (left.can_cross and right.can_cross)):
        return None
    s = unify(left.arg, right.result)
    if s is None:
        return None
    return Functor(substitute(left.result, s), right.slash, substitute(right.arg, s),
                   right.modes), COMP_LEFT_FN


def _bwd_comp(left, right, crossed_rule: bool):   # <B, <Bx: Y|Z  X\Y  ⇒ X|Z
    if not (left.is_functor and right.is_functor) or right.slash != "\\":
        return None
    if not (left.can_compose and right.can_compose):
        return None
    crossed = left.slash == "/"
    if crossed != crossed_rule or (crossed and not (left.can_cross and right.can_cross)):
        return None
    s = unify(right.arg, left.result)
    if s is None:
        return None
    return Functor(substitute(right.result, s), left.slash, substitute(left.arg, s),
                   left.modes), COMP_RIGHT_FN


def _fwd_sub(left, right):                  # >S: (X/Y)/Z  Y/Z  ⇒ X/Z
    f, g = left, right
    if not (f.is_functor and g.is_functor):
        return None
    if not (f.slash == "/" and g.slash == "/" and f.result.is_functor
            and f.result.slash == "/" and f.arg.is_atom):
        return None
    if _substitutable(f, g):
        return Functor(f.result.result, g.slash, g.arg, g.modes), SUB_LEFT_FN
    return None


def _bwd_sub(left, right):                  # <Sx: Y/Z  (X\Y)/Z  ⇒ X/Z
    f, g = right, left
    if not (f.is_functor and g.is_functor):
        return None
    if not (f.slash == "/" and g.slash == "/" and f.result.is_functor
            and f.result.slash == "\\" and f.arg.is_atom and left.can_cross and right.can_cross):
        return None
    if _substitutable(f, g):
        return Functor(f.result.result, g.slash, g.arg, g.modes), SUB_RIGHT_FN
    return None


_RULES = {
    ">": _fwd_app, "<": _bwd_app,
    ">B": lambda a, b: _fwd_comp(a, b, False), ">Bx": lambda a, b: _fwd_comp(a, b, True),
    "<B": lambda a, b: _bwd_comp(a, b, False), "<Bx": lambda a, b: _bwd_comp(a, b, True),
    ">S": _fwd_sub, "<Sx": _bwd_sub,
}


def _substitutable(f: Functor, g: Functor) -> bool:
    return (f.can_compose and g.can_compose and f.result.arg == g.result and f.arg == g.arg)


def raised_against(x: Category, other: Category) -> Category | None:
    """Type raising triggered by a neighbour: the primitive ``x`` raised against ``other``, a
    category of at least two arguments; the raised category targets ``other``'s innermost
    functor ``T|X``: the result is ``T‾|(T|X)`` with the opposite outer slash. It is NLTK's
    (``UndirectedTypeRaise.combine``). Which of the two rules raises decides only which
    neighbour is ``x``: ``>T`` raises the left category against the right one, ``<T`` the right
    against the left (``ForwardT.combine(left, right)``, ``BackwardT.combine(left, right)``);
    the direction constraints NLTK defines for them (``forwardTConstraint``) are not applied
    by its chart (``ForwardTypeRaiseRule.apply`` calls ``combine`` alone), nor here. The chart tries
    the raised category against its neighbour with the other rules and keeps its results in
    ``chart._RAISES``."""
    if not x.is_atom or not (other.is_functor and other.result.is_functor):
        return None
    inner = innermost(other)
    s = unify(x, inner.arg)
    if s is None:
        return None
    t = substitute(inner.result, s)
    outer = "\\" if inner.slash == "/" else "/"
    return intern(Functor(t, outer, Functor(t, inner.slash, x, inner.modes), inner.modes))
