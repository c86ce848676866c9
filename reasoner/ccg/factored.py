"""A factored lexicon (after Kwiatkowski et al. 2011): an entry is a *lexeme* — words and the
domain constants they name — paired with a *template* — a category and a meaning with typed
slots for those constants.

``state :- N : state:<s,t>`` factors into the lexeme (state, [state:<s,t>]) and the template
``N : slot0`` with one slot of shape ``<e,t>``. Every lexeme pairs with every template whose
slot shapes match its constants' (a shape is a type with each basic subtype of ``e`` written
``e``; the full subtype check happens on the finished parse), so a word learnt in one
construction is available in all the others the lexicon knows: learning ``border`` as a verb
also gives it the templates of ``neighboring`` and ``next to``.

What is a slot: every first-order typed constant (entities, predicates, functions, relations)
except the logical vocabulary in :data:`FIXED` (argmax, count, exists, equals, …), which stays
part of the template. Entries with no slots (function words: ``the :- N/N : λf.f``) are kept
as they are, paired only with their own template, so that a function word does not acquire
every slot-free construction.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import permutations

from ..logic import Const, Term, constant_names, rename_constants
from ..logic.types import BasicType, FunctionType
from ..spf.logical_form import rename_bound
from ..spf.types import constant_type, decode_constant
from .category import Category
from .lexicon import LexicalEntry

__all__ = ["FIXED", "Lexeme", "Template", "FactoredLexicon", "factor", "instantiate",
           "slot_constants", "shape"]

FIXED = frozenset({"argmax", "argmin", "count", "exists", "sum", "the", "forall", "equals",
                   "true", ">", "<", "=", "a", "not", "and", "or"})
_SLOT = "slot"


@dataclass(frozen=True)
class Lexeme:
    """Words and the domain constants they name, in slot order."""
    words: tuple[str, ...]
    constants: tuple[str, ...]

    def __str__(self):
        return f"{' '.join(self.words)} [{', '.join(self.constants)}]"


@dataclass(frozen=True)
class Template:
    """A category and a meaning whose slot constants ``slot0``, ``slot1`` … take a lexeme's
    constants; ``shapes`` are the slots' type shapes."""
    category: Category
    meaning: Term
    shapes: tuple[str, ...]

    def __str__(self):
        return f"{self.category} : {self.meaning}  {list(self.shapes)}"


def shape(ty) -> str:
    """A type with every basic type other than ``t`` written ``e``: ``<lo,<lo,t>>`` →
    ``<e,<e,t>>``."""
    if isinstance(ty, FunctionType):
        return f"<{shape(ty.arg)},{shape(ty.res)}>"
    if isinstance(ty, BasicType) and ty.name == "t":
        return "t"
    return "e"


def _first_order(ty) -> bool:
    while isinstance(ty, FunctionType):
        if isinstance(ty.arg, FunctionType):
            return False
        ty = ty.res
    return not isinstance(ty, FunctionType)


def is_slot_constant(name: str) -> bool:
    d = decode_constant(name)
    return (d is not None and d[0] not in FIXED and "*" not in str(d[1])
            and _first_order(d[1]))


def slot_constants(term: Term) -> list[str]:
    """The slot constants of ``term``, distinct, in pre-order (left to right)."""
    return list(dict.fromkeys(c for c in constant_names(term) if is_slot_constant(c)))


def factor(entry: LexicalEntry) -> tuple[Lexeme, Template]:
    """The lexeme and template of an entry (bound variables renamed canonically)."""
    consts = slot_constants(entry.semantics)
    meaning = rename_constants(rename_bound(entry.semantics),
                       {c: Const(f"{_SLOT}{i}") for i, c in enumerate(consts)})
    shapes = tuple(shape(constant_type(c)) for c in consts)
    return Lexeme(entry.words, tuple(consts)), Template(entry.category, meaning, shapes)


def lexeme_shapes(lexeme: Lexeme) -> tuple[str, ...]:
    return tuple(shape(constant_type(c)) for c in lexeme.constants)


def instantiate(lexeme: Lexeme, template: Template, origin: str | None = None) -> LexicalEntry | None:
    """The entry ``lexeme`` × ``template`` (None when the slot shapes differ); its features
    are the entry itself, the lexeme and the template."""
    if lexeme_shapes(lexeme) != template.shapes:
        return None
    meaning = rename_constants(template.meaning,
                       {f"{_SLOT}{i}": Const(c) for i, c in enumerate(lexeme.constants)})
    return LexicalEntry(" ".join(lexeme.words), template.category, meaning, provenance=origin,
                        parts=(lexeme, template))


class FactoredLexicon:
    """Lexemes × templates, plus slot-free entries kept whole. Immutable: ``with_*`` copy.
    ``phrase(words)`` and ``longest`` are the :class:`~reasoner.ccg.lexicon.Lexicon` interface
    a beam chart reads (each word tuple's entries are built once and cached)."""

    def __init__(self, lexemes=(), templates=(), fixed=()):
        self.lexemes: dict[tuple, dict[Lexeme, None]] = {}
        for lx in lexemes:
            self.lexemes.setdefault(lx.words, {})[lx] = None
        self.templates: dict[tuple, dict[Template, None]] = {}
        for t in templates:
            if t.shapes:
                self.templates.setdefault(t.shapes, {})[t] = None
        self.fixed: dict[tuple, dict[LexicalEntry, None]] = {}
        for e in fixed:
            self.fixed.setdefault(e.words, {})[e] = None
        self.longest = max([len(k) for k in self.lexemes] + [len(k) for k in self.fixed] + [1])
        self._cache: dict[tuple, tuple[LexicalEntry, ...]] = {}

    @classmethod
    def from_entries(cls, entries) -> "FactoredLexicon":
        return cls().with_entries(*entries)

    def lexeme_set(self):
        return {lx for d in self.lexemes.values() for lx in d}

    def template_set(self):
        return {t for d in self.templates.values() for t in d}

    def fixed_set(self):
        return {e for d in self.fixed.values() for e in d}

    def with_entries(self, *entries: LexicalEntry, origin: str | None = None) -> "FactoredLexicon":
        """A copy that also holds ``entries`` (factored; slot-free ones kept whole)."""
        lexemes, templates, fixed = self.lexeme_set(), self.template_set(), self.fixed_set()
        new_l, new_t, new_f = [], [], []
        for e in entries:
            lx, t = factor(e)
            if not t.shapes:
                whole = LexicalEntry(e.word, e.category, t.meaning, provenance=e.provenance or origin,
                                     parts=(t,))
                if whole not in fixed:
                    fixed.add(whole)
                    new_f.append(whole)
                continue
            if lx not in lexemes:
                lexemes.add(lx)
                new_l.append(lx)
            if t not in templates:
                templates.add(t)
                new_t.append(t)
        if not (new_l or new_t or new_f):
            return self
        out = FactoredLexicon()
        out.lexemes = {k: dict(v) for k, v in self.lexemes.items()}
        for lx in new_l:
            out.lexemes.setdefault(lx.words, {})[lx] = None
        out.templates = {k: dict(v) for k, v in self.templates.items()}
        for t in new_t:
            out.templates.setdefault(t.shapes, {})[t] = None
        out.fixed = {k: dict(v) for k, v in self.fixed.items()}
        for e in new_f:
            out.fixed.setdefault(e.words, {})[e] = None
        out.longest = max([len(k) for k in out.lexemes] + [len(k) for k in out.fixed] + [1])
        if not new_t:   # only new word tuples change: keep the other cached lookups
            changed = {lx.words for lx in new_l} | {e.words for e in new_f}
            out._cache = {k: v for k, v in self._cache.items() if k not in changed}
        return out

    def phrase(self, words: tuple[str, ...]) -> tuple[LexicalEntry, ...]:
        hit = self._cache.get(words)
        if hit is None:
            out: dict[LexicalEntry, None] = dict.fromkeys(self.fixed.get(words, ()))
            for lx in self.lexemes.get(words, ()):
                for t in self.templates.get(lexeme_shapes(lx), ()):
                    e = instantiate(lx, t)
                    if e is not None:
                        out.setdefault(e, None)
            hit = self._cache[words] = tuple(out)
        return hit

    @property
    def entries(self) -> tuple[LexicalEntry, ...]:
        """Every entry (each word tuple's lexemes × templates, and the slot-free entries)."""
        return tuple(e for k in sorted(set(self.lexemes) | set(self.fixed)) for e in self.phrase(k))

    def __contains__(self, e: LexicalEntry) -> bool:
        return e in self.phrase(e.words)

    def knows(self, lexeme: Lexeme) -> bool:
        return lexeme in self.lexemes.get(lexeme.words, ())

    def candidate_lexemes(self, tokens, target: Term, max_words: int = 3,
                          max_constants: int = 2) -> list[Lexeme]:
        """GENLEX lexemes: every span of ≤ ``max_words`` tokens with every sequence of up to
        ``max_constants`` distinct slot constants of ``target``, not yet known."""
        tokens = tuple(tokens)
        consts = sorted(slot_constants(target))
        seqs = [p for k in range(1, max_constants + 1) for p in permutations(consts, k)]
        have = set(self.templates)
        out = []
        for i in range(len(tokens)):
            for j in range(i + 1, min(len(tokens), i + max_words) + 1):
                for seq in seqs:
                    lx = Lexeme(tokens[i:j], seq)
                    if lexeme_shapes(lx) in have and not self.knows(lx):
                        out.append(lx)
        return out

    def entries_for(self, lexemes, origin: str = "factored") -> list[LexicalEntry]:
        """Every entry the given lexemes make with the known templates."""
        out = []
        for lx in lexemes:
            for t in self.templates.get(lexeme_shapes(lx), ()):
                e = instantiate(lx, t, origin)
                if e is not None:
                    out.append(e)
        return out
