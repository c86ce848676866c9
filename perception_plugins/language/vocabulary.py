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
    """The classes statistics are counted for; immutable, and hashable for cache keys."""
    classes: tuple[WordClass, ...]

    def of_kind(self, kind: str) -> tuple[WordClass, ...]:
        return tuple(c for c in self.classes if c.kind == kind)

    def names(self, kind: str) -> tuple[str, ...]:
        return tuple(c.name for c in self.of_kind(kind))

    def get(self, name: str, kind: str) -> WordClass | None:
        key = canonical(name)
        return next((c for c in self.classes if c.kind == kind and c.name == key), None)

    def signature(self) -> list:
        """A JSON-able description of every class (senses and lemmas), for cache keys."""
        return [[c.kind, c.name, list(c.synsets), sorted(c.lemmas)] for c in self.classes]

    def extended(self, wn: WordNet, names: dict[str, list[str]] | None = None) -> "Vocabulary":
        """This vocabulary plus WordNet-built classes for ``{kind: [names]}`` it lacks."""
        extra = []
        for kind, words in (names or {}).items():
            for word in words:
                if canonical(word) in NULL_LABELS:
                    continue
                if self.get(word, kind) is None and all(c.name != canonical(word) or c.kind != kind for c in extra):
                    extra.append(from_wordnet(wn, word, kind))
        return self if not extra else Vocabulary(self.classes + tuple(extra))


@functools.lru_cache(maxsize=2)
def default_vocabulary(wordnet_root: str | None = None) -> Vocabulary:
    """SPEC §1's 48 objects and 10 actions plus kitchen scenes, widened through WordNet."""
    wn = open_wordnet(wordnet_root)
    return Vocabulary(tuple(widen(wn, name, kind, senses) for kind, name, senses in _default_rows(str(VOCABULARY_FILE))))


OBJECTS = ("apple", "blender", "bowl", "bread", "broccoli", "brush", "butter", "carrot", "chicken",
           "chocolate", "corn", "creamcheese", "croutons", "cucumber", "cup", "doughnut", "egg", "fish",
           "flour", "fork", "hen", "jelly", "knife", "lemon", "lettuce", "meat", "milk", "mustard", "oil",
           "onion", "pan", "peanutbutter", "pepper", "pitcher", "plate", "pot", "salmon", "salt", "spatula",
           "spoon", "spreader", "steak", "sugar", "tomato", "tongs", "turkey", "whisk", "yogurt")
ACTIONS = ("cut", "pour", "transfer", "spread", "grip", "stir", "sprinkle", "chop", "peel", "mix")
SPEC_ACTIONS = tuple(a.capitalize() for a in ACTIONS)
