"""Language statistics (SPEC §9, eq. 7.1): counts, P(v | n), P(a | o1, o2) and P_Action.

``build_stats`` counts a vocabulary's classes over WordNet's glosses and examples plus any
plain-text corpora, and caches the result in a JSON file named by a SHA-256 of every input
(vocabulary senses and lemmas, WordNet's data files, each corpus file's bytes, the counting
code's version): changing any input changes the key, so a stale cache is never read.

P(a | o1, o2) follows the thesis: Dunning's log-likelihood ratio G² of the trigram (o1, a, o2)
against the action's base rate, here backed off to the two (o, a) bigram ratios because even a
large corpus rarely names tool, action and patient together; only positive associations count:

    score(a) = G²₊(a; o1 ∧ o2) + G²₊(a; o1) + G²₊(a; o2) + α,   P(a | o1, o2) = score(a) / Σ score

Trigrams are counted as unordered object pairs in a sentence, so P(a | o1, o2) = P(a | o2, o1).
"""
from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Iterable, Mapping, Sequence

from reasoner.errors import MirrorError
from reasoner.fileio import atomic_write, read_bytes
from reasoner.observations import Belief
from reasoner.wordnet import WordNet, open_wordnet

from ..cachedir import user_cache_dir
from .corpus import Counts, Matcher, corpus_files, count, file_units, wordnet_units
from .vocabulary import (ACTIONS, NULL_LABELS, SPEC_ACTIONS, LanguageError, Vocabulary, canonical,
                         default_vocabulary)

STATS_VERSION = 3
ALPHA = 1.0
_DATA_FILES = tuple(f"{kind}.{pos}" for kind in ("data", "index") for pos in ("noun", "verb", "adj", "adv")) + ("index.sense",)


def default_corpus_dir() -> Path:
    """``$MIRROR_LANGUAGE_CORPORA`` or the repository's ``corpora/language/text``."""
    env = os.environ.get("MIRROR_LANGUAGE_CORPORA")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "corpora" / "language" / "text"


def cache_dir() -> Path:
    """``$MIRROR_CACHE/language`` or ``~/.cache/mirror/language`` (:mod:`perception_plugins.cachedir`)."""
    return user_cache_dir("language")


@dataclass(frozen=True)
class LanguageStats:
    """Sentence counts of word classes; read-only mappings keyed by (kind, name) tuples."""
    units: int
    single: Mapping[tuple[str, str], int]
    pair: Mapping[tuple[tuple[str, str], tuple[str, str]], int]
    triple: Mapping[tuple[str, str, str], int]
    prep: Mapping[tuple[str, str], int]
    classes: tuple[tuple[str, str, str], ...]          # (kind, name, display)
    sources: tuple[str, ...] = ()
    key: str = ""
    seconds: float = field(default=0.0, compare=False)
    cached: bool = field(default=False, compare=False)

    # -- counts ----------------------------------------------------------------------------
    def n(self, kind: str, name: str) -> int:
        return self.single.get((kind, name), 0)

    def n2(self, a: tuple[str, str], b: tuple[str, str]) -> int:
        if a == b:
            return self.single.get(a, 0)
        return self.pair.get((a, b) if a < b else (b, a), 0)

    def n3(self, o1: str, o2: str, action: str) -> int:
        if o1 == o2:
            return self.n2(("object", o1), ("action", action))
        lo, hi = sorted((o1, o2))
        return self.triple.get((lo, hi, action), 0)

    def names(self, kind: str) -> tuple[str, ...]:
        return tuple(n for k, n, _ in self.classes if k == kind)

    def display(self, kind: str, name: str) -> str:
        return next((d for k, n, d in self.classes if k == kind and n == name), name)

    def has(self, kind: str, name: str) -> bool:
        return any(k == kind and n == name for k, n, _ in self.classes)

    # -- serialisation ---------------------------------------------------------------------
    def to_json(self) -> dict:
        return {"version": STATS_VERSION, "key": self.key, "units": self.units, "sources": list(self.sources),
                "classes": [list(c) for c in self.classes],
                "single": [[k, n, c] for (k, n), c in sorted(self.single.items())],
                "pair": [[list(a), list(b), c] for (a, b), c in sorted(self.pair.items())],
                "triple": [[o1, o2, a, c] for (o1, o2, a), c in sorted(self.triple.items())],
                "prep": [[p, s, c] for (p, s), c in sorted(self.prep.items())],
                "seconds": self.seconds}

    @classmethod
    def from_json(cls, data: dict, cached: bool = False) -> "LanguageStats":
        return cls(units=data["units"],
                   single=MappingProxyType({(k, n): c for k, n, c in data["single"]}),
                   pair=MappingProxyType({(tuple(a), tuple(b)): c for a, b, c in data["pair"]}),
                   triple=MappingProxyType({(o1, o2, a): c for o1, o2, a, c in data["triple"]}),
                   prep=MappingProxyType({(p, s): c for p, s, c in data["prep"]}),
                   classes=tuple(tuple(c) for c in data["classes"]), sources=tuple(data["sources"]),
                   key=data["key"], seconds=data.get("seconds", 0.0), cached=cached)


def _fingerprint(vocabulary: Vocabulary, wn: WordNet, files: Sequence[Path], use_wordnet: bool) -> str:
    digest = hashlib.sha256()
    digest.update(json.dumps({"version": STATS_VERSION, "vocabulary": vocabulary.signature(),
                              "wordnet": use_wordnet}, sort_keys=True).encode())
    for name in _DATA_FILES:  # glosses, lemmas, tag counts: identified by path, size and mtime
        path = wn.root / name
        digest.update(str(path.resolve()).encode())
        if path.is_file():
            st = path.stat()
            digest.update(f"{st.st_size}:{st.st_mtime_ns}".encode())
    for path in files:
        digest.update(str(path.resolve()).encode())
        digest.update(hashlib.sha256(read_bytes(path)).digest())   # bounded; a FIFO or /dev/zero refused
    return digest.hexdigest()


def build_stats(vocabulary: Vocabulary | None = None, corpora: Iterable[str | Path] = (), *,
                use_wordnet: bool = True, use_default_corpora: bool = True, wordnet: WordNet | None = None,
                cache: str | Path | None | bool = None) -> LanguageStats:
    """Count ``vocabulary`` over WordNet's glosses, the default corpus folder and ``corpora``.

    ``cache``: a folder for the cache file (default :func:`cache_dir`), or ``False`` for none.
    Corpus errors (missing, binary, non-UTF-8, wordless files) raise before anything is cached.
    """
    wn = wordnet or open_wordnet()
    vocabulary = vocabulary or default_vocabulary()
    paths = list(corpora)
    default_dir = default_corpus_dir()
    if use_default_corpora and default_dir.is_dir() and any(default_dir.rglob("*.txt")):
        paths = [default_dir, *paths]
    files = corpus_files(paths)
    if not use_wordnet and not files:
        raise LanguageError("empty corpus: no WordNet glosses and no text files to count")
    key = _fingerprint(vocabulary, wn, files, use_wordnet)
    target = None if cache is False else Path(cache or cache_dir()) / f"stats-{key[:32]}.json"
    if target is not None and target.is_file():
        try:
            data = json.loads(target.read_text(encoding="utf-8"))
            if data.get("key") == key and data.get("version") == STATS_VERSION:
                return LanguageStats.from_json(data, cached=True)
        except (OSError, ValueError, KeyError, TypeError):
            pass  # an unreadable cache is rebuilt
    start = time.perf_counter()
    matcher = Matcher(wn, vocabulary)
    counts = Counts()
    sources = []
    per_file = [(path, file_units(path, matcher.mwes)) for path in files]  # validate all first
    if use_wordnet:
        count(wordnet_units(wn, matcher.mwes), matcher, counts)
        sources.append(f"wordnet:{wn.root}")
    for path, units in per_file:
        count(units, matcher, counts)
        sources.append(str(path))
    stats = LanguageStats(units=counts.units, single=MappingProxyType(dict(counts.single)),
                          pair=MappingProxyType(dict(counts.pair)), triple=MappingProxyType(dict(counts.triple)),
                          prep=MappingProxyType(dict(counts.prep)),
                          classes=tuple((c.kind, c.name, c.display) for c in vocabulary.classes),
                          sources=tuple(sources), key=key, seconds=time.perf_counter() - start)
    if target is not None:
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            atomic_write(target, json.dumps(stats.to_json()))
        except (OSError, MirrorError):
            pass  # a read-only cache folder only costs speed
    return stats


@functools.lru_cache(maxsize=8)
def _memo_stats(corpora: tuple[str, ...], extra: tuple[tuple[str, tuple[str, ...]], ...],
                _env: tuple[str, str, str]) -> LanguageStats:
    wn = open_wordnet()
    vocabulary = default_vocabulary().extended(wn, {k: list(v) for k, v in extra})
    return build_stats(vocabulary, corpora, wordnet=wn)


def stats_for(objects: Iterable[str] = (), actions: Iterable[str] = (), corpora: Iterable[str | Path] = ()) -> LanguageStats:
    """Default statistics, extended with classes for words outside the default vocabulary."""
    vocab = default_vocabulary()
    objs = tuple(sorted({canonical(o) for o in objects if canonical(o) not in NULL_LABELS and not vocab.has(o, "object")}))
    acts = tuple(sorted({canonical(a) for a in actions if not vocab.has(a, "action")}))
    extra = tuple(x for x in (("object", objs), ("action", acts)) if x[1])
    env = (str(default_corpus_dir()), str(cache_dir()), os.environ.get("MIRROR_WORDNET", ""))
    return _memo_stats(tuple(str(Path(c).resolve()) for c in corpora), extra, env)


# -- probabilities ---------------------------------------------------------------------------
def llr(k11: float, k12: float, k21: float, k22: float) -> float:
    """Dunning's signed G² of a 2×2 table: positive when k11 is above its expectation."""
    total = k11 + k12 + k21 + k22
    if total <= 0:
        return 0.0
    rows, cols = (k11 + k12, k21 + k22), (k11 + k21, k12 + k22)
    g2 = 0.0
    for k, r, c in ((k11, rows[0], cols[0]), (k12, rows[0], cols[1]), (k21, rows[1], cols[0]), (k22, rows[1], cols[1])):
        if k > 0:
            g2 += k * math.log(k * total / (r * c))
    g2 = max(2.0 * g2, 0.0)
    return g2 if k11 * total >= rows[0] * cols[0] else -g2


def _g2_plus(stats: LanguageStats, joint: int, context: int, action: str) -> float:
    na = stats.n("action", action)
    return max(llr(joint, context - joint, na - joint, stats.units - context - na + joint), 0.0)


def _known(stats: LanguageStats, kind: str, name: str | None) -> str | None:
    if name is None:
        return None
    key = canonical(name)
    if key in NULL_LABELS:
        return None
    if not stats.has(kind, key):
        raise LanguageError(f"no statistics for {kind} {name!r}; use stats_for(...) to extend the vocabulary")
    return key


def p_verb_given_noun(stats: LanguageStats, verb: str, noun: str, noun_kind: str = "object") -> float:
    """SPEC §9: P_L(v | n) = #(v, n) / #(n), sentence counts (0 when n never occurs)."""
    v, n = _known(stats, "action", verb), _known(stats, noun_kind, noun)
    total = stats.n(noun_kind, n)
    return stats.n2((noun_kind, n), ("action", v)) / total if total else 0.0


def verb_distribution(stats: LanguageStats, noun: str, actions: Sequence[str] = ACTIONS,
                      alpha: float = 0.1) -> dict[str, float]:
    """P_L(· | n) normalised over ``actions`` with add-α smoothing (uniform for an unseen noun)."""
    n = _known(stats, "object", noun)
    raw = {a: stats.n2(("object", n), ("action", _known(stats, "action", a))) + alpha for a in actions}
    total = sum(raw.values())
    return {a: v / total for a, v in raw.items()}


def action_given_objects(stats: LanguageStats, o1: str | None, o2: str | None,
                         actions: Sequence[str] = ACTIONS, alpha: float = ALPHA) -> dict[str, float]:
    """P(a | o1, o2) over ``actions`` from trigram and bigram log-likelihood ratios (see module doc).

    ``None`` or a null label (``none``, ``nothing``) for an object drops its terms.
    """
    o1, o2 = _known(stats, "object", o1), _known(stats, "object", o2)
    objs = [o for o in (o1, o2) if o is not None]
    scores = {}
    for a in actions:
        key = _known(stats, "action", a)
        score = alpha
        for o in dict.fromkeys(objs):
            score += _g2_plus(stats, stats.n2(("object", o), ("action", key)), stats.n("object", o), key)
        if o1 is not None and o2 is not None and o1 != o2:
            score += _g2_plus(stats, stats.n3(o1, o2, key), stats.n2(("object", o1), ("object", o2)), key)
        scores[a] = score
    total = sum(scores.values())
    return {a: s / total for a, s in scores.items()}


def action_prior(left_object: Belief, right_object: Belief, actions: Sequence[str] | None = None,
                 stats: LanguageStats | None = None) -> Belief:
    """Eq. 7.1: P_Action(a) = Σ_{o1,o2} P(a | o1, o2) · P_Object1(o1) · P_Object2(o2).

    ``left_object`` is the tool's belief, ``right_object`` the patient's; labels are matched
    case-insensitively (``Knife`` = ``knife``); ``none``/``nothing`` labels carry no evidence.
    ``actions`` defaults to SPEC §1's ten (``Cut``, ``Pour``, …); labels come back as given.
    Objects outside the 48 are widened through WordNet (a word it lacks is a LanguageError).
    """
    actions = SPEC_ACTIONS if actions is None else tuple(actions)
    if not actions:
        raise LanguageError("action_prior needs at least one candidate action")
    if stats is None:
        stats = stats_for(list(left_object.p) + list(right_object.p), actions)
    total = {a: 0.0 for a in actions}
    for o1, p1 in left_object.p.items():
        for o2, p2 in right_object.p.items():
            if p1 * p2 == 0.0:
                continue
            for a, p in action_given_objects(stats, o1, o2, actions).items():
                total[a] += p * p1 * p2
    return Belief(total)


def scene_given(stats: LanguageStats, scene: str, nouns: Sequence[str | None], verb: str | None,
                scenes: Sequence[str], alpha: float = 0.5) -> float:
    """P(s | n, v) ∝ α + Σ #(s, n) + #(s, v), normalised over ``scenes`` (for the description HMM)."""
    def raw(s: str) -> float:
        value = alpha
        for n in nouns:
            if n is not None:
                value += stats.n2(("scene", s), ("object", n))
        if verb is not None:
            value += stats.n2(("scene", s), ("action", verb))
        return value
    return raw(scene) / sum(raw(s) for s in scenes)


def preposition_given_scene(stats: LanguageStats, prep: str, scene: str, preps: Sequence[str],
                            alpha: float = 0.5) -> float:
    """P(p | s) from "p (det) s" counts, add-α smoothed over ``preps``."""
    return (stats.prep.get((prep, scene), 0) + alpha) / sum(stats.prep.get((p, scene), 0) + alpha for p in preps)


def rank_actions(stats: LanguageStats, tool: str, obj: str, actions: Sequence[str] = ACTIONS) -> list[tuple[str, float]]:
    """Candidate actions by P(a | tool, object), best first (ties by name)."""
    dist = action_given_objects(stats, tool, obj, actions)
    return sorted(dist.items(), key=lambda kv: (-kv[1], kv[0]))


__all__ = ["LanguageStats", "build_stats", "stats_for", "llr", "p_verb_given_noun", "verb_distribution",
           "action_given_objects", "action_prior", "rank_actions", "scene_given", "preposition_given_scene",
           "default_corpus_dir", "cache_dir"]
