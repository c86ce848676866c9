"""Weighted CCG lexicons: entries, unary rules, generators; the ``.ccg`` and NLTK notations.

A :class:`Lexicon` is an immutable value. ``Lexicon.load(path)`` / ``Lexicon.from_text(text)``
read either notation (``lexicon.lark`` for ``.ccg``, ``nltk_lexicon.lark`` for NLTK's);
``to_text()`` writes the ``.ccg`` notation back so that ``from_text(lex.to_text()) == lex``.
Changes return new lexicons (``with_entries``, ``with_weights``, ``without_entries``).
"""
from __future__ import annotations

import difflib
import math
import re
import warnings
from dataclasses import dataclass, field, fields, replace
from functools import cached_property, lru_cache
from pathlib import Path

from lark import Lark, Token, Transformer, UnexpectedInput
from lark.exceptions import UnexpectedCharacters, UnexpectedToken

from .. import logic
from ..errors import CCGParseError, LexiconError, MirrorError, ParseError, lark_expected, lark_found
from ..fileio import atomic_write, read_text
from . import semantics as sem
from .category import Atom, CatVar, Category, Functor, rename_vars, semantic_type
from .combinators import DEFAULT_RULES, NLTK_RULES, expand_rules, intern

__all__ = ["LexicalEntry", "UnaryRule", "Generator", "Lexicon", "KEYWORDS", "GENERALIZERS",
           "PICKLE_FORMAT", "pickle_version", "check_pickle_version", "LexiconWarning", "entry_warnings"]

KEYWORDS = frozenset({"include", "combinators", "type", "start", "unary", "rule", "generator",
                      "kind", "argkinds", "generalize"})
#: What a ``generalize NAME`` statement may name (see :mod:`.generalize`).
GENERALIZERS = ("wordnet",)
_HERE = Path(__file__).parent


class LexiconWarning(UserWarning):
    """An entry that loads but that a typo probably made (see :func:`entry_warnings`)."""


@dataclass(frozen=True)
class Location:
    """Where a statement was read: file (or ``<text>``), 1-based line."""
    source: str
    line: int

    def __str__(self):
        return f"{self.source}:{self.line}"


@dataclass(frozen=True)
class LexicalEntry:
    """``word := category : semantics @ weight``. ``generator`` names the regex that made an
    entry for an unknown token (``None`` for written entries). ``semantic_type`` is the type
    of the semantics as checked against the category. ``provenance`` says where an entry
    nobody wrote comes from (``generalised from cutting via WordNet (hyponym, 0.90)``, or
    ``template`` for one GENLEX proposed). ``parts``: the entry's factors in a factored lexicon
    (:mod:`.factored`), which its occurrences count as features too; not part of its identity."""
    word: str
    category: Category
    semantics: logic.Term | None = None
    weight: float = 0.0
    generator: str | None = None
    semantic_type: object = field(default=None, compare=False, repr=False)
    location: Location | None = field(default=None, compare=False, repr=False)
    type_info: object = field(default=None, compare=False, repr=False)
    provenance: str | None = field(default=None, compare=False)
    parts: tuple = field(default=(), compare=False, repr=False)

    @property
    def words(self) -> tuple[str, ...]:
        """The tokens the entry spans (a multi-word entry's ``word`` is the phrase, its
        tokens joined by single spaces)."""
        return tuple(self.word.split(" "))

    @property
    def feats(self) -> tuple:
        """The features an occurrence of this entry counts: the entry itself and its
        factors (``parts``: a factored lexicon's lexeme and template)."""
        return (self,) + self.parts

    def __str__(self):
        return _entry_line(self)


@dataclass(frozen=True)
class UnaryRule:
    """A type-changing rule ``source => target`` with optional semantics (applied to the
    source's meaning; identity when absent) and a weight."""
    source: Category
    target: Category
    semantics: logic.Term | None = None
    weight: float = 0.0
    type_info: object = field(default=None, compare=False, repr=False)

    @property
    def name(self) -> str:
        return f"{self.source}=>{self.target}"

    def __str__(self):
        out = f"unary {self.source} => {self.target}"
        if self.semantics is not None:
            out += f" : {self.semantics}"
        return out + _weight_text(self.weight)


@dataclass(frozen=True)
class Generator:
    """Makes an entry for a token with no written entry: when ``pattern`` matches the whole
    token, ``template`` (λ-term text where ``<token>`` and ``<lower>`` stand for the token as
    written and lower-cased) gives its semantics."""
    pattern: str
    category: Category
    template: str | None = None
    weight: float = 0.0

    @cached_property
    def regex(self) -> re.Pattern:
        return re.compile(self.pattern)

    def generate(self, token: str, atom_types: dict) -> LexicalEntry | None:
        """The entry for ``token``, or None when the pattern does not match or the token
        cannot be a λ-calculus name."""
        if not self.regex.fullmatch(token):
            return None
        term = None
        if self.template is not None:
            text = self.template.replace("<token>", token).replace("<lower>", token.lower())
            try:
                term = logic.parse(text, scope="wide")
            except ParseError:
                return None
            term = sem.normalize(term)
            try:
                stype, info = _check_entry_type(term, self.category, atom_types,
                                                f"generated entry {token!r}")
            except LexiconError:
                return None
        else:
            stype = info = None
        return LexicalEntry(token, self.category, term, self.weight, generator=self.pattern,
                            semantic_type=stype, type_info=info)

    def __str__(self):
        out = f"generator /{self.pattern}/ := {self.category}"
        if self.template is not None:
            out += f" : {self.template}"
        return out + _weight_text(self.weight)


def _weight_text(w: float) -> str:
    return "" if w == 0.0 else f" @ {w!r}"


def _word_text(word: str) -> str:
    if word in KEYWORDS or not re.fullmatch(r"[^\s:#@\"]+", word):
        return '"' + word.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return word


def _entry_line(e: LexicalEntry) -> str:
    out = f"{_word_text(e.word)} := {e.category}"
    if e.semantics is not None:
        out += f" : {e.semantics}"
    return out + _weight_text(e.weight)


def _check_entry_type(term, category, atom_types, where, **loc):
    cache: dict = {}

    def fresh(k):
        if k is None:
            return sem.fresh_type()
        if k not in cache:
            cache[k] = sem.fresh_type()
        return cache[k]

    return sem.check_type(term, semantic_type(category, atom_types, fresh), where, **loc)


# ============================================================================ the lexicon

@dataclass(frozen=True)
class Lexicon:
    """A weighted CCG lexicon with its grammar settings.

    ``rules``: the active combinators; ``starts``: categories a complete parse may have
    (empty: any); ``atom_types``: semantic types of atomic categories (undeclared atoms are
    unconstrained); ``unary``: type-changing rules; ``rule_weights``: weights of rule features;
    ``generators``: entries for unknown tokens; ``generalize``: how a token with neither an
    entry nor a generator is treated (``"wordnet"``: :mod:`.generalize`; None: an error)."""
    entries: tuple[LexicalEntry, ...] = ()
    rules: tuple[str, ...] = DEFAULT_RULES
    starts: tuple[Category, ...] = ()
    atom_types: tuple[tuple[str, object], ...] = ()
    unary: tuple[UnaryRule, ...] = ()
    rule_weights: tuple[tuple[str, float], ...] = ()
    generators: tuple[Generator, ...] = ()
    kinds: tuple = ()   # KindStatement values: kind/argkinds statements (reasoner/kinds.py)
    generalize: str | None = None
    source: str | None = field(default=None, compare=False)

    # ------------------------------------------------------------------ pickling
    def __reduce__(self):
        """Pickles with the version that wrote it (``pickle_version()``); memos are left out."""
        state = {f.name: getattr(self, f.name) for f in fields(self)}
        return (_unpickle_lexicon, (pickle_version(), state))

    # ------------------------------------------------------------------ construction
    @classmethod
    def load(cls, path, notation: str | None = None) -> "Lexicon":
        """Read a lexicon file (``.ccg``, or NLTK notation: detected, or ``notation='nltk'``)."""
        path = Path(path)
        text = read_text(path)
        lexicon = cls.from_text(text, source=str(path), notation=notation, base=path.parent)
        for message in entry_warnings(lexicon, text=text, source=str(path)):
            warnings.warn(message, LexiconWarning, stacklevel=2)
        return lexicon

    @classmethod
    def from_text(cls, text: str, *, source: str = "<text>", notation: str | None = None,
                  base=None) -> "Lexicon":
        """Parse lexicon text in either notation (``notation``: ``'ccg'``, ``'nltk'`` or None to
        detect). Includes are resolved relative to ``base`` (default: the current folder)."""
        text = text.removeprefix("\ufeff")   # a byte-order mark (read_text drops it too)
        notation = notation or detect_notation(text)
        if notation == "nltk":
            return _read_nltk(text, source)
        if notation != "ccg":
            raise LexiconError(f"unknown lexicon notation {notation!r} (ccg or nltk)")
        return _read_ccg(text, source, Path(base) if base is not None else Path.cwd())

    # ------------------------------------------------------------------ output
    def to_text(self) -> str:
        """The lexicon in ``.ccg`` notation (written back losslessly)."""
        lines = [f"# CCG lexicon ({len(self.entries)} entries)", "combinators " + " ".join(self.rules)]
        for name, t in self.atom_types:
            lines.append(f"type {name} : {sem.type_str(t)}")
        if self.starts:
            lines.append("start " + " ".join(str(c) for c in self.starts))
        if self.generalize:
            lines.append(f"generalize {self.generalize}")
        lines += [str(u) for u in self.unary]
        lines += [f"rule {name}{_weight_text(w) or ' @ 0.0'}" for name, w in self.rule_weights]
        lines += [_entry_line(e) for e in self.entries]
        lines += [str(g) for g in self.generators]
        lines += [str(k) for k in self.kinds]
        return "\n".join(lines) + "\n"

    def save(self, path) -> Path:
        """Write ``to_text()`` atomically."""
        return atomic_write(path, self.to_text())

    def __str__(self):
        return self.to_text()

    # ------------------------------------------------------------------ queries
    @cached_property
    def _by_word(self) -> dict[str, tuple[LexicalEntry, ...]]:
        out: dict[str, list] = {}
        for e in self.entries:
            out.setdefault(e.word, []).append(e)
        return {w: tuple(v) for w, v in out.items()}

    @cached_property
    def _by_folded(self) -> dict[str, tuple[LexicalEntry, ...]]:
        out: dict[str, list] = {}
        for e in self.entries:
            out.setdefault(e.word.casefold(), []).append(e)
        return {w: tuple(v) for w, v in out.items()}

    @cached_property
    def types(self) -> dict:
        """Atom name → semantic type."""
        return dict(self.atom_types)

    @cached_property
    def rule_weight(self) -> dict[str, float]:
        return dict(self.rule_weights)

    @property
    def words(self) -> list[str]:
        return sorted(self._by_word)

    @cached_property
    def longest(self) -> int:
        """The most tokens an entry spans (1 without multi-word entries)."""
        return max((len(e.words) for e in self.entries), default=1)

    def phrase(self, words: tuple[str, ...]) -> tuple[LexicalEntry, ...]:
        """The written entries spanning exactly the tokens ``words`` (exact spelling; empty
        when none): the lookup of a chart over multi-word entries."""
        return self._by_word.get(" ".join(words), ())

    def __contains__(self, entry) -> bool:
        """Is ``entry`` (word, category, semantics, weight) one of the written entries?"""
        return entry in self._by_word.get(getattr(entry, "word", None), ())

    def entries_for(self, word: str) -> tuple[LexicalEntry, ...]:
        """Written entries for ``word`` (exact spelling first, else case-insensitive)."""
        found = self._by_word.get(word)
        if found is None:
            found = self._by_folded.get(word.casefold(), ())
        return found

    @cached_property
    def generalisation_cache(self) -> dict:
        """Per-lexicon memo of :mod:`.generalize` (templates, entries made per token)."""
        return {}

    def generated(self, token: str) -> tuple[LexicalEntry, ...]:
        """The entries the generators make for ``token`` (empty when none matches)."""
        return tuple(e for g in self.generators if (e := g.generate(token, self.types)) is not None)

    def lookup(self, token: str) -> tuple[LexicalEntry, ...]:
        """Entries for a token: written ones, else those the generators make, else (with a
        ``generalize`` directive) those generalisation makes. No entry at all raises
        ``CCGParseError`` listing near matches."""
        found = self.entries_for(token)
        if found:
            return found
        generated = self.generated(token)
        if generated:
            return generated
        if self.generalize:
            from .generalize import generalised_entries   # late: generalize reads this module
            made = generalised_entries(self, token)
            if made:
                return made
        near = difflib.get_close_matches(token, self.words, n=5, cutoff=0.6)
        hint = f"; near matches: {', '.join(near)}" if near else ""
        gens = " and no generator matches it" if self.generators else " (the lexicon has no generators)"
        raise CCGParseError(f"no lexical entry for {token!r}{gens}{hint}")

    # ------------------------------------------------------------------ changes
    def with_entries(self, *entries: LexicalEntry) -> "Lexicon":
        """A new lexicon with ``entries`` added (each checked against its category's type);
        an entry equal to an existing one (word, category, semantics) replaces its weight."""
        current = list(self.entries)
        index = {(e.word, e.category, e.semantics): i for i, e in enumerate(current)}
        for e in entries:
            e = self.typed(e)
            k = (e.word, e.category, e.semantics)
            if k in index:
                current[index[k]] = replace(current[index[k]], weight=e.weight)
            else:
                index[k] = len(current)
                current.append(e)
        return replace(self, entries=tuple(current))

    def typed(self, entry: LexicalEntry) -> LexicalEntry:
        """``entry`` with its semantic type checked against this lexicon's atom types
        (``LexiconError`` when it does not fit its category)."""
        if not isinstance(entry, LexicalEntry):
            raise TypeError(f"with_entries takes LexicalEntry values, not {type(entry).__name__}")
        if entry.semantics is not None and (entry.type_info is None or entry.semantic_type is None):
            stype, info = _check_entry_type(entry.semantics, entry.category, self.types,
                                            f"entry {entry.word!r}")
            entry = replace(entry, semantic_type=stype, type_info=info)
        return entry

    def add(self, word: str, category: str | Category, semantics: str | logic.Term | None = None,
            weight: float = 0.0) -> "Lexicon":
        """A new lexicon with one more entry, given as text or values."""
        from .category import parse_category
        cat = parse_category(category) if isinstance(category, str) else category
        term = logic.parse(semantics, scope="wide") if isinstance(semantics, str) else semantics
        if term is not None:
            term = sem.normalize(term)
        weight = float(weight)
        if not math.isfinite(weight):
            raise LexiconError(f"entry {word!r}: weight {weight!r} is not a finite number")
        return self.with_entries(LexicalEntry(word, cat, term, weight))

    def without_entries(self, predicate) -> "Lexicon":
        """A new lexicon without the entries for which ``predicate(entry)`` is true."""
        return replace(self, entries=tuple(e for e in self.entries if not predicate(e)))

    def with_weights(self, weights: dict) -> "Lexicon":
        """A new lexicon whose entry weights are taken from ``weights`` (entry → weight;
        entries not in it keep theirs). Keys may also be ``('rule', name)``."""
        entries = tuple(replace(e, weight=float(weights[e])) if e in weights else e
                        for e in self.entries)
        rw = dict(self.rule_weights)
        for k, w in weights.items():
            if isinstance(k, tuple) and len(k) == 2 and k[0] == "rule":
                rw[k[1]] = float(w)
        return replace(self, entries=entries, rule_weights=tuple(sorted(rw.items())))

    def with_rules(self, rules) -> "Lexicon":
        """A new lexicon with another combinator set (names or set names such as ``nltk``)."""
        return replace(self, rules=expand_rules(rules))

    def with_generalize(self, name: str | None) -> "Lexicon":
        """A new lexicon treating unknown words by ``name`` (one of ``GENERALIZERS``), or as
        errors (None)."""
        if name is not None:
            _check_generalizer(name)
        return self if name == self.generalize else replace(self, generalize=name)


def _check_generalizer(name: str, **where) -> str:
    """``name`` when it is one of ``GENERALIZERS``, else a ``LexiconError`` (at ``where``)."""
    if name not in GENERALIZERS:
        raise LexiconError(f"unknown generalisation {name!r} (known: {', '.join(GENERALIZERS)})", **where)
    return name


# ============================================================================ pickling

#: Bumped when the pickled layout of lexicons, entries or type infos changes.
PICKLE_FORMAT = 2


def pickle_version() -> str:
    """The version stamp a pickled lexicon carries: the package version and the pickle format."""
    from .. import __version__
    return f"mirror {__version__}, lexicon pickle format {PICKLE_FORMAT}"


def check_pickle_version(version: str, what: str, advice: str, error=LexiconError) -> None:
    """Raise ``error`` naming both versions when a pickled ``what`` carries another stamp."""
    here = pickle_version()
    if version != here:
        raise error(f"this {what} was pickled by {version}, which this program ({here}) cannot "
                    f"read: {advice}")


def _unpickle_lexicon(version: str, state: dict) -> "Lexicon":
    check_pickle_version(version, "lexicon", "re-learn it, or load its .ccg text (Lexicon.save writes it)")
    return Lexicon(**state)


# ============================================================================ notation detection

def detect_notation(text: str) -> str:
    """``'nltk'`` or ``'ccg'`` from the first statement of the text."""
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        if line.startswith(":-"):
            return "nltk"
        first = line.split(None, 1)[0]
        if first in KEYWORDS or ":=" in line:
            return "ccg"
        if re.search(r"\s*(::|[-=]+>)\s*", line):
            return "nltk"
        return "ccg"
    return "ccg"


# ============================================================================ .ccg reader

@lru_cache(maxsize=1)
def _ccg_parser() -> Lark:
    return Lark.open(str(_HERE / "lexicon.lark"), parser="lalr", maybe_placeholders=False,
                     propagate_positions=True)


@lru_cache(maxsize=1)
def _nltk_parser() -> Lark:
    return Lark.open(str(_HERE / "nltk_lexicon.lark"), parser="lalr", maybe_placeholders=False,
                     propagate_positions=True)


def _syntax_error(exc: UnexpectedInput, text: str, source: str, what: str,
                  included_from: str | None = None) -> ParseError:
    """The error for text that does not parse; for an included file, only where (its text is
    not echoed: ``include "/etc/passwd"`` must not print the file's first line)."""
    line = exc.line if getattr(exc, "line", -1) and exc.line > 0 else text.count("\n") + 1
    column = exc.column if getattr(exc, "column", -1) and exc.column > 0 else 1
    if included_from is not None:
        return ParseError(f"not a .ccg lexicon (syntax error; included from {included_from})",
                          source=source, line=line, column=column)
    if isinstance(exc, UnexpectedCharacters):
        ch = text[exc.pos_in_stream] if exc.pos_in_stream < len(text) else ""
        msg = f"unexpected character {ch!r} in {what}"
    elif isinstance(exc, UnexpectedToken):
        parser = _nltk_parser() if what.startswith("NLTK") else _ccg_parser()
        exp = lark_expected(exc.expected, parser, _TERMINAL_WORDS)
        msg = f"unexpected {lark_found(exc, text)} in {what}" + (f"; {exp}" if exp else "")
    else:
        msg = f"unexpected end of input in {what}"
    return ParseError(msg, source=source, line=line, column=column, text=text)


# lexicon.lark's and nltk_lexicon.lark's regex terminals in the notation's words (error messages)
_TERMINAL_WORDS = {
    "ATOM": "a category name", "NAME": "a category name", "SLASH": "a slash ('/' or '\\')",
    "FEATURES": "features in [...]", "RULE": "a combinator (> < >B <B >T ... or a set name)",
    "WORD": "a word", "STRING": "a quoted string", "REGEX": "a /regex/",
    "TEXT": "a type or semantics", "NUMBER": "a number", "ARROW": "'=>'", "SEM": "semantics in {...}",
}


class _Cat(Transformer):
    """Category subtrees → Category values."""

    def atom(self, items):
        name = str(items[0])
        if len(items) > 1:
            feats = tuple(f.strip() for f in str(items[1])[1:-1].split(",") if f.strip())
            return Atom(name, feats)
        return CatVar(0) if name == "var" else Atom(name)

    def functor(self, items):
        res, slash, arg = items
        s = str(slash)
        return Functor(res, s[0], arg, s[1:])


def _read_ccg(text: str, source: str, base: Path, _stack: tuple = (),
              _included_from: str | None = None) -> Lexicon:
    if not text.endswith("\n"):
        text += "\n"
    try:
        tree = _ccg_parser().parse(text)
    except UnexpectedInput as exc:
        raise _syntax_error(exc, text, source, "lexicon", _included_from) from None
    cats = _Cat()
    state = _State(source=source, text=text)
    type_lines: dict[str, int] = {}   # atom -> the line of its `type` statement in this file
    for st in tree.children:
        kind = st.data
        line = st.meta.line if not st.meta.empty else 0
        loc = dict(source=source, line=line, text=text)
        if kind == "include":
            rel = _unquote(str(st.children[0]))
            path = (base / rel).resolve()
            if str(path) in _stack or str(path) == str(Path(source).resolve()):
                raise LexiconError(f"include cycle through {rel}", **loc, column=1)
            sub_text = read_text(path)
            sub = _read_ccg(sub_text, str(path), path.parent, _stack + (str(Path(source).resolve()),),
                            f"{source}:{line}")
            state.merge(sub, loc)
        elif kind == "combinators":
            try:
                state.rules = expand_rules([str(t) for t in st.children])
            except ValueError as exc:
                tok = next((t for t in st.children if str(t) in str(exc)), st.children[0])
                raise LexiconError(str(exc), source=source, line=tok.line, column=tok.column, text=text) from None
        elif kind == "type_decl":
            name, ttext = str(st.children[0]), st.children[1]
            try:
                t = sem.parse_type(str(ttext).strip())
            except MirrorError as exc:
                raise LexiconError(f"malformed type {str(ttext).strip()!r}: {exc.message}",
                                   source=source, line=ttext.line, column=ttext.column, text=text) from None
            if name in type_lines or (name in state.atom_types and state.atom_types[name] != t):
                first = (f"at line {type_lines[name]}" if name in type_lines
                         else f"in an included file, as {sem.type_str(state.atom_types[name])}")
                raise LexiconError(f"type of {name} declared again (first {first})",
                                   source=source, line=line, column=st.children[0].column,
                                   text=text)
            type_lines[name] = line
            state.atom_types[name] = t
        elif kind == "start_decl":
            state.starts.extend(cats.transform(c) if not isinstance(c, Token) else cats.atom([c]) for c in st.children)
        elif kind == "unary":
            parts = list(st.children)
            src = _as_cat(cats, parts[0])
            dst = _as_cat(cats, parts[1])
            term, weight = None, 0.0
            for p in parts[2:]:
                if isinstance(p, Token) and p.type == "TEXT":
                    term = _term(p, text, source)
                elif getattr(p, "data", None) == "weight":
                    weight = _weight(p.children[0], source, text)
            state.unary.append(UnaryRule(src, dst, term, weight))
        elif kind == "rule_weight":
            name = str(st.children[0])
            try:
                expand_rules([name])
            except ValueError as exc:
                raise LexiconError(str(exc), **loc, column=st.children[0].column) from None
            state.rule_weights[name] = _weight(st.children[1].children[0], source, text)
        elif kind == "generalize_decl":
            tok = st.children[0]
            state.generalize = _check_generalizer(str(tok), source=source, line=tok.line,
                                                  column=tok.column, text=text)
        elif kind in ("kind_root", "kind_sub", "kind_of", "argkinds_decl"):
            # late: reasoner.kinds reads WordNet and spf's types
            from ..kinds import KindStatement

            groups = [tuple(str(t) for t in g.children) for g in st.children]
            relation = {"kind_root": "", "kind_sub": "<"}.get(kind, ":")
            state.kinds.append(KindStatement("argkinds" if kind == "argkinds_decl" else "kind", groups[0],
                                             relation, groups[1] if len(groups) > 1 else (), source, line))
        elif kind in ("entry", "generator"):
            parts = list(st.children)
            head = parts[0]
            if kind == "entry":
                wtok = head.children[0]
                word = _unquote(str(wtok)) if wtok.type == "STRING" else str(wtok)
                if not word or word != " ".join(word.split()) or "\u00a0" in word:
                    raise LexiconError(
                        f"word {word!r} can never be a token: " + (
                            "it is empty" if not word else "tokens are split at white space "
                            "(a multi-word entry's tokens are separated by single spaces)"),
                        source=source, line=wtok.line, column=wtok.column, text=text)
            else:
                word = str(head)[1:-1]
                try:
                    re.compile(word)
                except re.error as exc:
                    raise LexiconError(f"bad generator regex /{word}/: {exc}", **loc,
                                       column=head.column) from None
            cat = _as_cat(cats, parts[1])
            ttok, weight = None, 0.0
            for p in parts[2:]:
                if isinstance(p, Token) and p.type == "TEXT":
                    ttok = p
                elif getattr(p, "data", None) == "weight":
                    weight = _weight(p.children[0], source, text)
            if kind == "generator":
                template = str(ttok).strip() if ttok is not None else None
                if template is not None:
                    probe = template.replace("<token>", "probe").replace("<lower>", "probe")
                    _term(ttok, text, source, probe)
                state.generators.append(Generator(word, rename_vars(cat, ("gen", len(state.generators))),
                                                  template, weight))
                continue
            term = _term(ttok, text, source) if ttok is not None else None
            state.add_entry(word, cat, term, weight, Location(source, line),
                            column=(ttok.column if ttok is not None else 1))
    return state.build()


def entry_warnings(lexicon: Lexicon, entries=None, *, text: str | None = None,
                   source: str | None = None) -> list[str]:
    """Warnings for written entries that load but that a typo probably made; one home for the
    file loader (``Lexicon.load`` warns each, ``LexiconWarning``) and the REPL (the entries
    it adds). ``entries``: those to check (default every written entry of ``lexicon``, which
    holds them). Each is ``SOURCE:LINE:COLUMN: message`` where the entry's location is known
    (the column from ``text``, the text of the file ``source``; entries an included file
    gives are named by their file and line):

    * an atomic category that no other entry and no ``type``, ``start``, ``unary`` or
      ``generator`` line uses, nor the planner's (AP, NP, N) (``Np`` for ``NP``: the entry
      then never combines);
    * a free variable in the meaning (``\\y.\\x.slice(x,z)``: ``z`` is bound by no λ);
    * an action's meaning (``\\y.\\x.slice(x,y) -> divided(y)``) under a category that is no
      action category (``(S\\NP)/NP``): the planner takes only ``AP`` after NP arguments."""
    from .category import ACTION_ARGUMENTS, ACTION_RESULT, atoms, is_action_category
    checked = list(lexicon.entries if entries is None else entries)
    declared = set(dict(lexicon.atom_types)) | {ACTION_RESULT, *ACTION_ARGUMENTS}   # the planner's
    for c in lexicon.starts:
        declared |= atoms(c)
    for rule in (*lexicon.unary, *lexicon.generators):
        declared |= atoms(rule.category) if hasattr(rule, "category") else atoms(rule.source) | atoms(rule.target)
    uses: dict[str, int] = {}
    for e in lexicon.entries:
        for a in atoms(e.category):
            uses[a] = uses.get(a, 0) + 1
    lines = text.splitlines() if text is not None else []
    out = []
    for e in checked:
        own = atoms(e.category)
        known = declared | {a for a, n in uses.items() if n > (a in own)}
        where = _entry_place(e, lines if e.location is not None and e.location.source == source else [])
        for name in sorted(own - known):
            near = [k for k in sorted(known) if k.casefold() == name.casefold()] or \
                difflib.get_close_matches(name, sorted(known), n=1)
            hint = f" (did you mean {near[0]}?)" if near else ""
            out.append(where(name, "category") + f"the atomic category {name!r} in {e.word}'s entry is new: "
                       f"no other entry or 'type' line of the lexicon uses it{hint}")
        if e.semantics is None:
            continue
        free = sorted(v.name for v in logic.free_variables(e.semantics))
        if free:
            bound = _lambda_names(e.semantics)
            hint = f"; bound: {', '.join(bound)}" if bound else ""
            names = ", ".join(free[:5]) + (f" and {len(free) - 5} more" if len(free) > 5 else "")
            out.append(where(free[0], "semantics") + f"{e.word}'s meaning {_short(e.semantics)} has the free "
                       f"variable{'s' if len(free) > 1 else ''} {names}: no λ binds "
                       f"{'them' if len(free) > 1 else 'it'}{hint} (a typo? a one-letter name is a variable)")
        if _means_action(e.semantics) and not is_action_category(e.category):
            out.append(where(None, "category") + f"{e.word}'s meaning {_short(e.semantics)} is an action's, but its "
                       f"category {e.category} is no action category, so the planner will not use it: an "
                       f"action's category is AP after its NP arguments, e.g. (AP\\NP)/NP")
    return out


def _short(term, limit: int = 80) -> str:
    text = str(term)
    return text if len(text) <= limit else text[:limit - 1] + "…"


def _lambda_names(term) -> list[str]:
    names = []
    while isinstance(term, logic.Lam):
        names.append(term.var.name)
        term = term.body
    return names


def _means_action(term) -> bool:
    """A λ-abstraction whose body is an implication (action -> effects): an action's meaning."""
    if not isinstance(term, logic.Lam):
        return False
    while isinstance(term, logic.Lam):
        term = term.body
    return isinstance(term, logic.Imp)


def _entry_place(entry: LexicalEntry, lines: list[str]):
    """``where(name, part)``: the entry's ``SOURCE:LINE:COLUMN: `` prefix, the column that of
    ``name`` in the entry's category or meaning on its line (when the line is known)."""
    loc = entry.location

    def where(name, part) -> str:
        if loc is None:
            return ""
        column = None
        if 1 <= loc.line <= len(lines):
            src = lines[loc.line - 1]
            start = src.find(":=")
            if start >= 0:
                start += 2
                colon = src.find(" : ", start)
                if part == "semantics" and colon >= 0:
                    start = colon + 3
                if name is None:
                    column = len(src[:start]) + len(src[start:]) - len(src[start:].lstrip()) + 1
                else:
                    m = re.compile(rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])").search(src, start)
                    column = m.start() + 1 if m else None
        return f"{loc.source}:{loc.line}" + (f":{column}" if column else "") + ": "

    return where


def _as_cat(cats: _Cat, node):
    if isinstance(node, Token):
        return cats.atom([node])
    return cats.transform(node)


def _unquote(s: str) -> str:
    body = s[1:-1]
    return re.sub(r"\\(.)", r"\1", body)


def _term(tok: Token, text: str, source: str, override: str | None = None):
    raw = str(tok)
    stripped = raw.rstrip()
    body = override if override is not None else stripped
    term = sem.parse_term(body, source=source, line=tok.line, column=tok.column, full_text=text)
    return _normal(term, source, tok, text)


def _normal(term, source: str, tok: Token, text: str):
    """``sem.normalize``, with a bound it passes (``NormalizationError``) placed at ``tok``."""
    try:
        return sem.normalize(term)
    except MirrorError as exc:
        if exc.source is not None:
            raise
        raise type(exc)(f"semantics: {exc.message}", source=source, line=tok.line,
                        column=tok.column, text=text) from None


def _weight(tok: Token, source: str, text: str) -> float:
    """The number after ``@``, which must be finite (``1e400`` would be infinity: P = nan, and
    ``-1e400`` would silently disable the entry)."""
    w = float(tok)
    if not math.isfinite(w):
        raise LexiconError(f"weight {tok!s} is not a finite number", source=source,
                           line=tok.line, column=tok.column, text=text)
    return w


@dataclass
class _State:
    source: str
    text: str
    rules: tuple = DEFAULT_RULES
    starts: list = field(default_factory=list)
    atom_types: dict = field(default_factory=dict)
    unary: list = field(default_factory=list)
    rule_weights: dict = field(default_factory=dict)
    generators: list = field(default_factory=list)
    pending: list = field(default_factory=list)
    seen: dict = field(default_factory=dict)
    kinds: list = field(default_factory=list)
    generalize: str | None = None

    def add_entry(self, word, cat, term, weight, loc: Location, column=1):
        self.pending.append((word, cat, term, weight, loc, column))

    def merge(self, sub: Lexicon, loc):
        self.rules = sub.rules if sub.rules != DEFAULT_RULES else self.rules
        self.starts.extend(c for c in sub.starts if c not in self.starts)
        for name, t in sub.atom_types:
            self.atom_types.setdefault(name, t)
        self.unary.extend(sub.unary)
        self.rule_weights.update(dict(sub.rule_weights))
        self.generators.extend(sub.generators)
        self.kinds.extend(sub.kinds)
        self.generalize = self.generalize or sub.generalize
        for e in sub.entries:
            self.pending.append((e.word, e.category, e.semantics, e.weight, e.location, 1))

    def _checked_kinds(self) -> tuple:
        """The kind statements, checked together (an unknown kind, a cycle: file:line)."""
        if self.kinds:
            from ..kinds import Kinds
            Kinds.from_statements(self.kinds)
        return tuple(self.kinds)

    def build(self) -> Lexicon:
        entries = []
        for i, (word, cat, term, weight, loc, column) in enumerate(self.pending):
            cat = intern(rename_vars(cat, i))
            stype = info = None
            src, line = (loc.source, loc.line) if loc else (self.source, None)
            text = self.text if src == self.source else None
            if term is not None:
                stype, info = _check_entry_type(term, cat, self.atom_types, f"entry {word!r}",
                                                source=src, line=line, column=column, text=text)
            k = (word, cat, term)
            if k in self.seen:
                prev = self.seen[k]
                if prev.weight != weight:
                    raise LexiconError(f"entry {word!r} := {cat} repeated with another weight "
                                       f"(first at {prev.location})", source=src, line=line)
                continue
            e = LexicalEntry(word, cat, term, float(weight), semantic_type=stype, location=loc,
                             type_info=info)
            self.seen[k] = e
            entries.append(e)
        unary = []
        for u in self.unary:
            if u.semantics is not None:
                _, info = _check_entry_type(u.semantics, Functor(u.target, "/", u.source),
                                            self.atom_types, f"unary rule {u.name}", source=self.source)
                u = replace(u, type_info=info)
            unary.append(u)
        self.unary = unary
        return Lexicon(entries=tuple(entries), rules=tuple(self.rules), starts=tuple(self.starts),
                       atom_types=tuple(sorted(self.atom_types.items())), unary=tuple(self.unary),
                       rule_weights=tuple(sorted(self.rule_weights.items())),
                       generators=tuple(self.generators), kinds=self._checked_kinds(),
                       generalize=self.generalize, source=self.source)


# ============================================================================ NLTK reader

def _read_nltk(text: str, source: str) -> Lexicon:
    """NLTK's ``lexicon.fromstring`` notation: ``:-`` primitives (the first is the target),
    ``Family :: Cat``, ``word => Cat {semantics}``; ``var`` categories."""
    if not text.endswith("\n"):
        text += "\n"
    try:
        tree = _nltk_parser().parse(text)
    except UnexpectedInput as exc:
        raise _syntax_error(exc, text, source, "NLTK lexicon") from None
    primitives: list[str] = []
    families: dict[str, Category] = {}
    state = _State(source=source, text=text, rules=NLTK_RULES)
    for st in tree.children:
        line = st.meta.line
        if st.data == "primitives":
            primitives.extend(str(t) for t in st.children)
            continue
        cat_node = st.children[1] if st.data == "family" else st.children[2]
        cat = _nltk_category(cat_node, set(primitives), families, source, text)
        if st.data == "family":
            families[str(st.children[0])] = cat
            continue
        word = str(st.children[0])
        term, column = None, 1
        if len(st.children) > 3:
            stok = st.children[3]
            body = str(stok)[1:-1]
            offset = 1
            m = re.match(r"\s*sem\s*=", body)
            if m:
                body, offset = body[m.end():], offset + m.end()
            term = _normal(sem.parse_term(body, source=source, scope="nltk", line=stok.line,
                                          column=stok.column + offset, full_text=text),
                           source, stok, text)
            column = stok.column
        state.add_entry(word, cat, term, 0.0, Location(source, line), column=column)
    if primitives:
        state.starts = [Atom(primitives[0])]
    return state.build()


def _nltk_category(node, primitives: set, families: dict, source: str, text: str) -> Category:
    if isinstance(node, Token):  # a bare ATOM
        return _nltk_atom(node, None, primitives, families, source, text)
    if node.data == "atom":
        tok = node.children[0]
        feats = node.children[1] if len(node.children) > 1 else None
        return _nltk_atom(tok, feats, primitives, families, source, text)
    res, slash, arg = node.children
    s = str(slash)
    return Functor(_nltk_category(res, primitives, families, source, text), s[0],
                   _nltk_category(arg, primitives, families, source, text), s[1:])


def _nltk_atom(tok, feats, primitives, families, source, text) -> Category:
    name = str(tok)
    if name == "var" and feats is None:
        return CatVar(0)
    if name in families and feats is None:
        return families[name]
    if name in primitives:
        fs = tuple(f.strip() for f in str(feats)[1:-1].split(",")) if feats is not None else ()
        return Atom(name, fs)
    raise LexiconError(f"{name!r} is neither a family nor a primitive category (declare it "
                       f"with ':- {name}')", source=source, line=tok.line, column=tok.column, text=text)
