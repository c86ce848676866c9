"""Types of the λ-calculus: ``e`` (entities), ``t`` (truth values), function types ``<σ,τ>``
(also written ``σ -> τ``) and type variables for inference. Values are frozen and hashable;
equality and printing are iterative, so very long function types are fine."""
from __future__ import annotations

import itertools
from functools import lru_cache
from pathlib import Path

from lark import Lark, Transformer, v_args
from lark.exceptions import UnexpectedInput

from ..errors import ParseError, lark_found, lark_terminal_words

__all__ = ["Type", "BasicType", "FunctionType", "TypeVar", "E", "T", "parse_type", "Signature",
           "arity_type", "unify_types", "resolve_type", "find_type", "occurs_in"]

_set = object.__setattr__


class Type:
    """Base class of types."""

    __slots__ = ("_hash",)

    def __setattr__(self, key, value):
        raise AttributeError(f"{type(self).__name__} is immutable")

    def __hash__(self):
        return self._hash

    def __eq__(self, other):
        if self is other:
            return True
        if not isinstance(other, Type):
            return NotImplemented
        if type(self) is not type(other) or self._hash != other._hash:
            return False
        stack = [(self, other)]
        while stack:
            a, b = stack.pop()
            if a is b:
                continue
            if type(a) is not type(b) or a._hash != b._hash:
                return False
            if type(a) is FunctionType:
                stack.append((a.res, b.res))
                stack.append((a.arg, b.arg))
            elif a.name != b.name:
                return False
        return True

    def __ne__(self, other):
        r = self.__eq__(other)
        return r if r is NotImplemented else not r

    def __str__(self):
        out, stack = [], [self]
        while stack:
            item = stack.pop()
            if type(item) is str:
                out.append(item)
            elif type(item) is FunctionType:
                out.append("<")
                stack.extend((">", item.res, ",", item.arg))
            else:
                out.append(item.name)
        return "".join(out)

    def arrow(self) -> str:
        """The arrow notation, ``e -> e -> t``."""
        out, stack = [], [(self, False)]
        while stack:
            item = stack.pop()
            if type(item) is str:
                out.append(item)
                continue
            t, paren = item
            if type(t) is FunctionType:
                if paren:
                    out.append("(")
                    stack.append(")")
                stack.extend(((t.res, False), " -> ", (t.arg, True)))
            else:
                out.append(t.name)
        return "".join(out)

    def __repr__(self):
        return f"parse_type({str(self)!r})"

    def __reduce__(self):
        return (parse_type, (str(self),))

    def variables(self) -> set["TypeVar"]:
        """The type variables occurring in this type."""
        found, stack = set(), [self]
        while stack:
            t = stack.pop()
            if type(t) is FunctionType:
                stack.extend((t.arg, t.res))
            elif type(t) is TypeVar:
                found.add(t)
        return found


class BasicType(Type):
    """A basic type: ``e`` or ``t``."""

    __slots__ = ("name",)

    def __init__(self, name: str):
        _set(self, "name", name)
        _set(self, "_hash", hash(("basic", name)))


class TypeVar(Type):
    """A type variable, printed ``?name``."""

    __slots__ = ("name",)

    def __init__(self, name: str):
        if not name.startswith("?"):
            name = "?" + name
        _set(self, "name", name)
        _set(self, "_hash", hash(("var", name)))


class FunctionType(Type):
    """The type ``<arg,res>`` of functions from ``arg`` to ``res``."""

    __slots__ = ("arg", "res")

    def __init__(self, arg: Type, res: Type):
        if not isinstance(arg, Type) or not isinstance(res, Type):
            raise TypeError("FunctionType needs two Types")
        _set(self, "arg", arg)
        _set(self, "res", res)
        _set(self, "_hash", hash(("fn", arg._hash, res._hash)))


E = BasicType("e")
T = BasicType("t")


# ----------------------------------------------------------------------------- unification
# The one type unifier of the project (type inference, lexicon checking and the CCG chart's
# incremental type checking all use it). A substitution is a dict from a type variable's name
# to a type; every function is iterative.

def find_type(t: Type, bind: dict) -> Type:
    """``t`` with the variable chain at its top followed (path-compressed in ``bind``)."""
    if type(t) is not TypeVar or t.name not in bind:
        return t
    path = []
    while type(t) is TypeVar and t.name in bind:
        path.append(t.name)
        t = bind[t.name]
    for name in path[:-1]:
        bind[name] = t
    return t


def resolve_type(t: Type, bind: dict) -> Type:
    """``t`` with the substitution ``bind`` applied throughout."""
    if not bind:
        return t
    out: list[Type] = []
    stack: list = [t]
    while stack:
        item = stack.pop()
        if item is None:
            res = out.pop()
            arg = out.pop()
            out.append(FunctionType(arg, res))
            continue
        item = find_type(item, bind)
        if type(item) is FunctionType:
            stack.append(None)
            stack.append(item.res)
            stack.append(item.arg)
        else:
            out.append(item)
    return out[0]


def occurs_in(name: str, t: Type, bind: dict) -> bool:
    """Whether the variable ``name`` occurs in ``t`` under ``bind`` (the occurs check)."""
    stack = [t]
    while stack:
        x = find_type(stack.pop(), bind)
        if type(x) is TypeVar:
            if x.name == name:
                return True
        elif type(x) is FunctionType:
            stack.append(x.arg)
            stack.append(x.res)
    return False


def unify_types(a: Type, b: Type, bind: dict, compatible=None) -> bool:
    """Unify ``a`` and ``b``, extending ``bind`` (variable name → type); False on a clash (the
    bindings made before it stay). ``compatible(x, y)``, when given, lets two different basic
    types meet (a subtype hierarchy)."""
    stack = [(a, b)]
    while stack:
        x, y = stack.pop()
        x, y = find_type(x, bind), find_type(y, bind)
        if x is y or x == y:
            continue
        if type(x) is TypeVar:
            if occurs_in(x.name, y, bind):
                return False
            bind[x.name] = y
        elif type(y) is TypeVar:
            if occurs_in(y.name, x, bind):
                return False
            bind[y.name] = x
        elif type(x) is FunctionType and type(y) is FunctionType:
            stack.append((x.res, y.res))
            stack.append((x.arg, y.arg))
        elif compatible is None or not compatible(x, y):
            return False
    return True


def arity_type(n: int, result: Type = T, arg: Type = E) -> Type:
    """``<arg,<arg,…,result>>`` with ``n`` arguments (``arity_type(2)`` is ``<e,<e,t>>``)."""
    ty = result
    for _ in range(n):
        ty = FunctionType(arg, ty)
    return ty


_anon = itertools.count(1)


@v_args(inline=True)
class _BuildType(Transformer):
    def basic(self, tok):
        name = str(tok)
        return E if name == "e" else T if name == "t" else BasicType(name)

    def typevar(self, tok):
        name = str(tok)
        return TypeVar(f"?_{next(_anon)}" if name == "?" else name)

    def fn(self, a, b):
        return FunctionType(a, b)


@lru_cache(maxsize=1)
def _type_parser() -> Lark:
    grammar = Path(__file__).with_name("types.lark").read_text(encoding="utf-8")
    return Lark(grammar, parser="lalr", transformer=_BuildType())


def parse_type(text: str | Type, source: str | None = None) -> Type:
    """Parse ``<e,<e,t>>``, ``e -> e -> t``, ``(e -> t) -> t``, ``?a``; errors are ``ParseError``."""
    if isinstance(text, Type):
        return text
    try:
        return _type_parser().parse(text)
    except UnexpectedInput as exc:
        tok = getattr(exc, "token", None)
        shown = sorted(getattr(exc, "expected", None) or getattr(exc, "allowed", None) or ())
        what = f"unexpected {str(tok)!r}" if tok is not None and tok.type != "$END" else \
            ("unexpected end of type" if tok is not None else f"unexpected {lark_found(exc, text)}")
        names = {"_ARROW": "'->'", "BASIC": "a basic type (e, t, ...)", "TYPEVAR": "a type variable",
                 "$END": "end of type"}
        exp = ", ".join(sorted({lark_terminal_words(s, _type_parser(), names) for s in shown}))
        line = getattr(exc, "line", 1)
        col = getattr(exc, "column", 1)
        if tok is not None and tok.type == "$END":
            line, col = 1, len(text) + 1
        raise ParseError(f"bad type: {what}" + (f"; expected {exp}" if exp else ""), source=source,
                         line=line if line and line > 0 else 1, column=col if col and col > 0 else 1,
                         text=text) from None


def _split_top(text: str) -> list[str]:
    parts, depth, cur = [], 0, []
    for ch in text:
        if ch in "<(":
            depth += 1
        elif ch in ">)":
            depth -= 1
        if ch == "," and depth == 0:
            parts.append("".join(cur))
            cur = []
        else:
            cur.append(ch)
    parts.append("".join(cur))
    return [p for p in (s.strip() for s in parts) if p]


class Signature:
    """An immutable map from constant (or free variable) names to types."""

    __slots__ = ("_items", "_hash")

    def __init__(self, entries=None, **kw):
        items: dict[str, Type] = {}
        src = dict(entries or {})
        src.update(kw)
        for name, ty in src.items():
            items[str(name)] = parse_type(ty)
        object.__setattr__(self, "_items", dict(sorted(items.items())))
        object.__setattr__(self, "_hash", hash(tuple(self._items.items())))

    def __setattr__(self, k, v):
        raise AttributeError("Signature is immutable")

    @classmethod
    def parse(cls, text: str, source: str | None = None) -> "Signature":
        """``"cut:<e,<e,t>>, divided:e -> t"`` (entries separated by commas or newlines); a name
        given twice is a ``ParseError``."""
        entries = {}
        for line_no, line in enumerate(text.splitlines() or [""], 1):
            pos = 0
            for part in _split_top(line):
                pos = max(0, line.find(part, pos))
                column = pos + 1
                pos += len(part)
                name, sep, ty = part.partition(":")
                if not sep or not name.strip():
                    raise ParseError(f"bad signature entry {part!r}: expected name:type",
                                     source=source, line=line_no, column=column, text=text)
                name = name.strip()
                if name in entries:
                    raise ParseError(f"{name!r} is given a type twice in the signature",
                                     source=source, line=line_no, column=column, text=text)
                entries[name] = parse_type(ty.strip(), source)
        return cls(entries)

    def __getitem__(self, name):
        return self._items[name]

    def get(self, name, default=None):
        return self._items.get(name, default)

    def __contains__(self, name):
        return name in self._items

    def __iter__(self):
        return iter(self._items)

    def __len__(self):
        return len(self._items)

    def items(self):
        return self._items.items()

    def __eq__(self, other):
        return isinstance(other, Signature) and self._items == other._items

    def __hash__(self):
        return self._hash

    def __str__(self):
        return ", ".join(f"{k}:{v}" for k, v in self._items.items())

    def __repr__(self):
        return f"Signature.parse({str(self)!r})"

    def extend(self, entries) -> "Signature":
        """A new signature with ``entries`` added (overriding)."""
        merged = dict(self._items)
        merged.update({k: parse_type(v) for k, v in dict(entries).items()})
        return Signature(merged)
