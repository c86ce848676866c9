"""Entries for test words the learnt lexicon has never seen, borrowed through WordNet.

A word no entry covers ("adjoin", "metropolis") would otherwise be skipped. Its WordNet
relatives that the lexicon does know are looked up: other inflections of its base forms
("adjoins" → "adjoin"), then the lemmas sharing a synset with it ("adjoin" → "border",
"metropolis" → "city"). Each single-word entry of such a relative is copied to the unseen word
(origin ``wordnet:<relative>``) with the relative's weight less a cost, and the parser chooses
among them as it would among learnt entries.
"""
from __future__ import annotations

from ..wordnet import POS_LIST, WordNet
from .parser import Entry, Lexicon

__all__ = ["Borrower"]


class Borrower:
    """Borrows entries from ``lexicon`` for words it lacks (one per model; reads WordNet)."""

    def __init__(self, lexicon: Lexicon, weights: dict, wordnet: WordNet | None = None,
                 cost: float = 1.0):
        self.wn = wordnet or WordNet()
        self.lexicon, self.weights, self.cost = lexicon, weights, cost
        self.covered = {w for words in lexicon.index for w in words}
        self.by_base: dict[str, list[str]] = {}
        for words in lexicon.index:
            if len(words) == 1:
                for b in self._bases(words[0]):
                    self.by_base.setdefault(b, []).append(words[0])

    def _bases(self, word: str) -> list[str]:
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

    def borrow(self, tokens) -> tuple[list[Entry], dict]:
        """Entries for the unknown ``tokens`` and their weights (the relative entry's score
        less ``cost``)."""
        weights: dict[Entry, float] = {}   # in the order first borrowed
        for t in self.unknown(tokens):
            for rel in self.relatives(t):
                for e in self.lexicon.lookup((rel,)):
                    b = Entry((t,), e.category, e.meaning, f"wordnet:{rel}")
                    score = sum(self.weights.get(f, 0.0) for f in e.feats) - self.cost
                    if score > weights.get(b, float("-inf")):
                        weights[b] = score
        return list(weights), weights
