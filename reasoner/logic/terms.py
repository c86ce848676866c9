"""λ-terms: immutable, hashable values with iterative (recursion-free) equality.

Application is curried: ``cut(knife,cucumber)`` is ``App(App(Const('cut'), Const('knife')),
Const('cucumber'))``. Every node caches its hash and its size at construction (O(1) from its
children's), so hashing a 10,000-deep term never recurses; ``==`` is structural and walks an
explicit stack.

Terms may share subterms (a normal form made by :func:`~reasoner.logic.normalize` reuses one
argument's normal form wherever the argument occurs), so a term of ``n`` distinct nodes can
stand for a tree of ``2**n`` nodes. The cached size is the *tree* size (every occurrence of a
shared subterm counted), so bounds on printing and normalisation see the real size in O(1);
``==`` compares each pair of large shared subterms once (by identity), so its cost is bounded
by the pairs of distinct nodes, not by the tree size.
"""
from __future__ import annotations

import re

__all__ = [
    "Term", "Var", "Const", "App", "Lam", "Not", "And", "Or", "Imp", "Iff", "All", "Exists", "Eq",
    "Binary", "Binder", "Quantifier", "VARIABLE_NAME", "is_variable_name", "make_name",
    "SHARED_MIN_SIZE",
]

# A free name is a variable when it looks like one (NLTK's convention: one letter, then digits);
# any name bound by λ or a quantifier is a variable inside its scope.
VARIABLE_NAME = re.compile(r"[A-Za-z][0-9]*\Z")
NAME = re.compile(r"[A-Za-z0-9_?@][A-Za-z0-9_?@']*\Z")
RESERVED = frozenset({"all", "forall", "exists", "exist", "some"})


def is_variable_name(name: str) -> bool:
    """True for names that denote a variable when free (``x``, ``y2``, ``P``)."""
    return VARIABLE_NAME.match(name) is not None


def make_name(name: str) -> "Var | Const":
    """``Var`` for variable-like names, ``Const`` otherwise."""
    return Var(name) if VARIABLE_NAME.match(name) else Const(name)


_set = object.__setattr__


class Term:
    """Base class of all λ-terms. Subclasses are frozen; ``str()`` is canonical ASCII."""

    __slots__ = ("_hash", "_size")

    def __setattr__(self, key, value):
        raise AttributeError(f"{type(self).__name__} is immutable")

    def __delattr__(self, key):
        raise AttributeError(f"{type(self).__name__} is immutable")

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other):
        if self is other:
            return True
        if not isinstance(other, Term):
            return NotImplemented
        if (type(other) is not type(self) or other._hash != self._hash
                or other._size != self._size):
            return False
        return _struct_eq(self, other)

    def __ne__(self, other):
        result = self.__eq__(other)
        return result if result is NotImplemented else not result

    def __str__(self) -> str:
        from .printer import to_ascii
        return to_ascii(self)

    def unicode(self) -> str:
        """The Unicode rendering (``λx.``, ``∧``, ``¬``, ``∀x.``)."""
        from .printer import to_unicode
        return to_unicode(self)

    def __repr__(self) -> str:
        from .printer import MAX_PRINT_SIZE
        if self._size > MAX_PRINT_SIZE:
            return f"<{type(self).__name__} of {self._size} nodes, too large to print>"
        return f"parse({str(self)!r})"

    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        return self

    def children(self) -> tuple["Term", ...]:
        """Immediate subterms (a binder's variable is not a child)."""
        return ()

    # convenience: f(a, b) builds curried applications, a & b conjunctions, etc.
    def __call__(self, *args: "Term") -> "Term":
        term = self
        for arg in args:
            term = App(term, arg)
        return term

    def __and__(self, other: "Term") -> "Term":
        return And(self, other)

    def __or__(self, other: "Term") -> "Term":
        return Or(self, other)

    def __invert__(self) -> "Term":
        return Not(self)


def _check_name(name, cls):
    if not isinstance(name, str) or not NAME.match(name):
        raise TypeError(f"{cls}: invalid name {name!r} (letters, digits, _ ? @ ')")
    if name in RESERVED:
        raise TypeError(f"{cls}: {name!r} is a reserved word")


class Var(Term):
    """A variable (bound by λ/∀/∃, or free)."""

    __slots__ = ("name",)

    def __init__(self, name: str):
        _check_name(name, "Var")
        _set(self, "name", name)
        _set(self, "_hash", hash(("Var", name)))
        _set(self, "_size", 1)

    def __repr__(self):
        return f"Var({self.name!r})"

    def __reduce__(self):
        return (Var, (self.name,))


class Const(Term):
    """A constant: an entity (``knife``), an action or status function (``cut``, ``divided``)."""

    __slots__ = ("name",)

    def __init__(self, name: str):
        _check_name(name, "Const")
        _set(self, "name", name)
        _set(self, "_hash", hash(("Const", name)))
        _set(self, "_size", 1)

    def __repr__(self):
        return f"Const({self.name!r})"

    def __reduce__(self):
        return (Const, (self.name,))


def _need_term(value, what):
    if not isinstance(value, Term):
        raise TypeError(f"{what} must be a Term, got {type(value).__name__}")


class App(Term):
    """Application of ``fn`` to one ``arg`` (curried)."""

    __slots__ = ("fn", "arg")

    def __init__(self, fn: Term, arg: Term):
        _need_term(fn, "App.fn")
        _need_term(arg, "App.arg")
        _set(self, "fn", fn)
        _set(self, "arg", arg)
        _set(self, "_hash", hash((3, fn._hash, arg._hash)))
        _set(self, "_size", 1 + fn._size + arg._size)

    def children(self):
        return (self.fn, self.arg)

    def __reduce__(self):
        return (App, (self.fn, self.arg))


class Binder(Term):
    """A term binding ``var`` in ``body``: λ, ∀ and ∃."""

    __slots__ = ("var", "body")
    _tag = 0

    def __init__(self, var: Var, body: Term):
        if not isinstance(var, Var):
            raise TypeError(f"{type(self).__name__}.var must be a Var, got {type(var).__name__}")
        _need_term(body, f"{type(self).__name__}.body")
        _set(self, "var", var)
        _set(self, "body", body)
        _set(self, "_hash", hash((self._tag, var._hash, body._hash)))
        _set(self, "_size", 1 + body._size)

    def children(self):
        return (self.body,)

    def __reduce__(self):
        return (type(self), (self.var, self.body))


class Lam(Binder):
    """λ-abstraction ``\\var.body``."""

    __slots__ = ()
    _tag = 4


class Quantifier(Binder):
    """∀ or ∃."""

    __slots__ = ()


class All(Quantifier):
    """Universal quantification ``all var.body``."""

    __slots__ = ()
    _tag = 5


class Exists(Quantifier):
    """Existential quantification ``exists var.body``."""

    __slots__ = ()
    _tag = 6


class Not(Term):
    """Negation ``-body``."""

    __slots__ = ("body",)

    def __init__(self, body: Term):
        _need_term(body, "Not.body")
        _set(self, "body", body)
        _set(self, "_hash", hash((7, body._hash)))
        _set(self, "_size", 1 + body._size)

    def children(self):
        return (self.body,)

    def __reduce__(self):
        return (Not, (self.body,))


class Binary(Term):
    """A two-place connective (and equality)."""

    __slots__ = ("left", "right")
    _tag = 0

    def __init__(self, left: Term, right: Term):
        _need_term(left, f"{type(self).__name__}.left")
        _need_term(right, f"{type(self).__name__}.right")
        _set(self, "left", left)
        _set(self, "right", right)
        _set(self, "_hash", hash((self._tag, left._hash, right._hash)))
        _set(self, "_size", 1 + left._size + right._size)

    def children(self):
        return (self.left, self.right)

    def __reduce__(self):
        return (type(self), (self.left, self.right))


class And(Binary):
    """Conjunction ``left & right``."""

    __slots__ = ()
    _tag = 8


class Or(Binary):
    """Disjunction ``left | right``."""

    __slots__ = ()
    _tag = 9


class Imp(Binary):
    """Implication ``left -> right``."""

    __slots__ = ()
    _tag = 10


class Iff(Binary):
    """Biconditional ``left <-> right``."""

    __slots__ = ()
    _tag = 11


class Eq(Binary):
    """Equality ``left = right`` (``a != b`` is ``Not(Eq(a, b))``)."""

    __slots__ = ()
    _tag = 12


#: Pairs of subterms at least this large are compared once per ``==`` (remembered by identity);
#: smaller pairs are compared again where they recur, which costs at most this many steps each.
SHARED_MIN_SIZE = 32


def _struct_eq(a: Term, b: Term) -> bool:
    """Structural equality, iterative. A pair of subterms of ``SHARED_MIN_SIZE`` nodes or more is
    compared at most once (shared subterms recur without cost), so the work is
    O(p · SHARED_MIN_SIZE) for ``p`` distinct pairs of nodes met — linear in the distinct nodes for
    two terms of the same shape — never the tree size of a term with shared subterms. Both terms
    stay alive meanwhile, so the ids remembered stay theirs."""
    stack = [(a, b)]
    pop, push = stack.pop, stack.append
    done: set = set()   # pairs of large subterms met, as one int: id(x) << 64 | id(y)
    while stack:
        x, y = pop()
        if x is y:
            continue
        tx = type(x)
        if tx is not type(y) or x._hash != y._hash or x._size != y._size:
            return False
        if x._size >= SHARED_MIN_SIZE:
            pair = id(x) << 64 | id(y)
            if pair in done:
                continue
            done.add(pair)
        if tx is App:
            push((x.arg, y.arg))
            push((x.fn, y.fn))
        elif tx is Var or tx is Const:
            if x.name != y.name:
                return False
        elif issubclass(tx, Binder):
            if x.var.name != y.var.name:
                return False
            push((x.body, y.body))
        elif tx is Not:
            push((x.body, y.body))
        else:
            push((x.right, y.right))
            push((x.left, y.left))
    return True


# Unchecked constructors for the library's own hot loops (arguments are known to be Terms).
# A node is made as an instance of a mutable twin of its class (the same slots, the generic
# ``__setattr__``: each field a plain slot store) and then given its class (``__class__``
# assignment, allowed between classes of the same layout): about half the cost of setting the
# fields of an immutable instance through the slots' descriptors (5k instructions a node then,
# 2.6k now), the same values. Only these constructors (and their inlined copies in reader.py and
# normal.py) ever hold a twin, and only until its class is set.
class _LeafM(Term):
    __slots__ = ("name",)
    __setattr__, __delattr__ = object.__setattr__, object.__delattr__


class _AppM(Term):
    __slots__ = ("fn", "arg")  # noqa: RUF023 (the order of App's: the same layout)
    __setattr__, __delattr__ = object.__setattr__, object.__delattr__


class _BinderM(Term):
    __slots__ = ("var", "body")  # noqa: RUF023 (the order of Binder's: the same layout)
    __setattr__, __delattr__ = object.__setattr__, object.__delattr__


class _NotM(Term):
    __slots__ = ("body",)
    __setattr__, __delattr__ = object.__setattr__, object.__delattr__


class _BinaryM(Term):
    __slots__ = ("left", "right")
    __setattr__, __delattr__ = object.__setattr__, object.__delattr__


def mk_app(fn: Term, arg: Term) -> App:
    t = _AppM()
    t.fn = fn
    t.arg = arg
    t._hash = hash((3, fn._hash, arg._hash))
    t._size = 1 + fn._size + arg._size
    t.__class__ = App
    return t


def mk_binary(cls, left: Term, right: Term) -> Binary:
    t = _BinaryM()
    t.left = left
    t.right = right
    t._hash = hash((cls._tag, left._hash, right._hash))
    t._size = 1 + left._size + right._size
    t.__class__ = cls
    return t


def mk_binder(cls, var: Var, body: Term) -> Binder:
    t = _BinderM()
    t.var = var
    t.body = body
    t._hash = hash((cls._tag, var._hash, body._hash))
    t._size = 1 + body._size
    t.__class__ = cls
    return t


def mk_leaf(cls, name: str) -> Term:
    t = _LeafM()
    t.name = name
    t._hash = hash((cls.__name__, name))
    t._size = 1
    t.__class__ = cls
    return t


def mk_not(body: Term) -> Not:
    t = _NotM()
    t.body = body
    t._hash = hash((7, body._hash))
    t._size = 1 + body._size
    t.__class__ = Not
    return t
