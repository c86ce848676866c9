"""Learning a weighted lexicon (SPEC §4, "Learning"): the one learner, :func:`train`, used by
``Mind.learn``, ``mirror learn``, ``mirror batch learn`` and the GeoQuery benchmark.

``LearnConfig.update`` chooses the update over the one chart builder (:mod:`.chart`):

* ``"sgd"`` (default; below): GENLEX by inverse-λ over the exact packed chart, then SGD on
  the conditional log-likelihood by inside–outside; distributed epochs through ``map_fn``;
* ``"perceptron"``: the on-line learner over a beam chart (:mod:`.online`, ZC07-style:
  inverse-λ GENLEX with template fallback, factored lexicon, logical-form features, averaged
  perceptron), with ``LearnConfig.online`` its settings and ``LearnConfig.hierarchy`` the
  subtype hierarchy of typed constants (GeoQuery's); the learned lexicon holds each entry at
  its averaged weight, and ``LearnResult.model`` the whole model (every feature) for
  :func:`.online.predict`.

The SGD learner:

1. GENLEX (:mod:`.genlex`) proposes entries for each example's unknown tokens by inverse-λ;
   the union of all proposals, at weight 0, joins the seed (whose template-less generators are
   dropped). Repeated (tokens, meaning) pairs are induced once. GENLEX runs over ``workers`` processes; results are gathered in input order, so
   the lexicon is the same as on one core.
2. SGD on the conditional log-likelihood ``Σ log P(L | M)``, marginalising over derivations by
   the inside–outside pass of :mod:`.pccg`: for each example, in an order shuffled by
   ``random.Random(seed)`` each epoch, ``θ += η_t (E[f | L, M] − E[f | M] − λ θ_f)`` over the
   lexical entries f of that example's chart (L2 applied lazily to those entries), with
   ``η_t = rate / (1 + decay · t)`` after t epochs. Charts are built once per distinct token
   sequence and re-scored with the current weights. Rule features keep their weights.
3. Pruning, after every epoch and every ``prune_every`` SGD steps: a learned entry whose weight is more than ``prune_margin``
   below the best entry of the same word and category is dropped (charts are rebuilt without
   it), so ties and contradictory annotations keep all their entries.
4. The learned lexicon records ``generalize wordnet`` (``LearnConfig.generalize``; None: none),
   so where it is used to parse, an unseen verb borrows its nearest known relative's entry
   (:mod:`.generalize`).

Examples with the same tokens and different meanings are kept: their entries share the
probability mass, and :class:`Contradiction` reports them. An annotation that no entry can
derive is listed in :attr:`LearnResult.underivable` with the reason.
"""
from __future__ import annotations

import math
import random
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace

from .. import logic
from ..errors import LearningError, MirrorError
from . import semantics as sem
from .chart import build_chart
from .genlex import genlex, split_seed
from .lexicon import GENERALIZERS, LexicalEntry, Lexicon
from .pccg import expected_features, parses

__all__ = [
    "UPDATES",
    "ChartModel",
    "Contradiction",
    "EpochStats",
    "LearnConfig",
    "LearnResult",
    "Underivable",
    "example_gradient",
    "learn",
    "nothing_learned",
    "sgd_step",
    "train",
]


#: The updates :func:`train` knows (``LearnConfig.update``).
UPDATES = ("sgd", "perceptron")


@dataclass(frozen=True)
class LearnConfig:
    """Hyper-parameters of :func:`train`. With ``update="perceptron"`` only ``epochs``,
    ``generalize``, ``online`` (the perceptron's own settings: beam, GENLEX kinds, step, …) and
    ``hierarchy`` apply."""
    epochs: int = 10
    rate: float = 1.0
    decay: float = 0.5
    l2: float = 0.001
    seed: int = 0
    prune_margin: float | None = 2.0
    prune_every: int | None = 1000
    workers: int = 1
    max_unknown: int = 2
    generalize: str | None = "wordnet"   # the learned lexicon's ``generalize`` directive
    update: str = "sgd"                  # | "perceptron" (the on-line learner, .online)
    online: object = None                # .online.Settings for "perceptron" (None: defaults)
    hierarchy: object = None             # spf.TypeHierarchy of typed constants ("perceptron")

    def __post_init__(self):
        if self.update not in UPDATES:
            raise LearningError(f"unknown update {self.update!r} (known: {', '.join(UPDATES)})")
        if self.epochs < 0 or self.rate <= 0 or self.decay < 0 or self.l2 < 0 or self.workers < 1 \
                or (self.prune_margin is not None and self.prune_margin < 0) \
                or (self.prune_every is not None and self.prune_every < 1):
            raise LearningError(f"bad learning settings: {self}")
        if self.generalize is not None and self.generalize not in GENERALIZERS:
            raise LearningError(f"unknown generalisation {self.generalize!r} (known: "
                                f"{', '.join(GENERALIZERS)}, or None)")


@dataclass(frozen=True)
class EpochStats:
    epoch: int
    log_likelihood: float
    accuracy: float
    rate: float


@dataclass(frozen=True)
class Underivable:
    id: str
    tokens: tuple[str, ...]
    semantics: str
    reason: str


@dataclass(frozen=True)
class Contradiction:
    """Examples with the same tokens and different meanings; ``meanings``: (meaning, number of
    examples, its probability under the learned lexicon)."""
    tokens: tuple[str, ...]
    meanings: tuple[tuple[str, int, float], ...]


@dataclass(frozen=True)
class LearnResult:
    """What :func:`train` learned. ``model``: for ``update="perceptron"``, the on-line
    learner's :class:`.online.Model` (its lexicon, every feature weight, its settings)."""
    lexicon: Lexicon
    epochs: tuple[EpochStats, ...]
    underivable: tuple[Underivable, ...]
    contradictions: tuple[Contradiction, ...]
    proposed: int
    pruned: int
    model: object = None


def _genlex_one(args):
    base, syntax, tokens, meaning, max_unknown = args
    r = genlex(base, tokens, meaning, max_unknown=max_unknown, syntax=syntax)
    return r.entries, r.reason


_WORKER: dict = {}


def _worker_init(seed: Lexicon) -> None:
    _WORKER["seed"] = split_seed(seed)


def _genlex_remote(args):
    """GENLEX in a worker process (the seed, meanings and entries travel pickled)."""
    tokens, meaning, max_unknown = args
    base, syntax = _WORKER["seed"]
    r = genlex(base, tokens, meaning, max_unknown=max_unknown, syntax=syntax)
    return r.entries, r.reason


def _genlex_parallel(seed_lexicon: Lexicon, examples, config) -> list:
    jobs = [(ex.tokens, ex.semantics, config.max_unknown) for ex in examples]
    chunk = max(1, len(jobs) // (4 * config.workers))
    with ProcessPoolExecutor(config.workers, initializer=_worker_init,
                             initargs=(seed_lexicon,)) as pool:
        return list(pool.map(_genlex_remote, jobs, chunksize=chunk))


class ChartModel:
    """Charts of the distinct token sequences of a lexicon, re-scored with the current weights
    (``theta``: entry → weight): the learner's model, and each distributed worker's."""

    def __init__(self, lexicon: Lexicon):
        self.lexicon = lexicon
        self.charts: dict = {}

    def chart(self, tokens):
        if tokens not in self.charts:
            try:
                ch = build_chart(self.lexicon, tokens)
            except MirrorError as exc:
                self.charts[tokens] = (None, str(exc))
                return self.charts[tokens]
            backs = [(b, b.entry) for it in ch.items for b in it.backs if b.rule == "lex"]
            self.charts[tokens] = (ch, backs)
        return self.charts[tokens]

    def scored(self, tokens, theta: dict):
        """The chart of ``tokens`` with its lexical steps scored by ``theta`` (None when the
        lexicon cannot chart them)."""
        ch, backs = self.chart(tokens)
        if ch is None:
            return None
        for b, e in backs:
            b.score = theta.get(e, 0.0)
        return ch

    def expectations(self, tokens, target, theta: dict):
        ch = self.scored(tokens, theta)
        return None if ch is None else expected_features(self.lexicon, tokens, target, chart=ch)

    def best(self, tokens, theta: dict):
        ch = self.scored(tokens, theta)
        top = [] if ch is None else parses(ch, 1)
        return top[0].semantics if top else None


def _lexical(grad: dict) -> dict:
    """The lexical-entry part of a gradient (rule features keep their weights)."""
    return {f: g for f, g in grad.items() if isinstance(f, LexicalEntry)}


def _update(theta: dict, exp, rate: float, l2: float) -> None:
    """:func:`sgd_step` in place (the training loop's cost stays independent of the
    lexicon's size)."""
    _apply(theta, _lexical(exp.gradient()), rate, l2)


def example_gradient(model: ChartModel, tokens, target, theta: dict):
    """``(log P(L | M), {lexical entry: gradient})`` of one example under ``theta``, or None
    when no parse yields the annotation (what a ``map_fn`` of :func:`train` computes)."""
    exp = model.expectations(tokens, target, theta)
    if exp is None or exp.log_z_target is None or exp.log_z_target == -math.inf:
        return None
    return exp.log_probability, _lexical(exp.gradient())


def _apply(theta: dict, grad: dict, rate: float, l2: float) -> None:
    for f, g in grad.items():
        w = theta.get(f, 0.0)
        theta[f] = w + rate * (g - l2 * w)


def sgd_step(theta: dict, exp, rate: float, l2: float) -> dict:
    """One stochastic gradient ascent step on ``log P(L | M)`` from its ``Expectations``:
    a new weight dict (lexical entries only; L2 on the entries of the example)."""
    out = dict(theta)
    _apply(out, _lexical(exp.gradient()), rate, l2)
    return out


def train(examples, seed_lexicon: Lexicon, config: LearnConfig = LearnConfig(),
          progress=None, map_fn=None, budget_s: float | None = None) -> LearnResult:
    """Learn a weighted lexicon from ``examples`` (``training.Example`` values) and a seed
    lexicon holding only syntax. ``progress(EpochStats)`` is called after each epoch.

    ``map_fn(lexicon, theta, jobs)``, when given, computes an epoch's expectations elsewhere
    (``reasoner.batch.learn``: processes or Ray): ``jobs`` are the (tokens, meaning) pairs in the
    epoch's shuffled order, the answer one :func:`example_gradient` value per job, all from the
    weights at the epoch's start (synchronous SGD; pruning after each epoch only). The updates
    are applied in that order, so any ``map_fn`` computing the same values gives the same
    lexicon bit for bit.

    Both updates run the one epoch loop, :func:`run_epochs` (SGD: an order shuffled by
    ``random.Random(config.seed)`` each epoch; the perceptron: the given order). With
    ``budget_s``, training stops before the next example once that many seconds have passed
    (the last epoch's statistics cover the examples seen)."""
    examples = tuple(examples)
    if not examples:
        raise LearningError("no training examples")
    # training sees only the written entries; the learned lexicon records how it generalises
    seed_lexicon = seed_lexicon.with_generalize(None)
    if config.update == "perceptron":
        if map_fn is not None or config.workers > 1:
            raise LearningError("distributed epochs (map_fn, workers > 1) are for update='sgd'; "
                                "the perceptron learns on one process")
        return _warn_if_nothing(_train_online(examples, seed_lexicon, config, progress, budget_s), len(examples))
    base, syntax = split_seed(seed_lexicon)
    # GENLEX is a function of (tokens, meaning): repeated pairs are induced once.
    first: dict = {}
    for ex in examples:
        first.setdefault((ex.tokens, sem.key(ex.semantics)), ex)
    distinct = list(first.values())
    if config.workers > 1 and len(distinct) > 1:
        got = _genlex_parallel(seed_lexicon, distinct, config)
    else:
        got = [_genlex_one((base, syntax, ex.tokens, ex.semantics, config.max_unknown))
               for ex in distinct]
    by_pair = dict(zip(first, got))
    results = [by_pair[(ex.tokens, sem.key(ex.semantics))] for ex in examples]
    proposals: dict = {}
    reasons: dict = {}
    for ex, (entries, reason) in zip(examples, results):
        for e in entries:
            proposals.setdefault((e.word, str(e.category), str(e.semantics)), e)
        if not entries:
            reasons[ex.id] = reason
    learned = [proposals[k] for k in sorted(proposals)]
    lexicon = base.with_entries(*learned)
    model = ChartModel(lexicon)
    theta: dict = {e: e.weight for e in lexicon.entries}
    stats: list[EpochStats] = []
    state = {"lexicon": lexicon, "learned": learned, "model": model, "pruned": 0, "ll": 0.0}
    n_proposed = len(learned)
    total = len(examples)

    def rate_of(epoch):
        return config.rate / (1.0 + config.decay * epoch)

    def step(epoch, n, i):
        ex = examples[i]
        exp = state["model"].expectations(ex.tokens, ex.semantics, theta)
        if exp is not None and exp.log_z_target is not None and exp.log_z_target != -math.inf:
            state["ll"] += exp.log_probability
            _update(theta, exp, rate_of(epoch), config.l2)
        if config.prune_every and (n + 1) % config.prune_every == 0 and n + 1 < total:
            _prune_state(state, theta, config)

    def whole(epoch, order):        # distributed: every gradient from the epoch's first weights
        jobs = [(examples[i].tokens, examples[i].semantics) for i in order]
        for got in map_fn(state["lexicon"], theta, jobs):
            if got is not None:
                state["ll"] += got[0]
                _apply(theta, got[1], rate_of(epoch), config.l2)

    def end(epoch, stopped_at):
        acc = _accuracy(state["model"], examples, theta)
        _prune_state(state, theta, config)
        st = EpochStats(epoch + 1, state["ll"], acc, rate_of(epoch))
        state["ll"] = 0.0
        stats.append(st)
        if progress is not None:
            progress(st)

    run_epochs(total, config.epochs, step, end, rng=random.Random(config.seed),
               budget_s=budget_s, whole_epoch=whole if map_fn is not None else None)
    learned, model, pruned = state["learned"], state["model"], state["pruned"]
    final = _finish(base, learned, theta).with_generalize(config.generalize)
    underivable = _underivable(examples, model, theta, reasons)
    contradictions = _contradictions(examples, final)
    return _warn_if_nothing(LearnResult(final, tuple(stats), underivable, contradictions, n_proposed, pruned),
                            total)


def nothing_learned(result: LearnResult, n_examples: int) -> str | None:
    """Why ``result`` learned nothing, when no example of the ``n_examples`` was derivable
    (the lexicon then is the seed's): the count and the first example's reason; else None."""
    if n_examples == 0 or len(result.underivable) < n_examples:
        return None
    first = result.underivable[0]
    return (f"learned nothing: all {n_examples} examples are underivable (first: {first.id}: "
            f"{' '.join(first.tokens)} => {first.semantics}: {first.reason})")


def _warn_if_nothing(result: LearnResult, n_examples: int) -> LearnResult:
    message = nothing_learned(result, n_examples)
    if message is not None:
        warnings.warn(message, stacklevel=3)
    return result


def run_epochs(n: int, epochs: int, step, end_epoch, *, rng=None, budget_s: float | None = None,
               whole_epoch=None, start: float | None = None) -> int | None:
    """The one epoch loop of both updates (SGD here, the perceptron in :mod:`.online`):
    ``epochs`` passes over examples ``0 … n-1``, in an order shuffled by ``rng`` at the start of
    each epoch (None: the given order, every epoch); ``step(epoch, position, index)`` for each
    example, or ``whole_epoch(epoch, order)`` once for the whole epoch (a distributed map);
    ``end_epoch(epoch, stopped_at)`` after each epoch. With ``budget_s``, the loop stops before
    the next example once that many seconds have passed since ``start`` (default: the call);
    ``stopped_at`` is then the position it stopped at (None otherwise) and is returned."""
    start = time.perf_counter() if start is None else start
    order = list(range(n))
    for epoch in range(epochs):
        if rng is not None:
            rng.shuffle(order)
        stopped = None
        if whole_epoch is not None:
            whole_epoch(epoch, order)
        else:
            for pos, i in enumerate(order):
                if budget_s is not None and time.perf_counter() - start > budget_s:
                    stopped = pos
                    break
                step(epoch, pos, i)
        end_epoch(epoch, stopped)
        if stopped is not None:
            return stopped
    return None


def _prune_state(state: dict, theta: dict, config) -> None:
    """:func:`_prune` on the SGD loop's state (lexicon, learned entries, chart model)."""
    state["lexicon"], state["learned"], state["model"], k = _prune(
        state["lexicon"], state["learned"], state["model"], theta, config)
    state["pruned"] += k


def _train_online(examples, seed: Lexicon, config: LearnConfig, progress, budget_s) -> LearnResult:
    """``update="perceptron"``: :func:`.online.train` from the seed's entries; the learned
    lexicon is the seed's settings with every entry at its averaged weight."""
    from ..spf.types import TypeHierarchy
    from .online import Settings
    from .online import train as online_train
    settings = replace(config.online or Settings(), epochs=config.epochs)
    if config.online is None and seed.starts:     # answers of the seed's start categories
        settings = replace(settings, roots=" ".join(str(c) for c in seed.starts))
    n = len(examples)

    def on_epoch(log):
        if progress is not None:
            progress(EpochStats(log["epoch"] + 1, math.nan, log["right"] / n, settings.rate))

    model = online_train(list(examples), seed, config.hierarchy or TypeHierarchy(),
                         settings, budget_s=budget_s, on_epoch=on_epoch)
    w = model.weights
    entries = tuple(replace(e, weight=round(sum(w.get(f, 0.0) for f in e.feats), 6), parts=())
                    for e in model.lexicon.entries)
    final = replace(split_seed(seed)[0], entries=()).with_entries(*entries).with_generalize(config.generalize)
    stats = tuple(EpochStats(s["epoch"] + 1, math.nan, s["right"] / n, settings.rate)
                  for s in model.log)
    last = model.log[-1] if model.log else {"unreachable_at": ()}
    underivable = tuple(Underivable(examples[i].id, examples[i].tokens, str(examples[i].semantics),
                                    "no GENLEX candidate set parses it to the annotation")
                        for i in last["unreachable_at"])
    proposed = sum(s["added"] for s in model.log)
    return LearnResult(final, stats, underivable, (), proposed, 0, model)


def learn(examples, seed_lexicon: Lexicon, **settings) -> Lexicon:
    """``train(examples, seed_lexicon, LearnConfig(**settings)).lexicon``."""
    return train(examples, seed_lexicon, LearnConfig(**settings)).lexicon


def _accuracy(model: ChartModel, examples, theta) -> float:
    best: dict = {}
    ok = 0
    for ex in examples:
        if ex.tokens not in best:
            best[ex.tokens] = model.best(ex.tokens, theta)
        got = best[ex.tokens]
        ok += got is not None and logic.alpha_equivalent(got, ex.semantics)
    return ok / len(examples)


def _prune(lexicon, learned, model, theta, config):
    """Drop the entries far below their word's best; charts are rebuilt without them."""
    if config.prune_margin is None:
        return lexicon, learned, model, 0
    drop = _pruned(learned, theta, config.prune_margin)
    if not drop:
        return lexicon, learned, model, 0
    for e in drop:
        del theta[e]
    lexicon = lexicon.without_entries(lambda e: e in drop)
    return lexicon, [e for e in learned if e not in drop], ChartModel(lexicon), len(drop)


def _pruned(learned, theta, margin: float) -> set:
    top: dict = {}
    for e in learned:
        k = (e.word, e.category)
        top[k] = max(top.get(k, -math.inf), theta.get(e, 0.0))
    return {e for e in learned if theta.get(e, 0.0) < top[(e.word, e.category)] - margin}


def _finish(base: Lexicon, learned, theta) -> Lexicon:
    kept = [replace(e, weight=round(theta.get(e, 0.0), 6)) for e in learned]
    kept.sort(key=lambda e: (e.word, -e.weight, str(e.category), str(e.semantics)))
    seed_entries = tuple(replace(e, weight=round(theta.get(e, e.weight), 6)) for e in base.entries)
    return replace(base, entries=seed_entries + tuple(kept))


def _underivable(examples, model, theta, reasons) -> tuple:
    out = []
    for ex in examples:
        ch, info = model.chart(ex.tokens)
        if ch is None:
            why = reasons.get(ex.id)
            out.append(Underivable(ex.id, ex.tokens, str(ex.semantics), f"{why}; {info}" if why else info))
            continue
        exp = model.expectations(ex.tokens, ex.semantics, theta)
        if exp.log_z_target is None or exp.log_z_target == -math.inf:
            why = reasons.get(ex.id) or "the lexicon's entries derive other meanings only"
            out.append(Underivable(ex.id, ex.tokens, str(ex.semantics), why))
    return tuple(out)


def _contradictions(examples, lexicon: Lexicon) -> tuple:
    groups: dict = {}
    for ex in examples:
        groups.setdefault(ex.tokens, {}).setdefault(sem.key(ex.semantics), [ex.semantics, 0])[1] += 1
    out = []
    for tokens, meanings in sorted(groups.items()):
        if len(meanings) < 2:
            continue
        try:
            probs = {sem.key(p.semantics): p.probability
                     for p in parses_of(lexicon, tokens)}
        except MirrorError:
            probs = {}
        rows = tuple(sorted(((str(m), n, probs.get(k, 0.0)) for k, (m, n) in meanings.items()),
                            key=lambda r: (-r[2], r[0])))
        out.append(Contradiction(tokens, rows))
    return tuple(out)


def parses_of(lexicon: Lexicon, tokens):
    return parses(build_chart(lexicon, tokens), None)
