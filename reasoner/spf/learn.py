"""The GeoQuery learner: online lexicon induction and an averaged perceptron, ZC07-style.

For each training pair, in order, for ``epochs`` passes:

1. parse with the current lexicon (beam, word skipping); if the best parse is right, go on;
2. GENLEX: parse again constrained to the target with the current lexicon plus the candidate
   entries (``template_genlex`` for the ZC05 baseline, ``inverse_genlex`` for the inverse-λ
   learner, which falls back to the templates when inverse-λ yields no correct parse in
   ``inverse+template``); the entries of the best correct parse join the lexicon;
3. if the best unconstrained parse is still wrong, the perceptron moves the weights towards
   the best correct parse's features and away from the wrong one's.

Test parses use the averaged weights; the answer is the best full-span item whose meaning is
closed and well typed under the subtype hierarchy.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

from ..errors import LogicTypeError
from ..logic import FunctionType, free_variables
from .genlex import inverse_genlex, template_genlex
from .logical_form import check_types, lf_key
from .parser import SKIP, Entry, Lexicon, parse
from .readers import Example
from .types import TypeHierarchy

__all__ = ["Settings", "Model", "train", "predict", "evaluate", "Result"]


@dataclass(frozen=True)
class Settings:
    genlex: str = "inverse+template"  # "inverse" | "template" | "inverse+template" (fallback)
    epochs: int = 3
    beam: int = 30                   # items kept per span (test and learning)
    genlex_beam: int = 60            # items kept per span in the constrained GENLEX parse
    max_words: int = 3               # longest new entry
    skip_weight: float = -2.0        # initial cost of skipping a word (then learned)
    rate: float = 1.0
    seed_weight: float = 0.5
    new_weight: float = -1.0         # initial weight per word of an entry GENLEX proposes


@dataclass
class Model:
    lexicon: Lexicon
    weights: dict
    hierarchy: TypeHierarchy
    settings: Settings
    log: list = field(default_factory=list)


class _Averaged:
    """Averaged perceptron weights (w − u/c trick)."""

    def __init__(self, w: dict):
        self.w, self.u, self.c = dict(w), {}, 1

    def update(self, good, bad, rate):
        for f, k in good.items():
            self.w[f] = self.w.get(f, 0.0) + rate * k
            self.u[f] = self.u.get(f, 0.0) + self.c * rate * k
        for f, k in bad.items():
            self.w[f] = self.w.get(f, 0.0) - rate * k
            self.u[f] = self.u.get(f, 0.0) - self.c * rate * k

    def tick(self):
        self.c += 1

    def averaged(self) -> dict:
        return {f: v - self.u.get(f, 0.0) / self.c for f, v in self.w.items()}


_KINDS = {"inverse": ("inverse",), "template": ("template",),
          "inverse+template": ("inverse", "template")}
ROOTS = frozenset({"S", "NP", "N"})


def _roots(items):
    """Full-span items that can be an answer: an S, NP or N with a closed meaning."""
    return [it for it in items if it.cat.is_atom and it.cat.name in ROOTS
            and not free_variables(it.sem)]


def _slashes(cat) -> int:
    return 0 if cat.is_atom else 1 + _slashes(cat.result) + _slashes(cat.arg)


def _initial(e: Entry, s: "Settings") -> float:
    """A proposed entry's first weight: shorter phrases and simpler categories first."""
    return s.new_weight * len(e.words) - 0.5 * max(0, _slashes(e.category) - 1)


def _correct(items, key):
    return [it for it in _roots(items) if lf_key(it.sem) == key]


def _best(items):
    r = _roots(items)
    return r[0] if r else None


def train(examples: list[Example], seed: list[Entry], hierarchy: TypeHierarchy,
          settings: Settings = Settings(), progress=None, budget_s: float | None = None) -> Model:
    """Learn a lexicon and weights from ``examples`` starting from ``seed`` entries. With
    ``budget_s``, training stops (after the current example) once that many seconds have
    passed; ``Model.log`` then records how far it got."""
    start = time.perf_counter()
    s = settings
    lex = Lexicon(seed)
    init = {e: s.seed_weight for e in seed}
    init[SKIP] = s.skip_weight
    avg = _Averaged(init)
    log = []
    for epoch in range(s.epochs):
        stats = {"epoch": epoch, "right": 0, "added": 0, "updates": 0, "unreachable": 0}
        for n, ex in enumerate(examples):
            if budget_s is not None and time.perf_counter() - start > budget_s:
                stats["stopped_at"] = n
                break
            key = lf_key(ex.meaning)
            pred = _best(parse(lex, ex.tokens, avg.w, beam=s.beam))
            if pred is not None and lf_key(pred.sem) == key:
                stats["right"] += 1
                avg.tick()
                continue
            good = []
            for kind in _KINDS[s.genlex]:
                if kind == "template":
                    cands = template_genlex(ex.tokens, ex.meaning, s.max_words)
                else:
                    cands = inverse_genlex(lex, ex.tokens, ex.meaning, avg.w,
                                           max_words=s.max_words)
                cands = [e for e in cands if e not in lex]
                for e in cands:
                    avg.w.setdefault(e, _initial(e, s))
                good = _correct(parse(lex, ex.tokens, avg.w, beam=s.genlex_beam,
                                      target=ex.meaning, extra=Lexicon(cands)), key)
                for e in cands:
                    if avg.w.get(e) == _initial(e, s) and e not in avg.u:
                        del avg.w[e]
                if good:
                    break
            if good:
                new = [e for e in good[0].entries() if e not in lex]
                if new:
                    lex = lex.with_entries(new)
                    for e in new:
                        avg.w.setdefault(e, _initial(e, s))
                    stats["added"] += len(new)
            else:
                stats["unreachable"] += 1
            if good:   # the best correct parse (its new entries now in the lexicon)
                avg.update(good[0].features(), pred.features() if pred is not None else {},
                           s.rate)
                stats["updates"] += 1
            avg.tick()
            if progress is not None and n % 50 == 0:
                progress(epoch, n, stats)
        log.append(stats)
        if "stopped_at" in stats:
            break
    return Model(lex, avg.averaged(), hierarchy, s, log)


def predict(model: Model, tokens):
    """The best closed, well-typed full-span meaning (or None)."""
    for it in _roots(parse(model.lexicon, tokens, model.weights, beam=model.settings.beam)):
        try:
            ty = check_types(it.sem, model.hierarchy)
        except (LogicTypeError, RecursionError):
            continue
        if isinstance(ty, FunctionType) and (isinstance(ty.arg, FunctionType)
                                            or isinstance(ty.res, FunctionType)):
            continue
        return it
    return None


@dataclass(frozen=True)
class Result:
    correct: int
    parsed: int
    total: int
    seconds: float
    errors: tuple = ()

    @property
    def precision(self) -> float:
        return self.correct / self.parsed if self.parsed else 0.0

    @property
    def recall(self) -> float:
        return self.correct / self.total if self.total else 0.0

    @property
    def f1(self) -> float:
        p, r = self.precision, self.recall
        return 2 * p * r / (p + r) if p + r else 0.0


def evaluate(model: Model, examples: list[Example]) -> Result:
    """Exact-match precision/recall over ``examples``; errors kept as (example, prediction)."""
    t0 = time.perf_counter()
    correct = parsed = 0
    errors = []
    for ex in examples:
        it = predict(model, ex.tokens)
        if it is None:
            errors.append((ex, None))
            continue
        parsed += 1
        if lf_key(it.sem) == lf_key(ex.meaning):
            correct += 1
        else:
            errors.append((ex, it))
    return Result(correct, parsed, len(examples), time.perf_counter() - t0, tuple(errors))
