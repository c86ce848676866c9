"""Word classes: each object, action or scene name widened to WordNet synonyms and hyponyms.

A class is the name itself, the lemmas of its chosen synsets, and the lemmas of their hyponyms
down to ``depth`` levels (SPEC §9: "cup also counts mug"). ``vocabulary.tsv`` beside this file
fixes the senses of SPEC §1's 48 objects, 10 actions and a few kitchen scenes; a word outside
it gets the first WordNet sense of its part of speech (a word WordNet does not know is an error).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

from reasoner.errors import MirrorError
from reasoner.fileio import read_text
from reasoner.wordnet import NOUN, VERB, WordNet, WordNetError, open_wordnet

KINDS = {"object": NOUN, "action": VERB, "scene": NOUN}
VOCABULARY_FILE = Path(__file__).with_name("vocabulary.tsv")
DEPTH = 3
NULL_LABELS = frozenset({"none", "null", "nothing", "empty", "-"})


class LanguageError(MirrorError):
    """Bad input to the language plugin: unknown words, empty or non-text corpora, bad feature files."""


@dataclass(frozen=True)
class WordClass:
    """One class: its name, kind (object/action/scene), WordNet senses and surface lemmas."""
    name: str
    kind: str
    synsets: tuple[str, ...]
    lemmas: frozenset[str]
    display: str

    @property
    def pos(self) -> str:
        return KINDS[self.kind]


def canonical(label: str) -> str:
    """Lower-case, ``_`` for spaces: ``"Cream Cheese"`` → ``"cream_cheese"``."""
    return label.strip().lower().replace(" ", "_").replace("-", "_")


def widen(wn: WordNet, name: str, kind: str, synset_names: tuple[str, ...], depth: int = DEPTH) -> WordClass:
    """The class of ``name``: ``name`` plus synonyms and hyponym lemmas (to ``depth``) of the senses."""
    if kind not in KINDS:
        raise LanguageError(f"unknown word-class kind {kind!r} (known: {', '.join(KINDS)})")
    lemmas = {canonical(name)}
    for sname in synset_names:
        try:
            root = wn.synset(sname)
        except WordNetError as exc:
            raise LanguageError(f"class {name!r}: {exc.message}") from None
        for synset in (root, *wn.hyponyms_to_depth(root, depth)):
            lemmas.update(canonical(lemma) for lemma in synset.lemmas)
    key = canonical(name)
    display = key if wn.synsets(key, KINDS[kind]) or not synset_names else canonical(wn.synset(synset_names[0]).lemmas[0])
    return WordClass(name=key, kind=kind, synsets=tuple(synset_names), lemmas=frozenset(lemmas),
                     display=display.replace("_", " "))


def from_wordnet(wn: WordNet, name: str, kind: str, depth: int = DEPTH) -> WordClass:
    """A class for a word outside the vocabulary file: its first WordNet sense of the kind's POS."""
    key = canonical(name)
    if key in NULL_LABELS:
        raise LanguageError(f"{name!r} names no object")
    senses = wn.synsets(key, KINDS[kind])
    if not senses:
        pos = "verb" if KINDS[kind] == VERB else "noun"
        raise LanguageError(f"WordNet does not know {name!r} as a {pos}; give a word WordNet knows "
                            f"(or add it to {VOCABULARY_FILE.name} with chosen senses)")
    return widen(wn, key, kind, (senses[0].name,), depth)


@functools.lru_cache(maxsize=4)
def _default_rows(path: str) -> tuple[tuple[str, str, tuple[str, ...]], ...]:
    rows = []
    for lineno, line in enumerate(read_text(path).splitlines(), 1):
        if not line.strip() or line.startswith("#"):
            continue
        parts = line.split("\t")
        if len(parts) != 3:
            raise LanguageError("expected kind<TAB>name<TAB>synsets", source=path, line=lineno)
        rows.append((parts[0], parts[1], tuple(s.strip() for s in parts[2].split(",") if s.strip())))
    return tuple(rows)


@dataclass(frozen=True)
class Vocabulary:
    """The classes statistics are counted for, given as rows (kind, name, senses).

    Classes are widened through WordNet only when first needed, so a cached statistics file
    can be found (its key is built from the rows) without touching WordNet.
    """
    rows: tuple[tuple[str, str, tuple[str, ...]], ...]
    depth: int = DEPTH
    wordnet_root: str | None = None

    @functools.cached_property
    def classes(self) -> tuple[WordClass, ...]:
        wn = open_wordnet(self.wordnet_root)
        return tuple(widen(wn, name, kind, senses, self.depth) for kind, name, senses in self.rows)

    def of_kind(self, kind: str) -> tuple[WordClass, ...]:
        return tuple(c for c in self.classes if c.kind == kind)

    def names(self, kind: str) -> tuple[str, ...]:
        return tuple(name for k, name, _ in self.rows if k == kind)

    def has(self, name: str, kind: str) -> bool:
        key = canonical(name)
        return any(k == kind and n == key for k, n, _ in self.rows)

    def get(self, name: str, kind: str) -> WordClass | None:
        key = canonical(name)
        return next((c for c in self.classes if c.kind == kind and c.name == key), None)

    def signature(self) -> list:
        """A JSON-able description of the rows and depth (with WordNet's files it fixes the classes)."""
        return [self.depth, [[k, n, list(s)] for k, n, s in self.rows]]

    def extended(self, wn: WordNet, names: dict[str, list[str]] | None = None) -> "Vocabulary":
        """This vocabulary plus rows for ``{kind: [names]}`` it lacks (their first WordNet sense)."""
        extra: list[tuple[str, str, tuple[str, ...]]] = []
        for kind, words in (names or {}).items():
            for word in words:
                key = canonical(word)
                if key in NULL_LABELS or self.has(key, kind) or any(r[:2] == (kind, key) for r in extra):
                    continue
                extra.append((kind, key, from_wordnet(wn, key, kind).synsets))
        return self if not extra else Vocabulary(self.rows + tuple(extra), self.depth, self.wordnet_root)


@functools.lru_cache(maxsize=2)
def default_vocabulary(wordnet_root: str | None = None) -> Vocabulary:
    """SPEC §1's 48 objects and 10 actions plus kitchen scenes (``vocabulary.tsv``)."""
    return Vocabulary(_default_rows(str(VOCABULARY_FILE)), DEPTH, wordnet_root)


OBJECTS = ("apple", "blender", "bowl", "bread", "broccoli", "brush", "butter", "carrot", "chicken",
           "chocolate", "corn", "creamcheese", "croutons", "cucumber", "cup", "doughnut", "egg", "fish",
           "flour", "fork", "hen", "jelly", "knife", "lemon", "lettuce", "meat", "milk", "mustard", "oil",
           "onion", "pan", "peanutbutter", "pepper", "pitcher", "plate", "pot", "salmon", "salt", "spatula",
           "spoon", "spreader", "steak", "sugar", "tomato", "tongs", "turkey", "whisk", "yogurt")
ACTIONS = ("cut", "pour", "transfer", "spread", "grip", "stir", "sprinkle", "chop", "peel", "mix")
SPEC_ACTIONS = tuple(a.capitalize() for a in ACTIONS)
