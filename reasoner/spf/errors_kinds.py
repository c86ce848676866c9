"""Classifying GeoQuery errors (for the benchmark's error table)."""
from __future__ import annotations

from ..logic import constant_counts

__all__ = ["error_kind"]


def _base(name: str) -> str:
    return name.rsplit("@", 1)[0]


def error_kind(example, item, lexicon=None) -> str:
    """A short label for why ``item`` (a parser item or None) is not ``example``'s meaning."""
    if item is None:
        if lexicon is not None:
            n = len(example.tokens)
            covered = set()
            for i in range(n):
                for j in range(i + 1, min(n, i + lexicon.longest) + 1):
                    if lexicon.phrase(example.tokens[i:j]):
                        covered.update(range(i, j))
            if len(covered) < n:
                return "no parse (words without entries)"
        return "no parse"
    want, got = constant_counts(example.semantics), constant_counts(item.sem)
    missing, extra = want - got, got - want
    if not missing and not extra:
        return "same constants, different structure (scope, argument order, quantifier)"
    mb, eb = {_base(c) for c in missing}, {_base(c) for c in extra}
    if mb and mb == eb:
        return "same name, wrong type (e.g. texas:n for texas:s)"
    if missing and not extra:
        return f"missing {_base(sorted(missing)[0])}"
    if extra and not missing:
        return f"extra {_base(sorted(extra)[0])}"
    return f"{_base(sorted(missing)[0])} read as {_base(sorted(extra)[0])}"
