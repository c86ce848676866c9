"""The bridge to sympy's boolean logic: the propositional skeleton of a formula.

Maximal non-connective subformulas (predications, equalities, quantified formulas) become
sympy symbols, one per α-equivalence class. ``equivalent`` is therefore sound for logical
equivalence and complete for the propositional part (it does not reason inside quantifiers).
"""
from __future__ import annotations

import sympy
from sympy.logic import boolalg
from sympy.logic.inference import satisfiable

from ..errors import MirrorError
from .normal import normalize
from .ops import alpha_equivalent, alpha_key, conj, disj, fresh_name, names, substitute_many
from .terms import And, Iff, Imp, Lam, Not, Or, Term, Var
from .walk import conjuncts, disjuncts

__all__ = ["to_sympy", "from_sympy", "equivalent", "simplify"]

_CONNECTIVES = (Not, And, Or, Imp, Iff)


def to_sympy(term: Term, atoms: dict | None = None):
    """``(expr, atoms)``: the sympy boolean expression of ``term``'s propositional skeleton and the
    map from symbol to the atom it stands for (pass ``atoms`` to share symbols between terms)."""
    atoms = {} if atoms is None else atoms
    by_key = {alpha_key(t): s for s, t in atoms.items()}
    out: list = []
    stack: list = [term]
    while stack:
        item = stack.pop()
        if type(item) is tuple:
            cls, n = item
            args = out[-n:]
            del out[-n:]
            if cls is Not:
                out.append(sympy.Not(args[0]))
            elif cls is And:
                out.append(sympy.And(*args))
            elif cls is Or:
                out.append(sympy.Or(*args))
            elif cls is Imp:
                out.append(sympy.Implies(args[0], args[1]))
            else:
                out.append(sympy.Equivalent(args[0], args[1]))
            continue
        t = item
        tt = type(t)
        if tt is Not:
            stack.append((Not, 1))
            stack.append(t.body)
        elif tt is And or tt is Or:
            parts = conjuncts(t) if tt is And else disjuncts(t)
            stack.append((tt, len(parts)))
            stack.extend(reversed(parts))
        elif tt is Imp or tt is Iff:
            stack.append((tt, 2))
            stack.append(t.right)
            stack.append(t.left)
        else:
            key = alpha_key(t)
            sym = by_key.get(key)
            if sym is None:
                sym = sympy.Symbol(f"atom{len(atoms)}")
                atoms[sym] = t
                by_key[key] = sym
            out.append(sym)
    return out[0], atoms


def from_sympy(expr, atoms: dict) -> Term:
    """The term for a sympy boolean expression over ``atoms`` (as returned by ``to_sympy``)."""
    out: list[Term] = []
    stack: list = [expr]
    while stack:
        item = stack.pop()
        if type(item) is tuple:
            kind, n = item
            args = out[-n:]
            del out[-n:]
            if kind == "not":
                out.append(Not(args[0]))
            elif kind == "and":
                out.append(conj(*args))
            elif kind == "or":
                out.append(disj(*args))
            elif kind == "imp":
                out.append(Imp(args[0], args[1]))
            else:
                r = args[-1]
                for a in reversed(args[:-1]):
                    r = Iff(a, r)
                out.append(r)
            continue
        e = item
        if e is sympy.true or e is sympy.false:
            raise MirrorError(f"the formula simplifies to {'true' if e is sympy.true else 'false'}, "
                              f"which the λ-calculus has no constant for")
        if isinstance(e, sympy.Symbol):
            out.append(atoms[e])
            continue
        if isinstance(e, boolalg.Not):
            kind = "not"
        elif isinstance(e, boolalg.And):
            kind = "and"
        elif isinstance(e, boolalg.Or):
            kind = "or"
        elif isinstance(e, boolalg.Implies):
            kind = "imp"
        elif isinstance(e, boolalg.Equivalent):
            kind = "iff"
        else:
            raise MirrorError(f"cannot turn sympy {type(e).__name__} into a λ-term")
        args = list(e.args)
        if kind in ("and", "or"):
            args.sort(key=lambda a: str(from_sympy(a, atoms)) if not isinstance(a, sympy.Symbol)
                      else str(atoms[a]))
        stack.append((kind, len(args)))
        stack.extend(reversed(args))
    return out[0]


def _align_lambdas(a: Term, b: Term) -> tuple[Term, Term, list[Var]]:
    vs: list[Var] = []
    avoid = names(a) | names(b)
    while type(a) is Lam and type(b) is Lam:
        v = Var(fresh_name(a.var.name, avoid))
        avoid.add(v.name)
        a = substitute_many(a.body, {a.var: v})
        b = substitute_many(b.body, {b.var: v})
        vs.append(v)
    return a, b, vs


def equivalent(a: Term, b: Term) -> bool:
    """Logical equivalence of two formulas (after β-normalisation; a common λ-prefix is aligned),
    decided on their propositional skeleton with sympy; non-formulas compare by α-equivalence."""
    a, b = normalize(a), normalize(b)
    if alpha_equivalent(a, b):
        return True
    a, b, _ = _align_lambdas(a, b)
    if not (isinstance(a, _CONNECTIVES) or isinstance(b, _CONNECTIVES)):
        return alpha_equivalent(a, b)
    ea, atoms = to_sympy(a)
    eb, atoms = to_sympy(b, atoms)
    return satisfiable(sympy.Not(sympy.Equivalent(ea, eb))) is False


def simplify(term: Term, *, form: str | None = None) -> Term:
    """A simplified, equivalent formula (sympy ``simplify_logic`` on the propositional skeleton,
    under any λ-prefix). ``form`` may be ``"cnf"`` or ``"dnf"``. A tautology or contradiction
    raises ``MirrorError`` (there is no true/false constant)."""
    t = normalize(term)
    vs = []
    while type(t) is Lam:
        vs.append(t.var)
        t = t.body
    if isinstance(t, _CONNECTIVES):
        expr, atoms = to_sympy(t)
        simple = boolalg.simplify_logic(expr, form=form, force=len(atoms) <= 12)
        t = from_sympy(simple, atoms)
    for v in reversed(vs):
        t = Lam(v, t)
    return t
