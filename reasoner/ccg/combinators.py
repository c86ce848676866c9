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
def combine(rule: str, left: Category, right: Category) -> tuple[Category, str] | None:
    """The result category of ``rule`` on (left, right) and its semantic operation, or None."""
    res = _combine(rule, left, right)
    return None if res is None else (intern(res[0]), res[1])


@lru_cache(maxsize=200_000)
def combine_all(rules: tuple, left: Category, right: Category) -> tuple:
    """``(rule, result, op)`` for every rule of ``rules`` that combines (left, right)."""
    out = []
    for rule in rules:
        res = combine(rule, left, right)
        if res is not None:
            out.append((rule, res[0], res[1]))
    return tuple(out)


def _combine(rule: str, left: Category, right: Category):
    if rule == ">":
        if left.is_functor and left.slash == "/":
            s = unify(left.arg, right)
            if s is not None:
                return substitute(left.result, s), APP_LEFT_FN
        return None
    if rule == "<":
        if right.is_functor and right.slash == "\\":
            s = unify(right.arg, left)
            if s is not None:
                return substitute(right.result, s), APP_RIGHT_FN
        return None
    if not (left.is_functor and right.is_functor):
        return None
    if rule in (">B", ">Bx"):  # function on the left: X/Y  Y|Z
        if left.slash != "/" or not (left.can_compose and right.can_compose):
            return None
        crossed = right.slash == "\\"
        if crossed != (rule == ">Bx") or (crossed and not (left.can_cross and right.can_cross)):
            return None
        s = unify(left.arg, right.result)
        if s is None:
            return None
        return Functor(substitute(left.result, s), right.slash, substitute(right.arg, s),
                       right.modes), COMP_LEFT_FN
    if rule in ("<B", "<Bx"):  # function on the right: Y|Z  X\Y
        if right.slash != "\\" or not (left.can_compose and right.can_compose):
            return None
        crossed = left.slash == "/"
        if crossed != (rule == "<Bx") or (crossed and not (left.can_cross and right.can_cross)):
            return None
        s = unify(right.arg, left.result)
        if s is None:
            return None
        return Functor(substitute(right.result, s), left.slash, substitute(left.arg, s),
                       left.modes), COMP_RIGHT_FN
    if rule == ">S":  # (X/Y)/Z  Y/Z  ⇒ X/Z
        f, g = left, right
        if not (f.slash == "/" and g.slash == "/" and f.result.is_functor
                and f.result.slash == "/" and f.arg.is_atom):
            return None
        if _substitutable(f, g):
            return Functor(f.result.result, g.slash, g.arg, g.modes), SUB_LEFT_FN
        return None
    if rule == "<Sx":  # Y/Z  (X\Y)/Z  ⇒ X/Z
        f, g = right, left
        if not (f.slash == "/" and g.slash == "/" and f.result.is_functor
                and f.result.slash == "\\" and f.arg.is_atom and left.can_cross and right.can_cross):
            return None
        if _substitutable(f, g):
            return Functor(f.result.result, g.slash, g.arg, g.modes), SUB_RIGHT_FN
        return None
    return None


def _substitutable(f: Functor, g: Functor) -> bool:
    return (f.can_compose and g.can_compose and f.result.arg == g.result and f.arg == g.arg)


@lru_cache(maxsize=200_000)
def raise_against(rule: str, x: Category, other: Category) -> Category | None:
    """Type raising triggered by a neighbour: ``>T`` raises the left ``x`` against the right
    ``other``, ``<T`` the right ``x`` against the left ``other``. ``x`` must be primitive and
    ``other`` take at least two arguments; the raised category targets ``other``'s innermost
    functor ``T|X``: the result is ``T‾|(T|X)`` with the opposite outer slash."""
    if not x.is_atom or not (other.is_functor and other.result.is_functor):
        return None
    inner = innermost(other)
    s = unify(x, inner.arg)
    if s is None:
        return None
    t = substitute(inner.result, s)
    outer = "\\" if inner.slash == "/" else "/"
    return intern(Functor(t, outer, Functor(t, inner.slash, x, inner.modes), inner.modes))
