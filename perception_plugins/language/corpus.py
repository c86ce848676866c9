"""Corpora as sentence units, and the counting pass over them.

A *unit* is one sentence: a WordNet gloss (its headword lemmas, whose part of speech is known,
plus the definition), a WordNet example sentence, or a sentence of a plain-text file (split at
``. ! ?`` and blank lines). Each token is matched to word classes after morphy(7WN) reduction;
a word that can be noun or verb is decided by a few context rules and WordNet's sense-tag
counts (``index.sense``), since no part-of-speech tagger ships with the project.
"""
from __future__ import annotations

import functools
import re
from collections import Counter
from dataclasses import dataclass
from itertools import combinations
from pathlib import Path
from typing import Iterable, Iterator

from reasoner.fileio import read_text
from reasoner.wordnet import NOUN, VERB, WordNet

from .vocabulary import LanguageError, Vocabulary

_WORD = re.compile(r"[a-z]+(?:'[a-z]+)?")
_SENTENCE_END = re.compile(r"(?<=[.!?])\s+|\n\s*\n")
DETERMINERS = frozenset("a an the this that these those his her its their my your our some any each every no".split())
ARTICLES = frozenset("a an the".split())
VERB_CUES = frozenset("to will would can could should must may might".split())
PREPOSITIONS = frozenset("of with in on into onto from for by at over under near beside".split())
SCENE_PREPOSITIONS = ("in", "on", "at", "near", "by", "over", "beside", "into", "onto")


@dataclass(frozen=True)
class Unit:
    """One sentence: tokens (multi-word lemmas joined by ``_``) and parts of speech known in advance."""
    tokens: tuple[str, ...]
    forced: tuple[str | None, ...]


def text_units(text: str, mwes: frozenset[str]) -> Iterator[Unit]:
    """Sentences of plain text as units (no part of speech known)."""
    for sentence in _SENTENCE_END.split(text):
        tokens = join_mwes(_WORD.findall(sentence.lower()), mwes)
        if tokens:
            yield Unit(tokens, (None,) * len(tokens))


def join_mwes(words: list[str], mwes: frozenset[str]) -> tuple[str, ...]:
    """Greedily join runs of 3 or 2 words that form a known multi-word lemma (``peanut_butter``)."""
    firsts = _first_words(mwes)
    if not firsts.intersection(words):
        return tuple(words)
    out, i = [], 0
    while i < len(words):
        for n in ((3, 2) if words[i] in firsts else ()):
            if i + n <= len(words):
                joined = "_".join(words[i:i + n])
                if joined in mwes or (joined.endswith("s") and joined[:-1] in mwes):
                    out.append(joined)
                    i += n
                    break
        else:
            out.append(words[i])
            i += 1
    return tuple(out)


@functools.lru_cache(maxsize=8)
def _first_words(mwes: frozenset[str]) -> frozenset[str]:
    return frozenset(m.split("_", 1)[0] for m in mwes)


def wordnet_units(wn: WordNet, mwes: frozenset[str]) -> Iterator[Unit]:
    """Every gloss (headword lemmas + definition) and example sentence of WordNet."""
    for synset_pos, lemmas, definition, examples in wn.glosses():
        pos = NOUN if synset_pos == NOUN else VERB if synset_pos == VERB else "x"
        heads = tuple(lemma.lower() for lemma in lemmas)
        body = join_mwes(_WORD.findall(definition.lower()), mwes)
        yield Unit(heads + body, (pos,) * len(heads) + (None,) * len(body))
        for example in examples:
            tokens = join_mwes(_WORD.findall(example.lower()), mwes)
            if tokens:
                yield Unit(tokens, (None,) * len(tokens))


def file_units(path: Path, mwes: frozenset[str]) -> list[Unit]:
    """Units of one UTF-8 text file; binary, non-UTF-8 or wordless files are errors."""
    text = read_text(path)  # MirrorError for missing, binary, non-UTF-8
    units = list(text_units(text, mwes))
    if not units:
        raise LanguageError("empty corpus: no words in it", source=str(path))
    return units


def corpus_files(paths: Iterable[str | Path]) -> list[Path]:
    """Files named, and the ``*.txt`` files (sorted) of folders named."""
    files: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            found = sorted(p.rglob("*.txt"))
            if not found:
                raise LanguageError("empty corpus: folder has no *.txt files", source=str(p))
            files.extend(found)
        elif p.exists():
            files.append(p)
        else:
            raise LanguageError("no such corpus file or folder", source=str(p))
    return files


@dataclass
class Counts:
    """Mutable tallies of one counting pass (frozen into ``LanguageStats`` when done)."""
    units: int = 0
    single: Counter = None
    pair: Counter = None
    triple: Counter = None
    prep: Counter = None

    def __post_init__(self):
        self.single, self.pair, self.triple, self.prep = Counter(), Counter(), Counter(), Counter()


class Matcher:
    """Maps tokens to the classes of a vocabulary, deciding noun against verb readings."""

    def __init__(self, wn: WordNet, vocabulary: Vocabulary):
        self.wn = wn
        self.by_pos: dict[str, dict[str, list[int]]] = {NOUN: {}, VERB: {}}
        self.classes = vocabulary.classes
        for i, cls in enumerate(vocabulary.classes):
            for lemma in cls.lemmas:
                self.by_pos[cls.pos].setdefault(lemma, []).append(i)
        self.mwes = frozenset(l for table in self.by_pos.values() for l in table if "_" in l)
        self._readings: dict[str, tuple[tuple[str, ...], tuple[str, ...], bool]] = {}
        self._lookup: dict[str, tuple[tuple[int, ...], tuple[int, ...]]] = {}

    def lookup(self, token: str) -> tuple[tuple[int, ...], tuple[int, ...]]:
        """(noun classes, verb classes) that ``token`` or its base forms belong to."""
        r = self._lookup.get(token)
        if r is None:
            nouns, verbs, _ = self.readings(token)
            found = []
            for pos, bases in ((NOUN, nouns), (VERB, verbs)):
                table = self.by_pos[pos]
                found.append(tuple(sorted({c for form in (token, *bases) for c in table.get(form, ())})))
            r = self._lookup[token] = (found[0], found[1])
        return r

    def readings(self, token: str) -> tuple[tuple[str, ...], tuple[str, ...], bool]:
        """(noun base forms, verb base forms, whether the verb reading is an inflection)."""
        r = self._readings.get(token)
        if r is None:
            nouns, verbs = self.wn.base_forms(token, NOUN), self.wn.base_forms(token, VERB)
            inflected = bool(verbs) and token not in verbs and token.endswith(("ing", "ed"))
            r = self._readings[token] = (nouns, verbs, inflected)
        return r

    def pos_of(self, tokens: tuple[str, ...], i: int, forced: str | None) -> str | None:
        """The part of speech of ``tokens[i]`` in context: ``n``, ``v`` or ``None`` (neither)."""
        if forced is not None:
            return forced
        nouns, verbs, inflected = self.readings(tokens[i])
        if not nouns or not verbs:
            return NOUN if nouns else VERB if verbs else None
        prev = tokens[i - 1] if i else ""
        nxt = tokens[i + 1] if i + 1 < len(tokens) else ""
        if prev in DETERMINERS:
            return NOUN
        if prev in VERB_CUES or nxt in ARTICLES or inflected:
            return VERB
        if prev in PREPOSITIONS:
            return NOUN
        n_tags = sum(self.wn.tag_count(b, NOUN) for b in nouns)
        v_tags = sum(self.wn.tag_count(b, VERB) for b in verbs)
        return VERB if v_tags + 1 > 3 * (n_tags + 1) else NOUN

    def classes_in(self, unit: Unit) -> tuple[set[int], list[tuple[int, int]]]:
        """Classes present in ``unit``, and (token position, class) of every scene-class match."""
        found: set[int] = set()
        positions: set[tuple[int, int]] = set()
        for i, token in enumerate(unit.tokens):
            forced = unit.forced[i]
            if forced is not None:  # a headword lemma: its own base form, part of speech known
                for c in self.by_pos[forced].get(token, ()) if forced in self.by_pos else ():
                    found.add(c)
                    positions.add((i, c))
                continue
            noun_classes, verb_classes = self.lookup(token)
            if not noun_classes and not verb_classes:
                continue
            pos = self.pos_of(unit.tokens, i, unit.forced[i])
            for c in noun_classes if pos == NOUN else verb_classes if pos == VERB else ():
                found.add(c)
                positions.add((i, c))
        return found, sorted(positions)


def count(units: Iterable[Unit], matcher: Matcher, counts: Counts) -> Counts:
    """Add sentence co-occurrence of classes, (object, object, action) triples and scene prepositions."""
    names = [c.name for c in matcher.classes]
    kinds = [c.kind for c in matcher.classes]
    for unit in units:
        counts.units += 1
        found, positions = matcher.classes_in(unit)
        if not found:
            continue
        labels = sorted((kinds[c], names[c]) for c in found)
        counts.single.update(labels)
        counts.pair.update(combinations(labels, 2))
        objects = [n for k, n in labels if k == "object"]
        actions = [n for k, n in labels if k == "action"]
        for o1, o2 in combinations(objects, 2):
            for a in actions:
                counts.triple[(o1, o2, a)] += 1
        for i, c in positions:
            if kinds[c] == "scene":
                for back in (1, 2, 3):
                    if i - back >= 0 and unit.tokens[i - back] in SCENE_PREPOSITIONS:
                        counts.prep[(unit.tokens[i - back], names[c])] += 1
                        break
    return counts
