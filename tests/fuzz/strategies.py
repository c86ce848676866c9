"""Hypothesis strategies of structured near-valid inputs for every fuzz target.

``near_valid(name)`` draws one of the target's seeds and applies a few edits drawn from the
format's own tokens (insertions, deletions, duplications, deep repetitions), so most examples
are one or two mistakes away from a valid file: the inputs that reach deep into a reader.
"""
from __future__ import annotations

from hypothesis import strategies as st

from .harness import TOKENS
from .targets import targets


@st.composite
def _edited(draw, seeds: tuple[str, ...], tokens: list[str]) -> str:
    text = draw(st.sampled_from(seeds or ("",)))
    for _ in range(draw(st.integers(0, 4))):
        n = len(text)
        i = draw(st.integers(0, n))
        j = draw(st.integers(i, n))
        op = draw(st.sampled_from(["insert", "delete", "duplicate", "repeat", "char"]))
        if op == "insert":
            text = text[:i] + draw(st.sampled_from(tokens)) + text[i:]
        elif op == "delete":
            text = text[:i] + text[j:]
        elif op == "duplicate":
            text = text[:j] + text[i:j] + text[j:]
        elif op == "repeat":
            text = text[:i] + draw(st.sampled_from(tokens)) * draw(st.sampled_from([2, 40, 1200])) + text[i:]
        else:
            text = text[:i] + draw(st.characters(blacklist_categories=("Cs",))) + text[j:]
    return text


def near_valid(name: str) -> st.SearchStrategy[str]:
    """Near-valid inputs of one target's format."""
    target = targets()[name]
    return _edited(target.seeds, TOKENS.get(name, ["(", ")", " "]))


def any_text() -> st.SearchStrategy[str]:
    """Arbitrary text, for the formats' outermost layer."""
    return st.text(st.characters(blacklist_categories=("Cs",)), max_size=200)
