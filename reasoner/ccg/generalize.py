"""Generalisation to words training never showed (SPEC §4; NL2KR's generalisation step).

For each token without a written entry:

- a segment id (a templated generator of the lexicon, e.g. ``object_014 := N : object_014``)
  is an entity, marked ``segment``;
- any other word may be an action: the learned entries whose meaning uses their own word as
  predicate (``cutting := … cutting(x,y) …``) are templates; the most similar known word by
  WordNet (beyond the thesis) lends its best entry with its predicate renamed to the new word
  (``dicing`` inherits ``→ divided(y)`` from ``cutting``, since dice.v lies under cut.v.01).
  Similarity: 1.0 for a shared synset (synonyms), 0.9 when a sense of the new word lies under a
  sense of the known one (hyponym), else WordNet path similarity; a neighbour needs
  ``threshold`` (0.5). The entry's weight is the source's plus ``log(similarity) − penalty``:
  always lower. Without a neighbour the bare category template ``λy.λx.word(x,y)`` (weight
  ``template_weight``) is used, as the thesis's ``Unknown`` entry;
- a word WordNet knows as a noun also gets an entity entry ``N : word`` (weight
  ``template_weight``).

:func:`parse_generalised` parses with the extended lexicon and reports the generalised entries
its best derivation used.

A beam chart's learner (:mod:`.online`, GeoQuery) borrows instead (:class:`Borrower`, through
:func:`borrowed`): an unseen word ("adjoin", "metropolis") takes the entries of its WordNet
relatives the lexicon knows: other inflections of its base forms ("adjoins" → "adjoin"), then
the lemmas sharing a synset with it ("adjoin" → "border", "metropolis" → "city"), each
single-word entry copied at its relative's weight less a cost. (GeoQuery's meanings are typed
domain constants, not the word itself, so the renaming of the first kind finds nothing there.)

Where users parse, a lexicon's ``generalize wordnet`` directive (written by ``mirror learn``)
makes ``Lexicon.lookup`` call :func:`generalised_entries` for a token with neither an entry nor
a generator, so ``mirror parse``, ``Mind.observe``, the REPL and ``mirror evaluate`` all
generalise; each entry made carries its ``provenance``, and :func:`generalised` lists those a
derivation used. Without WordNet installed the directive warns once
(:class:`GeneralizationWarning`) and unknown words are errors; a beam model's borrowing warns
the same way, once per process for both, and skips unseen words.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

from .. import logic
from ..logic import Const
from . import semantics as sem
from .category import parse_category
from .lexicon import LexicalEntry, Lexicon

__all__ = ["Generalisation", "GeneralizationWarning", "generalise", "generalise_word",
           "generalised", "generalised_entries", "is_generalised", "parse_generalised",
           "similarity", "Borrower", "borrowed", "resource"]


@dataclass(frozen=True)
class Generalisation:
    """An entry made for an unseen word: from ``source`` (a known word, or None) by
    ``relation`` (``synonym``, ``hyponym``, ``path``, ``template``, ``entity``, ``segment``)."""
    word: str
    entry: LexicalEntry
    source: str | None
    relation: str
    similarity: float

    def __str__(self):
        src = f" from {self.source!r} ({self.relation}, {self.similarity:.2f})" if self.source else f" ({self.relation})"
        return f"{self.word}{src}: {self.entry}"


def _wordnet(wordnet):
    if wordnet is not None:
        return wordnet
    from ..wordnet import open_wordnet
    return open_wordnet()


def similarity(wordnet, new: str, known: str) -> tuple[float, str]:
    """How similar two (verb) words are, and why (see the module docstring)."""
    a, b = wordnet.morphy(new, "v"), wordnet.morphy(known, "v")
    if a is None or b is None:
        return 0.0, "none"
    sa, sb = wordnet.synsets(a, "v"), wordnet.synsets(b, "v")
    if set(sa) & set(sb):
        return 1.0, "synonym"
    if any(wordnet.is_under(x, y) for x in sa for y in sb):
        return 0.9, "hyponym"
    return wordnet.word_similarity(a, b, "v"), "path"


def _templates(lexicon: Lexicon) -> dict:
    """Word → its best entry per category among entries that use the word as predicate."""
    out: dict = {}
    for e in lexicon.entries:
        if e.semantics is None or Const(e.word) not in logic.constants(e.semantics):
            continue
        cur = out.setdefault(e.word, {})
        if e.category not in cur or e.weight > cur[e.category].weight:
            cur[e.category] = e
    return out


def generalise_word(lexicon: Lexicon, token: str, wordnet, *, threshold: float = 0.5,
                    penalty: float = 1.0, template_weight: float = -3.0,
                    templates: dict | None = None) -> tuple[Generalisation, ...]:
    """What generalisation makes for one token with neither a written entry nor a generator
    (see the module docstring); each entry's ``provenance`` says where it comes from."""
    if templates is None:
        templates = _templates(lexicon)
    made: list[Generalisation] = []
    by_cat: dict = {}
    for word, cats in sorted(templates.items()):
        s, why = similarity(wordnet, token, word)
        for cat, e in cats.items():
            best = by_cat.get(cat)
            if best is None or (s, e.weight) > (best[0], best[2].weight):
                by_cat[cat] = (s, why, e, word)
    for cat, (s, why, e, word) in sorted(by_cat.items(), key=lambda kv: str(kv[0])):
        new_sem = logic.rename_constants(e.semantics, {word: Const(token)}) if s >= threshold else None
        if new_sem is not None:
            entry = LexicalEntry(token, cat, sem.normalize(new_sem),
                                 round(e.weight + math.log(s) - penalty, 6),
                                 provenance=f"generalised from {word} via WordNet ({why}, "
                                            f"similarity {s:.2f}; weight {e.weight:g} there)")
            made.append(Generalisation(token, entry, word, why, s))
        else:
            entry = _bare(token, cat, template_weight)
            if entry is not None:
                made.append(Generalisation(token, entry, None, "template", 0.0))
    if wordnet.synsets(token, "n") and not wordnet.morphy(token, "v"):
        made.append(Generalisation(token, LexicalEntry(
            token, _ENTITY, Const(token.lower()), template_weight,
            provenance="generalised as an entity (a WordNet noun)"), None, "entity", 0.0))
    return tuple(made)


def generalise(lexicon: Lexicon, tokens, *, wordnet=None, threshold: float = 0.5,
               penalty: float = 1.0, template_weight: float = -3.0
               ) -> tuple[Lexicon, tuple[Generalisation, ...]]:
    """The lexicon with entries for the unseen tokens, and what was generalised."""
    made: list[Generalisation] = []
    templates = None
    for tok in dict.fromkeys(tokens):
        if lexicon.entries_for(tok):
            continue
        generated = lexicon.generated(tok)
        if generated:
            made.extend(Generalisation(tok, e, None, "segment", 1.0) for e in generated)
            continue
        if templates is None:
            templates = _templates(lexicon)
        made.extend(generalise_word(lexicon, tok, _wordnet(wordnet), threshold=threshold,
                                    penalty=penalty, template_weight=template_weight,
                                    templates=templates))
    if not made:
        return lexicon, ()
    return lexicon.with_entries(*(g.entry for g in made if g.relation != "segment")), tuple(made)


class GeneralizationWarning(UserWarning):
    """A lexicon's ``generalize`` directive names a resource that is not available."""


_UNAVAILABLE: dict = {}    # resource key -> the reason, warned about once per process


def resource(name: str, what: str = "the lexicon's 'generalize wordnet'",
              consequence: str = "words with no entry are errors"):
    """The resource a ``generalize NAME`` directive (or a beam model's WordNet borrowing)
    names, or None when it is not available: warned once per process and resource (``what``
    needs it; ``consequence``). The one place that opens WordNet for generalisation."""
    if name != "wordnet":
        return None
    import os

    from ..wordnet import DEFAULT_ROOT, WordNetError, open_wordnet
    key = (name, os.environ.get("MIRROR_WORDNET") or DEFAULT_ROOT)
    if key in _UNAVAILABLE:
        return None
    try:
        return open_wordnet()
    except (WordNetError, OSError) as exc:
        _UNAVAILABLE[key] = str(exc)
        warnings.warn(f"mirror: warning: {what} needs WordNet, which is not available ({exc}); "
                      f"{consequence}", GeneralizationWarning, stacklevel=4)
        return None


def generalised_entries(lexicon: Lexicon, token: str) -> tuple[LexicalEntry, ...]:
    """The entries ``lexicon.generalize`` makes for ``token`` (memoised per lexicon); empty
    when the lexicon has no directive or its resource is not available."""
    if not lexicon.generalize:
        return ()
    cache = lexicon.generalisation_cache
    if token in cache:
        return cache[token]
    wordnet = resource(lexicon.generalize)
    if wordnet is None:
        return ()
    if "\0templates" not in cache:
        cache["\0templates"] = _templates(lexicon)
    made = generalise_word(lexicon, token, wordnet, templates=cache["\0templates"])
    entries = tuple(lexicon.typed(g.entry) for g in made)
    cache[token] = entries
    return entries


def is_generalised(entry) -> bool:
    """Was ``entry`` made by generalisation (its provenance says ``generalised …``)?"""
    return (getattr(entry, "provenance", None) or "").startswith("generalised")


def generalised(derivation) -> tuple[LexicalEntry, ...]:
    """The entries made by generalisation (:func:`is_generalised`) a derivation uses, in
    order."""
    return tuple(leaf.entry for leaf in derivation.leaves() if is_generalised(leaf.entry))


_ENTITY = parse_category("N")


def _bare(tok: str, cat, weight: float) -> LexicalEntry | None:
    """``λ…x.tok(x, …)`` for a functor category of n NP arguments (innermost first)."""
    n, c = 0, cat
    while not c.is_atom:
        if not (c.arg.is_atom and str(c.arg) == "NP"):
            return None        # only entity arguments: an action template, not a connective
        n += 1
        c = c.result
    if n == 0:
        return None
    names = ["x", "y", "z"][:n] if n <= 3 else [f"v{i}" for i in range(1, n + 1)]
    body = logic.app(Const(tok.lower()), *[logic.Var(v) for v in names])
    term = body
    for v in names:
        term = logic.Lam(logic.Var(v), term)
    return LexicalEntry(tok, cat, sem.normalize(term), weight,
                        provenance="generalised from no known word: no WordNet relative among "
                                   "the learned verbs, the bare template")


def parse_generalised(lexicon: Lexicon, tokens, *, k: int = 1, wordnet=None, **options):
    """``(parses, generalisations used by the best parse)``."""
    from . import parse
    tokens = tuple(tokens.split()) if isinstance(tokens, str) else tuple(tokens)
    lex, made = generalise(lexicon, tokens, wordnet=wordnet, **options)
    results = parse(lex.with_generalize(None), tokens, k=k)
    used = ()
    if results:
        leaves = {(leaf.word, leaf.entry.category, leaf.entry.semantics)
                  for leaf in results[0].derivation.leaves() if leaf.entry is not None}
        used = tuple(g for g in made if (g.word, g.entry.category, g.entry.semantics) in leaves)
    return results, used


class Borrower:
    """Borrows entries from ``lexicon`` (a ``Lexicon`` or ``FactoredLexicon``: anything with
    ``entries`` and ``phrase``) for the words it lacks (one per model; reads WordNet).
    ``weights``: feature → weight, as a beam chart scores entries."""

    def __init__(self, lexicon, weights: dict, wordnet=None, cost: float = 1.0):
        self.wn = _wordnet(wordnet)
        self.lexicon, self.weights, self.cost = lexicon, weights, cost
        phrases = dict.fromkeys(e.words for e in lexicon.entries)
        self.covered = {w for words in phrases for w in words}
        self.by_base: dict[str, list[str]] = {}
        for words in phrases:
            if len(words) == 1:
                for b in self._bases(words[0]):
                    self.by_base.setdefault(b, []).append(words[0])

    def _bases(self, word: str) -> list[str]:
        from ..wordnet import POS_LIST
        out = [word]
        for pos in POS_LIST:
            for b in self.wn.base_forms(word, pos):
                if b not in out:
                    out.append(b)
        return out

    def relatives(self, word: str) -> list[str]:
        """Words of the lexicon related to ``word``: inflections of its base forms first, then
        its WordNet synonyms' (multi-word lemmas left out)."""
        out: list[str] = []
        for b in self._bases(word) + [s for s in self.wn.synonyms(word) if "_" not in s]:
            for w in self.by_base.get(b, ()):
                if w != word and w not in out:
                    out.append(w)
        return out

    def unknown(self, tokens) -> list[str]:
        """The tokens no entry of the lexicon covers."""
        return [t for t in dict.fromkeys(tokens) if t not in self.covered]

    def borrow(self, tokens) -> tuple[list[LexicalEntry], dict]:
        """Entries for the unknown ``tokens`` and their weights (the relative entry's score
        less ``cost``); each entry's provenance names its relative."""
        weights: dict[LexicalEntry, float] = {}   # in the order first borrowed
        for t in self.unknown(tokens):
            for rel in self.relatives(t):
                for e in self.lexicon.phrase((rel,)):
                    b = LexicalEntry(t, e.category, e.semantics,
                                     provenance=f"generalised from {rel} via WordNet (relative)")
                    score = sum(self.weights.get(f, 0.0) for f in e.feats) - self.cost
                    if score > weights.get(b, float("-inf")):
                        weights[b] = score
        return list(weights), weights


def borrowed(model, tokens) -> tuple[list[LexicalEntry], dict]:
    """A beam model's WordNet borrowing for ``tokens`` (:class:`.online.Model`: anything with
    ``lexicon``, ``weights``, ``settings.wordnet``, ``settings.wordnet_cost`` and a ``borrower``
    slot): the borrowed entries, in the order first borrowed, and their weights (empty when
    nothing is borrowed or ``settings.wordnet`` is off). The :class:`Borrower` is built on first
    need and kept in ``model.borrower``; without a WordNet database that is warned once per
    process (as for a lexicon's ``generalize wordnet``), ``model.borrower`` becomes False and
    unseen words are skipped."""
    if not model.settings.wordnet:
        return [], {}
    if model.borrower is None:
        wn = resource("wordnet", "WordNet borrowing for unseen words (Settings.wordnet)",
                       "unseen words are skipped (Settings.wordnet=False: no WordNet)")
        model.borrower = (Borrower(model.lexicon, model.weights, wn,
                                   cost=model.settings.wordnet_cost) if wn is not None else False)
    return model.borrower.borrow(tokens) if model.borrower else ([], {})
