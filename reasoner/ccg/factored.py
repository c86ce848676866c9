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

from dataclasses import dataclass, replace
from itertools import permutations

from ..logic import Const, Term, constant_names, rename_constants
from ..logic.types import BasicType, FunctionType
from ..spf.logical_form import rename_bound
from ..spf.types import constant_type, decode_constant
from .category import Category
from .lexicon import LexicalEntry, Lexicon, check_pickle_version, pickle_version

__all__ = ["FIXED", "Lexeme", "Template", "FactoredLexicon", "factor", "instantiate",
           "as_factored", "slot_constants", "shape"]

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


def _whole(e: LexicalEntry, template: Template, origin: str | None) -> LexicalEntry:
    """A slot-free entry kept whole: its template's meaning, the template as its factor."""
    return LexicalEntry(e.word, e.category, template.meaning, provenance=origin, parts=(template,))


def as_factored(entries, origin: str) -> list[LexicalEntry]:
    """``entries`` in factored form, each marked ``origin``: an entry with slots as its
    lexeme × template (features: entry, lexeme, template), a slot-free one whole (features:
    entry, template)."""
    out = []
    for e in entries:
        lx, t = factor(e)
        f = instantiate(lx, t, origin) if t.shapes else _whole(e, t, origin)
        if f is not None:
            out.append(f)
    return out


#: What a factored lexicon reads from its base :class:`~reasoner.ccg.lexicon.Lexicon`.
_SETTINGS = frozenset({"rules", "starts", "atom_types", "unary", "rule_weights", "rule_weight",
                       "generators", "generated", "kinds", "generalize", "types", "source"})


class FactoredLexicon:
    """A view of a :class:`~reasoner.ccg.lexicon.Lexicon` that adds lexemes × templates.

    ``base`` is an ordinary lexicon: its settings (combinators, unary rules, start categories,
    atom types, generators, ``generalize``) are this lexicon's, and its entries are the
    slot-free ones kept whole; every lexeme pairs with every template of its shape. It reads as
    a lexicon does — ``phrase(words)`` and ``longest`` (what a chart reads), ``entries``,
    ``entries_for(word)``, ``lookup``, ``in``, the settings, ``to_text``/``save`` (of
    :meth:`as_lexicon`, every entry written out), pickling with the version stamp — and is
    immutable: ``with_entries`` copies. Each word tuple's entries are built once and cached."""

    def __init__(self, lexemes=(), templates=(), fixed=(), *, base: Lexicon | None = None):
        base = Lexicon() if base is None else base
        self.lexemes: dict[tuple, dict[Lexeme, None]] = {}
        for lx in lexemes:
            self.lexemes.setdefault(lx.words, {})[lx] = None
        self.templates: dict[tuple, dict[Template, None]] = {}
        for t in templates:
            if t.shapes:
                self.templates.setdefault(t.shapes, {})[t] = None
        fixed = tuple(e for e in dict.fromkeys(fixed) if e not in base)
        self.base = replace(base, entries=base.entries + fixed) if fixed else base
        self.longest = self._longest()
        self._cache: dict[tuple, tuple[LexicalEntry, ...]] = {}

    def _longest(self) -> int:
        return max([len(k) for k in self.lexemes] + [self.base.longest, 1])

    def __getattr__(self, name):
        if name in _SETTINGS:
            return getattr(self.base, name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    @classmethod
    def from_entries(cls, entries, base: Lexicon | None = None) -> "FactoredLexicon":
        """The factored lexicon of ``entries`` (and of ``base``'s entries), with ``base``'s
        settings (default: an empty ``Lexicon()``'s)."""
        base = Lexicon() if base is None else base
        return cls(base=replace(base, entries=())).with_entries(*base.entries, *entries)

    def lexeme_set(self):
        return {lx for d in self.lexemes.values() for lx in d}

    def template_set(self):
        return {t for d in self.templates.values() for t in d}

    def fixed_set(self):
        return set(self.base.entries)

    def with_entries(self, *entries: LexicalEntry, origin: str | None = None) -> "FactoredLexicon":
        """A copy that also holds ``entries`` (factored; slot-free ones kept whole)."""
        lexemes, templates, fixed = self.lexeme_set(), self.template_set(), self.fixed_set()
        new_l, new_t, new_f = [], [], []
        for e in entries:
            lx, t = factor(e)
            if not t.shapes:
                whole = _whole(e, t, e.provenance or origin)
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
        out = FactoredLexicon(base=replace(self.base, entries=self.base.entries + tuple(new_f))
                              if new_f else self.base)
        out.lexemes = {k: dict(v) for k, v in self.lexemes.items()}
        for lx in new_l:
            out.lexemes.setdefault(lx.words, {})[lx] = None
        out.templates = {k: dict(v) for k, v in self.templates.items()}
        for t in new_t:
            out.templates.setdefault(t.shapes, {})[t] = None
        out.longest = out._longest()
        if not new_t:   # only new word tuples change: keep the other cached lookups
            changed = {lx.words for lx in new_l} | {e.words for e in new_f}
            out._cache = {k: v for k, v in self._cache.items() if k not in changed}
        return out

    def phrase(self, words: tuple[str, ...]) -> tuple[LexicalEntry, ...]:
        """The entries spanning exactly the tokens ``words``: the base's (slot-free) ones,
        then each lexeme of ``words`` with each template of its shape."""
        hit = self._cache.get(words)
        if hit is None:
            out: dict[LexicalEntry, None] = dict.fromkeys(self.base.phrase(words))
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
        keys = set(self.lexemes) | {e.words for e in self.base.entries}
        return tuple(e for k in sorted(keys) for e in self.phrase(k))

    @property
    def words(self) -> list[str]:
        return sorted({" ".join(k) for k in self.lexemes} | set(self.base.words))

    def __contains__(self, e) -> bool:
        words = getattr(e, "words", None)
        return words is not None and e in self.phrase(words)

    def entries_for(self, word_or_lexemes, origin: str = "factored"):
        """For a word (a str): its entries, as :meth:`Lexicon.entries_for` gives them (exact
        spelling first, else the base's case-insensitive match). For lexemes: every entry they
        make with the known templates (GENLEX's candidates), marked ``origin``."""
        if isinstance(word_or_lexemes, str):
            return self.phrase(tuple(word_or_lexemes.split(" "))) or \
                self.base.entries_for(word_or_lexemes)
        out = []
        for lx in word_or_lexemes:
            for t in self.templates.get(lexeme_shapes(lx), ()):
                e = instantiate(lx, t, origin)
                if e is not None:
                    out.append(e)
        return out

    def lookup(self, token: str) -> tuple[LexicalEntry, ...]:
        """Entries for a token as :meth:`Lexicon.lookup` finds them: its factored and slot-free
        entries, else the base's generators or ``generalize`` directive, else
        ``CCGParseError``."""
        return self.phrase((token,)) or self.base.lookup(token)

    def as_lexicon(self) -> Lexicon:
        """The ordinary lexicon of every entry, with the base's settings."""
        return replace(self.base, entries=self.entries)

    def to_text(self) -> str:
        return self.as_lexicon().to_text()

    def save(self, path):
        return self.as_lexicon().save(path)

    def __reduce__(self):
        """Pickles with the version that wrote it; one of another version is a clear error."""
        return (_unpickle_factored, (pickle_version(), self.base,
                                     tuple(lx for d in self.lexemes.values() for lx in d),
                                     tuple(t for d in self.templates.values() for t in d)))

    def __eq__(self, other):
        return isinstance(other, FactoredLexicon) and self.base == other.base and \
            self.lexeme_set() == other.lexeme_set() and self.template_set() == other.template_set()

    def __hash__(self):
        return hash((self.base, frozenset(self.lexeme_set()), frozenset(self.template_set())))

    def __repr__(self):
        return (f"FactoredLexicon({len(self.lexeme_set())} lexemes, {len(self.template_set())} "
                f"templates, {len(self.base.entries)} slot-free entries)")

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


def _unpickle_factored(version: str, base: Lexicon, lexemes, templates) -> FactoredLexicon:
    check_pickle_version(version, "factored lexicon", "re-learn it")
    return FactoredLexicon(lexemes, templates, base=base)
