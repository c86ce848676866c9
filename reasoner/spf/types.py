"""SPF types: the ``geo.types`` hierarchy, type strings, and typed constant names.

A typed SPF constant ``loc:<lo,<lo,t>>`` becomes one project ``Const`` whose name carries its
type (``loc@Llo_Llo_tRR``), so that overloaded names (``population:<lo,i>`` and
``population:<lo,<i,t>>``, ``texas:s`` and ``texas:n``) stay distinct and the type can always be
read back from the term. Characters a project name cannot hold are written ``?xx`` (hex; beyond
U+00FF ``?uxxxxxx``).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from lark import Lark, Transformer, UnexpectedInput

from ..errors import ParseError, lark_expected, lark_found
from ..fileio import read_text
from ..logic import E, T, BasicType, FunctionType, Type

__all__ = ["TypeHierarchy", "parse_spf_type", "spf_type_text", "encode_constant",
           "decode_constant", "constant_type", "STAR"]

_HERE = Path(__file__).parent
STAR = "*"   # marks the variadic argument of and:<t*,t>


@dataclass(frozen=True)
class TypeHierarchy:
    """Basic types with their parents (``s`` under ``lo`` under ``e``); ``e`` and ``t`` are
    always present. ``compatible(a, b)``: one is an ancestor of the other (SPF's check)."""
    parents: tuple[tuple[str, str], ...] = ()

    @property
    def parent(self) -> dict[str, str]:
        return dict(self.parents)

    @property
    def names(self) -> frozenset[str]:
        return frozenset({"e", "t"} | {c for c, _ in self.parents} | {p for _, p in self.parents})

    def ancestors(self, name: str) -> tuple[str, ...]:
        """``name`` and its ancestors, nearest first."""
        up, out = self.parent, [name]
        while out[-1] in up and len(out) <= len(up):
            out.append(up[out[-1]])
        return tuple(out)

    def is_subtype(self, a: str, b: str) -> bool:
        return b in self.ancestors(a)

    def compatible(self, a: str, b: str) -> bool:
        return self.is_subtype(a, b) or self.is_subtype(b, a)

    def as_dict(self) -> dict[str, str]:
        """The ``subtypes`` argument of :func:`reasoner.logic.infer_types`."""
        return self.parent

    @classmethod
    def parse(cls, text: str, source: str = "<text>") -> "TypeHierarchy":
        """Read ``geo.types``: ``(`` lines ``(child parent)`` ``)``, ``//`` comments."""
        pairs: list[tuple[str, str]] = []
        for n, raw in enumerate(text.splitlines(), 1):
            line = raw.split("//", 1)[0].strip()
            if line in ("", "(", ")"):
                continue
            m = re.fullmatch(r"\(\s*([A-Za-z][A-Za-z0-9_]*)\s+([A-Za-z][A-Za-z0-9_]*)\s*\)", line)
            if m is None:
                raise ParseError(f"expected '(child parent)', found {line!r}", source=source,
                                 line=n, column=1, text=raw)
            pairs.append((m.group(1), m.group(2)))
        h = cls(tuple(pairs))
        for child, _ in pairs:
            if len(h.ancestors(child)) > len(pairs) + 1 or h.ancestors(child)[-1] not in ("e", "t"):
                raise ParseError(f"type {child!r} does not reach e or t (cycle or unknown root)",
                                 source=source, line=1)
        return h

    @classmethod
    def load(cls, path) -> "TypeHierarchy":
        return cls.parse(read_text(path), source=str(path))


@lru_cache(maxsize=1)
def _type_parser() -> Lark:
    return Lark((_HERE / "spf_type.lark").read_text(encoding="utf-8"), parser="lalr")


class _Build(Transformer):
    def basic(self, items):
        return BasicType(str(items[0]))

    def star(self, items):
        return BasicType(str(items[0]) + STAR)

    def fn(self, items):
        return FunctionType(items[0], items[1])


@lru_cache(maxsize=4096)
def _parse_type_cached(text: str) -> Type:
    return _Build().transform(_type_parser().parse(text))


def parse_spf_type(text: str, hierarchy: TypeHierarchy | None = None, *, source: str = "<text>",
                   line: int = 1) -> Type:
    """``<lo,<lo,t>>`` → the project's ``Type``; every basic name must be in ``hierarchy``."""
    try:
        ty = _parse_type_cached(text)
    except UnexpectedInput as exc:
        exp = lark_expected(getattr(exc, "expected", None), _type_parser(), {"BASIC": "a type name"})
        raise ParseError(f"malformed type {text!r}: unexpected {lark_found(exc, text)}" + (f"; {exp}" if exp else ""),
                         source=source, line=line, column=getattr(exc, "column", 1), text=text) from None
    if hierarchy is not None:
        known = hierarchy.names
        for name in _basic_names(ty):
            if name.rstrip(STAR) not in known:
                raise ParseError(f"type {name!r} (in {text!r}) is not in the type hierarchy",
                                 source=source, line=line, text=text)
    return ty


def _basic_names(ty: Type):
    stack = [ty]
    while stack:
        t = stack.pop()
        if isinstance(t, FunctionType):
            stack.extend((t.arg, t.res))
        else:
            yield t.name


def spf_type_text(ty: Type) -> str:
    """The SPF spelling of a type (``<lo,<lo,t>>``)."""
    if isinstance(ty, FunctionType):
        return f"<{spf_type_text(ty.arg)},{spf_type_text(ty.res)}>"
    return ty.name


def _code(ty: Type) -> str:
    if isinstance(ty, FunctionType):
        return f"L{_code(ty.arg)}_{_code(ty.res)}R"
    return ty.name.replace(STAR, "S")


def _uncode(text: str, i: int = 0) -> tuple[Type, int]:
    if text[i] == "L":
        a, i = _uncode(text, i + 1)
        b, i = _uncode(text, i + 1)      # skip '_'
        return FunctionType(a, b), i + 1  # skip 'R'
    m = re.compile(r"[a-z][a-z0-9]*S?").match(text, i)
    name = m.group(0)
    return BasicType(name[:-1] + STAR if name.endswith("S") else name), m.end()


_SAFE = re.compile(r"[A-Za-z0-9_]")


def encode_constant(name: str, ty: Type) -> str:
    """``loc`` + ``<lo,<lo,t>>`` → ``loc@Llo_Llo_tRR`` (a valid project constant name)."""
    safe = "".join(ch if _SAFE.match(ch) else f"?{ord(ch):02x}" if ord(ch) < 0x100 else f"?u{ord(ch):06x}"
                   for ch in name)
    return f"{safe}@{_code(ty)}"


@lru_cache(maxsize=100_000)
def decode_constant(const_name: str) -> tuple[str, Type] | None:
    """The SPF name and type of an encoded constant, or None for a plain project name."""
    if "@" not in const_name:
        return None
    safe, code = const_name.rsplit("@", 1)
    name = re.sub(r"\?(u[0-9a-f]{6}|[0-9a-f]{2})", lambda m: chr(int(m.group(1).lstrip("u"), 16)), safe)
    try:
        ty, end = _uncode(code)
    except (AttributeError, IndexError):
        return None
    return (name, ty) if end == len(code) else None


def constant_type(const_name: str) -> Type | None:
    d = decode_constant(const_name)
    return None if d is None else d[1]


assert E.name == "e" and T.name == "t"
