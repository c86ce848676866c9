"""Word–constant association from the training pairs: IBM Model 1 (Brown et al. 1993), as
Zettlemoyer & Collins and Kwiatkowski et al. use it to give new lexical entries a first weight.

The logical form's constants are the "target" sentence and the words the "source", with a NULL
word; ``t[(word, constant)]`` is the probability that ``word`` generates ``constant``, estimated
by EM.
"""
from __future__ import annotations

from collections import defaultdict

from ..logic import constant_counts

__all__ = ["ibm_model1", "association"]

NULL = "<null>"


def ibm_model1(pairs, iterations: int = 10) -> dict[tuple[str, str], float]:
    """``pairs``: (tokens, constants) sequences. Returns t(constant | word)."""
    data = [(tuple(ws) + (NULL,), tuple(cs)) for ws, cs in pairs if cs]
    consts = {c for _, cs in data for c in cs}
    if not consts:
        return {}
    uniform = 1.0 / len(consts)
    t: dict[tuple[str, str], float] = defaultdict(lambda: uniform)
    for _ in range(iterations):
        count: dict[tuple[str, str], float] = defaultdict(float)
        total: dict[str, float] = defaultdict(float)
        for ws, cs in data:
            for c in cs:
                z = sum(t[(w, c)] for w in ws)
                for w in ws:
                    p = t[(w, c)] / z
                    count[(w, c)] += p
                    total[w] += p
        t = defaultdict(float, {(w, c): k / total[w] for (w, c), k in count.items()})
    return dict(t)


def association(examples, iterations: int = 10) -> dict[tuple[str, str], float]:
    """t(constant | word) over examples (``training.Example``: the constants of their
    semantics, with repetition, as they occur)."""
    pairs = []
    for ex in examples:
        cs = [c for c, k in constant_counts(ex.semantics).items() for _ in range(k)]
        pairs.append((ex.tokens, cs))
    return ibm_model1(pairs, iterations)
