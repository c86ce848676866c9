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
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .. import logic
from ..errors import CCGParseError
from ..logic import Const, Term
from . import semantics as sem
from .category import parse_category
from .lexicon import LexicalEntry, Lexicon

__all__ = ["Generalisation", "generalise", "parse_generalised", "similarity"]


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


def _rename(term: Term, old: str, new: str) -> Term:
    """``term`` with the constant ``old`` renamed ``new``."""
    t = type(term)
    if t is Const:
        return Const(new) if term.name == old else term
    if t is logic.Var:
        return term
    if isinstance(term, logic.Binder):
        return t(term.var, _rename(term.body, old, new))
    if isinstance(term, logic.Binary):
        return t(_rename(term.left, old, new), _rename(term.right, old, new))
    if t is logic.Not:
        return logic.Not(_rename(term.body, old, new))
    return logic.App(_rename(term.fn, old, new), _rename(term.arg, old, new))


def generalise(lexicon: Lexicon, tokens, *, wordnet=None, threshold: float = 0.5,
               penalty: float = 1.0, template_weight: float = -3.0
               ) -> tuple[Lexicon, tuple[Generalisation, ...]]:
    """The lexicon with entries for the unseen tokens, and what was generalised."""
    made: list[Generalisation] = []
    templates = None
    for tok in dict.fromkeys(tokens):
        if lexicon.entries_for(tok):
            continue
        try:
            generated = lexicon.lookup(tok)
        except CCGParseError:
            generated = ()
        if generated:
            made.extend(Generalisation(tok, e, None, "segment", 1.0) for e in generated)
            continue
        wn = _wordnet(wordnet)
        if templates is None:
            templates = _templates(lexicon)
        by_cat: dict = {}
        for word, cats in sorted(templates.items()):
            s, why = similarity(wn, tok, word)
            for cat, e in cats.items():
                best = by_cat.get(cat)
                if best is None or (s, e.weight) > (best[0], best[2].weight):
                    by_cat[cat] = (s, why, e, word)
        for cat, (s, why, e, word) in sorted(by_cat.items(), key=lambda kv: str(kv[0])):
            new_sem = _rename(e.semantics, word, tok) if s >= threshold else None
            if new_sem is not None:
                entry = LexicalEntry(tok, cat, sem.normalize(new_sem),
                                     round(e.weight + math.log(s) - penalty, 6))
                made.append(Generalisation(tok, entry, word, why, s))
            else:
                entry = _bare(tok, cat, template_weight)
                if entry is not None:
                    made.append(Generalisation(tok, entry, None, "template", 0.0))
        if wn.synsets(tok, "n") and not wn.morphy(tok, "v"):
            made.append(Generalisation(tok, LexicalEntry(tok, _ENTITY, Const(tok.lower()),
                                                         template_weight), None, "entity", 0.0))
    if not made:
        return lexicon, ()
    return lexicon.with_entries(*(g.entry for g in made if g.relation != "segment")), tuple(made)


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
    return LexicalEntry(tok, cat, sem.normalize(term), weight)


def parse_generalised(lexicon: Lexicon, tokens, *, k: int = 1, wordnet=None, **options):
    """``(parses, generalisations used by the best parse)``."""
    from . import parse
    tokens = tuple(tokens.split()) if isinstance(tokens, str) else tuple(tokens)
    lex, made = generalise(lexicon, tokens, wordnet=wordnet, **options)
    results = parse(lex, tokens, k=k)
    used = ()
    if results:
        leaves = {(l.word, l.entry.category, l.entry.semantics) for l in results[0].derivation.leaves()
                  if l.entry is not None}
        used = tuple(g for g in made if (g.word, g.entry.category, g.entry.semantics) in leaves)
    return results, used
