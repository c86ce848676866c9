r"""The typed λ-calculus at the centre of mirror: terms, syntax, β/η/α, types, unification and
bridges to sympy and the ASP compiler. Imports nothing of the project but ``reasoner.errors``.

Stable API: ``parse``, ``normalize``, ``alpha_equivalent``, ``equivalent``.

Notation (NLTK's, with Unicode twins): ``\x.`` ``λx.``, ``-`` ``¬``, ``&`` ``∧``, ``|`` ``∨``,
``->`` ``→``, ``<->`` ``↔``, ``all x.`` ``∀x.``, ``exists x.`` ``∃x.``, ``=``, ``!=`` ``≠``;
``\x y.`` abbreviates ``\x.\y.``; ``f(a,b)`` is ``f(a)(b)``. Precedence is NLTK's: a λ or ``-``
takes only the next primary as its body and a quantifier an equality-level body, so
``\x.P(x) & Q(x)`` is ``(\x.P(x)) & Q(x)``: write ``\x.(P(x) & Q(x))``. All binary connectives
are left-associative (``P -> Q -> R`` is ``(P -> Q) -> R``). A free name is a variable when it is
one letter plus digits (``x``, ``P``, ``e2``), otherwise a constant (``knife``, ``take_down``);
any name bound by a binder is a variable in its scope.
"""
from __future__ import annotations

from .terms import (All, And, App, Binary, Binder, Const, Eq, Exists, Iff, Imp, Lam, Not, Or,
                    Quantifier, Term, Var, is_variable_name, make_name)
from .parser import parse
from .printer import to_ascii, to_unicode
from .ops import (alpha_equivalent, alpha_key, app, conj, constant_counts, constant_names,
                  constants, disj, eta_reduce, free_names, free_variables, fresh_name, lam,
                  names, rename_constants, size, substitute, substitute_many, subterms, uncurry)
from .normal import is_normal, normalize
from .walk import (conjuncts, disjuncts, is_atom, literals, split_implication, strip_lambdas,
                   strip_quantifiers)
from .types import (E, T, BasicType, FunctionType, Signature, Type, TypeVar, arity_type,
                    parse_type)
from .infer import TypeResult, infer_types, well_typed
from .unify import (abstract_occurrences, instantiate, match, solve_argument, solve_function,
                    unify_pattern)
_BRIDGE = ("equivalent", "from_sympy", "simplify", "to_sympy")


def __getattr__(name):  # the sympy bridge loads on first use (sympy takes ~0.4 s to import)
    if name in _BRIDGE:
        from . import bridge
        return getattr(bridge, name)
    raise AttributeError(f"module 'reasoner.logic' has no attribute {name!r}")

__all__ = [
    "Term", "Var", "Const", "App", "Lam", "Not", "And", "Or", "Imp", "Iff", "All", "Exists", "Eq",
    "Binary", "Binder", "Quantifier", "is_variable_name", "make_name",
    "parse", "to_ascii", "to_unicode",
    "alpha_equivalent", "alpha_key", "app", "conj", "disj", "constants", "constant_counts",
    "constant_names", "rename_constants", "eta_reduce",
    "free_names", "free_variables", "fresh_name", "lam", "names", "size", "substitute",
    "substitute_many", "subterms", "uncurry", "is_normal", "normalize",
    "conjuncts", "disjuncts", "is_atom", "literals", "split_implication", "strip_lambdas",
    "strip_quantifiers",
    "E", "T", "BasicType", "FunctionType", "Signature", "Type", "TypeVar", "arity_type",
    "parse_type", "TypeResult", "infer_types", "well_typed",
    "abstract_occurrences", "instantiate", "match", "solve_argument", "solve_function",
    "unify_pattern", "equivalent", "from_sympy", "simplify", "to_sympy",
]
