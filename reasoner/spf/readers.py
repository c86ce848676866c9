"""Readers for SPF data files: ontologies (``.ont``), lexicons (``.lex``) and example files
(``.ccg``: a sentence line, a logical-form line, a blank line).

Malformed records in lexicons and example files are reported as ``Problem`` (``file:line``
and why) and skipped; the caller gets the count. Ontology errors raise (a broken ontology is
not data to skip).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..ccg.category import Category, parse_category
from ..ccg.lexicon import LexicalEntry, Location
from ..ccg.training import Example
from ..errors import LogicTypeError, MirrorError, ParseError
from ..fileio import read_text
from ..logic import Type
from .logical_form import check_types, read_logical_form
from .types import TypeHierarchy, encode_constant, parse_spf_type

__all__ = ["Example", "Problem", "ReadResult", "read_ontology", "read_lexicon", "read_examples",
           "load_ontology", "load_lexicon", "load_examples"]


@dataclass(frozen=True)
class Problem:
    """A skipped record: where and why."""
    source: str
    line: int
    message: str

    def __str__(self):
        return f"{self.source}:{self.line}: {self.message}"


@dataclass(frozen=True)
class ReadResult:
    """What a reader kept and what it skipped."""
    items: tuple
    problems: tuple[Problem, ...] = ()

    @property
    def skipped(self) -> int:
        return len(self.problems)


def _lines(text: str):
    for n, raw in enumerate(text.splitlines(), 1):
        yield n, raw, raw.split("//", 1)[0].strip()


def read_ontology(text: str, hierarchy: TypeHierarchy, source: str = "<text>") -> dict[str, Type]:
    """``( name:type ... )`` → encoded constant name → type (overloads are separate names)."""
    out: dict[str, Type] = {}
    for n, raw, line in _lines(text):
        if line in ("", "(", ")"):
            continue
        if ":" not in line or " " in line:
            raise ParseError(f"expected 'name:type', found {line!r}", source=source, line=n,
                             column=1, text=raw)
        name, ty = line.split(":", 1)
        typ = parse_spf_type(ty, hierarchy, source=source, line=n)
        out[encode_constant(name, typ)] = typ
    return out


def read_lexicon(text: str, hierarchy: TypeHierarchy, source: str = "<text>") -> ReadResult:
    """SPF lexicon lines ``words :- CATEGORY : logical form`` (multi-word ``words`` allowed)
    → project ``LexicalEntry`` values whose ``word`` is the space-joined phrase."""
    entries, problems = [], []
    for n, raw, line in _lines(text):
        if not line:
            continue
        try:
            entries.append(_entry(line, hierarchy, source, n, raw))
        except MirrorError as exc:
            problems.append(Problem(source, n, exc.message if hasattr(exc, "message") else str(exc)))
    return ReadResult(tuple(entries), tuple(problems))


def _entry(line: str, h: TypeHierarchy, source: str, n: int, raw: str) -> LexicalEntry:
    if ":-" not in line:
        raise ParseError("expected 'words :- CATEGORY : meaning'", source=source, line=n, text=raw)
    words, rest = line.split(":-", 1)
    words = " ".join(words.split())
    if not words or " : " not in rest:
        raise ParseError("expected 'words :- CATEGORY : meaning'", source=source, line=n, text=raw)
    cat_text, lf_text = rest.split(" : ", 1)
    cat = parse_category(cat_text.strip())
    term = read_logical_form(lf_text.strip(), h, source=source, line=n)
    try:
        check_types(term, h)
    except LogicTypeError as exc:
        raise ParseError(f"ill-typed meaning: {exc}", source=source, line=n, text=raw) from None
    return LexicalEntry(words, cat, term, 0.0, location=Location(source, n))


def read_examples(text: str, hierarchy: TypeHierarchy, source: str = "<text>") -> ReadResult:
    """Sentence/logical-form/blank-line records → ``reasoner.ccg.training.Example`` values (the
    one example type; id and location ``file:line`` of the sentence); a record whose logical
    form is malformed or ill-typed, or that lacks one, is reported and skipped."""
    examples, problems = [], []
    block: list[tuple[int, str]] = []
    lines = text.splitlines() + [""]
    for n, raw in enumerate(lines, 1):
        s = raw.strip()
        if s.startswith("//"):
            continue
        if s:
            block.append((n, s))
            continue
        if not block:
            continue
        rec, block = block, []
        if len(rec) != 2:
            problems.append(Problem(source, rec[0][0],
                                    f"expected a sentence line and a logical-form line, found "
                                    f"{len(rec)} line(s)"))
            continue
        (ns, sent), (nl, lf) = rec
        try:
            term = read_logical_form(lf, hierarchy, source=source, line=nl)
            check_types(term, hierarchy)
        except (ParseError, LogicTypeError) as exc:
            problems.append(Problem(source, nl, getattr(exc, "message", str(exc)).splitlines()[0]))
            continue
        examples.append(Example(f"{source}:{ns}", tuple(sent.lower().split()), term,
                                location=f"{source}:{ns}"))
    return ReadResult(tuple(examples), tuple(problems))


def load_ontology(path, hierarchy: TypeHierarchy) -> dict[str, Type]:
    return read_ontology(read_text(path), hierarchy, str(path))


def load_lexicon(path, hierarchy: TypeHierarchy) -> ReadResult:
    return read_lexicon(read_text(path), hierarchy, str(path))


def load_examples(path, hierarchy: TypeHierarchy) -> ReadResult:
    return read_examples(read_text(path), hierarchy, str(path))


assert Category and Path
