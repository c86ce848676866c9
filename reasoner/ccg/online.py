"""The on-line learner over a beam chart: lexicon induction and an averaged perceptron,
ZC07-style (the GeoQuery learner; :func:`.learner.train` runs it for
``LearnConfig(update="perceptron")``).

For each training pair, in order, for ``epochs`` passes:

1. parse with the current lexicon (beam, word skipping, the type-shifting rules ``unary``
   names: a PP modifies a noun, a subject type-raises to compose with its verb); if the best
   parse is right, go on;
2. GENLEX: parse again constrained to the target with the current lexicon plus the candidate
   entries; the entries of the best correct parse join the lexicon. Candidates, tried in turn
   until one set reaches the target: ``inverse`` (inverse-λ splits of the target against the
   known items, categories of at most ``max_slashes`` slashes), then inverse-λ and the ZC05
   templates together (``inverse+template``, the main learner); ``template`` alone for the
   ZC05 baseline; ``factored`` for the factored-lexicon learner (:mod:`.factored`). GENLEX
   proposes a constant-free entry (``name :- S/N : λf.f``) only in a category and meaning the
   seed lexicon already has (inverse-λ otherwise invents identity readings of content words
   that the perceptron then rewards in every sentence) and no
   entry holding an aggregate (count, argmax, argmin, sum) that none of its words is
   associated with under IBM Model 1 (:mod:`.cooccurrence`);
3. if the best unconstrained parse is still wrong, the perceptron moves the weights towards
   the best correct parse's features and away from the wrong one's.

Test parses use the averaged weights, and each span keeps only well-typed items (``typed``);
the answer is the best full-span item of a root
category (``S``) whose meaning is closed and well typed under the subtype hierarchy, with a
type some training answer has (a set, or an atomic type such as ``i`` or ``c``), the
full-span items ranked by their parse score plus the weights of their logical-form features
(:mod:`.lf_features`: which kinds of argument each predicate takes), which the perceptron
learns beside the lexical ones at a tenth of their step (``lf_rate``). A test word no entry covers borrows the entries of its
WordNet relatives that the lexicon knows (:class:`.generalize.Borrower`). When the
learnt lexicon gives no answer, or one only by skipping words, a factored backoff lexicon
(each learnt word with the other templates of its type shape, each sentence head in the other
head categories) is tried, and its answer taken if it skips fewer words.
"""
from __future__ import annotations

import time
from collections import ChainMap
from dataclasses import dataclass, field, fields, replace

from ..errors import LearningError, LogicTypeError
from ..logic import FunctionType, constant_counts, free_variables
from ..spf.logical_form import WellTyped, check_types, lf_key
from ..spf.templates import templates as geo_templates
from ..spf.types import TypeHierarchy, decode_constant
from .beam import SKIP, TYPE_SHIFTS, ChartPolicy
from .chart import build_chart
from .cooccurrence import association
from .factored import FactoredLexicon, Lexeme, Template, factor
from .generalize import borrowed
from .genlex import KINDS, candidates, is_identity, slashes
from .learner import run_epochs
from .lexicon import LexicalEntry, Lexicon
from .lf_features import lf_features, lf_score
from .training import Example

__all__ = [
    "RULES",
    "Model",
    "Result",
    "Settings",
    "answer_types",
    "evaluate",
    "parse",
    "predict",
    "train",
    "unary_rules",
]

#: The combinators of the beam chart.
RULES = (">", "<", ">B", "<B")


def parse(lexicon, tokens, weights: dict, *, beam: int = 40, skip: bool = True, target=None,
          extra=None, typed=None, unary=()) -> list:
    """The full-span items of a beam chart (:class:`.beam.ChartPolicy`) of ``tokens``, best
    first."""
    tokens = tuple(tokens)
    chart = build_chart(lexicon, tokens, rules=RULES, weights=weights, extra=extra,
                        policy=ChartPolicy(beam=beam, skip=skip, target=target, typed=typed,
                                           unary=unary))
    return chart.cell(0, len(tokens))


def lexicon_of(entries) -> Lexicon:
    """A lexicon of ``entries`` for the beam chart (its combinators: :data:`RULES`)."""
    return Lexicon(rules=RULES).with_entries(*entries)


def _extra(entries) -> Lexicon:
    """A sentence's extra entries (GENLEX candidates, borrowed words): a lexicon for the beam
    chart only (not type-checked against categories: the chart's type test judges them)."""
    return Lexicon(entries=tuple(dict.fromkeys(entries)), rules=RULES)


@dataclass(frozen=True)
class Settings:
    genlex: str = "inverse+template"  # | "inverse" | "template" | "factored"
    epochs: int = 3
    beam: int = 30                   # items kept per span (test and learning)
    genlex_beam: int = 60            # items kept per span in the constrained GENLEX parse
    max_words: int = 3               # longest new entry
    max_slashes: int = 3             # most complex category an inverse-λ split may propose
    inverse_depth: int = 3           # nested inverse-λ splits (identities, "the", cost none)
    skip_weight: float = -2.0        # initial cost of skipping a word (then learned)
    learn_skip: bool = True          # … or kept at skip_weight when False
    rate: float = 1.0
    seed_weight: float = 0.5
    new_weight: float = -1.0         # initial weight per word of an entry GENLEX proposes
    cooc_weight: float = 0.0         # × IBM Model 1 association of the entry's words and constants
    cooc_floor: float = 0.2          # association below which a constant counts against
    template_weight: float = -1.0    # initial weight of a template found by GENLEX
    roots: str = "S"                 # categories a full parse may have ("S NP N": any)
    combinators: bool = False        # may GENLEX propose any constant-free entry (λf.f), or
                                     # only in a category and meaning the seed already has?
    backoff: bool = True             # factored backoff lexicon for unparsed test sentences
    backoff_cost: float = 2.0        # its cost for a lexeme–template pairing not learnt
    aggregate_floor: float = 0.15    # an entry GENLEX proposes may hold count/argmax/argmin/sum
                                     # only if one of its words has t(c|w) ≥ this (0: any)
    assoc_floor: float = 0.05        # … and any other domain constant only if t(c|w) ≥ this
    lf_features: bool = True         # rerank full parses by logical-form features (.lf_features)
    lf_rate: float = 0.1             # their perceptron step, relative to the lexical features
    answer_types: bool = True        # an answer's type must be a set or an atomic type some
                                     # training answer has (no truth values, no bare states)
    margin: float = 0.0              # also update when a right parse beats the best wrong one
                                     # by less than this (0: plain perceptron)
    wordnet: bool = True             # test words without entries borrow their WordNet
    wordnet_cost: float = 1.0        # relatives' entries (generalize.Borrower), at this cost
    typed: bool = True               # test parses keep only well-typed items in each span
    typed_learning: bool = False     # … and so do the learner's parses
    unary: str = "pp tr"             # type-shifting rules (beam.TYPE_SHIFTS names: "pp vp tr")
    unary_weight: float = 0.0        # their initial weight (then learned)


@dataclass
class Model:
    lexicon: object                  # Lexicon, or FactoredLexicon (genlex="factored")
    weights: dict
    hierarchy: TypeHierarchy
    settings: Settings
    log: list = field(default_factory=list)
    backoff: object = None           # built on first need by predict()
    borrower: object = None          # likewise (WordNet relatives for unseen words)
    answer_types: frozenset = frozenset()   # types of the training answers (str)
    typed: object = None             # the chart's type test (WellTyped), built on first need

    def __reduce__(self):
        """Pickles with the version that wrote it; one of another version is a clear error."""
        from .lexicon import pickle_version
        return (_unpickle_model, (pickle_version(), {f.name: getattr(self, f.name) for f in fields(self)}))


def _unpickle_model(version: str, state: dict) -> Model:
    from .lexicon import check_pickle_version
    check_pickle_version(version, "GeoQuery model", "train it again", LearningError)
    return Model(**state)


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



def _roots(items, roots, weights=None):
    """Full-span items that can be an answer: one of the ``roots`` categories (Settings.roots)
    with a closed meaning; with ``weights``, best first by parse score plus the weights of
    their logical-form features."""
    out = [it for it in items if it.cat.is_atom and it.cat.name in roots
           and not free_variables(it.sem)]
    if weights is not None:
        out.sort(key=lambda it: -_total(it, weights))
    return out


def _total(item, lf_weights) -> float:
    """An item's score as the ranking sees it (with logical-form features when given)."""
    return item.score + (lf_score(item.sem, lf_weights) if lf_weights is not None else 0.0)


def _features(item, s: Settings):
    """What the perceptron updates for a full parse: its lexical features, and its
    logical-form features when ``s.lf_features``; the skip count unless ``s.learn_skip`` is
    off."""
    f = item.features()
    if not s.learn_skip:
        f.pop(SKIP, None)
    if s.lf_features:
        for k, n in lf_features(item.sem).items():
            f[k] += s.lf_rate * n
    return f


def unary_rules(s: Settings) -> tuple:
    """The type-shifting rules ``s.unary`` names (:data:`.beam.TYPE_SHIFTS`)."""
    unknown = [n for n in s.unary.split() if n not in TYPE_SHIFTS]
    if unknown:
        raise ValueError(f"unknown unary rule(s) {unknown} (known: {sorted(TYPE_SHIFTS)})")
    return tuple(TYPE_SHIFTS[n] for n in s.unary.split())


AGGREGATES = frozenset({"count", "argmax", "argmin", "sum"})
STRUCTURAL = frozenset({"exists", "equals", "the", "not", "true", "forall"})   # no word of their own


class _Init:
    """First weights of what GENLEX proposes: IBM Model 1 association of the words with the
    constants, less a cost per word and per slash; and the aggregate filter."""

    def __init__(self, examples, s: Settings):
        self.t = (association(examples) if (s.cooc_weight or s.aggregate_floor or s.assoc_floor)
                  else {})
        self.s = s

    def plausible(self, e: LexicalEntry) -> bool:
        """False when ``e`` holds a constant none of its words is associated with (IBM
        Model 1 t(c|w) below ``aggregate_floor`` for count, argmax, argmin, sum, below
        ``assoc_floor`` for the other domain constants; exists, equals, the, not are exempt):
        otherwise inverse-λ hands "how many"'s count to "in" and the templates make "the" an
        argmax over elevation."""
        if not self.t:
            return True
        for c in constant_counts(e.semantics):
            d = decode_constant(c)
            if d is None or d[0] in STRUCTURAL:
                continue
            floor = self.s.aggregate_floor if d[0] in AGGREGATES else self.s.assoc_floor
            if floor and max(self.t.get((w, c), 0.0) for w in e.words) < floor:
                return False
        return True

    def assoc(self, words, constants) -> float:
        """Σ over constants of (best word's t(c|w) − ``cooc_floor``): a constant no word of
        the entry explains costs, one a word explains earns."""
        if not constants or not self.t:
            return 0.0
        t, floor = self.t, self.s.cooc_floor
        return sum(max(t.get((w, c), 0.0) for w in words) - floor for c in constants)

    def lexeme(self, lx: Lexeme) -> float:
        return self.s.cooc_weight * self.assoc(lx.words, lx.constants) + self.s.new_weight * len(lx.words)

    def entry(self, e: LexicalEntry) -> float:
        consts = list(constant_counts(e.semantics))
        return (self.s.cooc_weight * self.assoc(e.words, consts) + self.s.new_weight * len(e.words)
                - 0.5 * max(0, slashes(e.category) - 1))


def _correct(items, key, roots):
    return [it for it in _roots(items, roots) if lf_key(it.sem) == key]


def _initialise(e: LexicalEntry, w: dict, init: _Init, s: Settings, fresh: list):
    """Give ``e``'s features their first weights where they have none (noted in ``fresh``):
    a lexeme its association score, a template ``template_weight``, an entry without a
    lexeme (unfactored, or slot-free) the entry score, a factored entry 0."""
    for f in e.feats:
        if f in w:
            continue
        if isinstance(f, Lexeme):
            w[f] = init.lexeme(f)
        elif isinstance(f, Template):
            w[f] = s.template_weight
        elif not any(isinstance(p, Lexeme) for p in e.parts):
            w[f] = init.entry(e)
        else:
            w[f] = 0.0
        fresh.append(f)


def train(examples: list[Example], seed, hierarchy: TypeHierarchy,
          settings: Settings = Settings(), progress=None, budget_s: float | None = None,
          on_epoch=None) -> Model:
    """Learn a lexicon and weights from ``examples`` starting from ``seed``: entries, or a
    ``Lexicon`` whose unary rules (``N => NP``) the beam chart applies too (its generators
    are not used: GENLEX proposes entries for any span). With
    ``budget_s``, training stops (after the current example) once that many seconds have
    passed; ``Model.log`` then records how far it got. ``progress(epoch, n, stats)`` is called
    every 50 examples, ``on_epoch(stats)`` after each epoch (``stats``: its ``Model.log``
    record)."""
    start = time.perf_counter()
    s = settings
    base = replace(seed, rules=RULES, generators=(), generalize=None) if isinstance(seed, Lexicon) else None
    seed = list(seed.entries) if base is not None else list(seed)
    if s.genlex not in KINDS:
        raise ValueError(f"unknown GENLEX {s.genlex!r} (one of {sorted(KINDS)})")
    factored = s.genlex == "factored"
    init = _Init(examples, s)
    if factored:
        lex = FactoredLexicon.from_entries(seed)
        w0: dict = {}
        for e in lex.entries:
            for f in e.feats:
                if isinstance(f, Lexeme) or (f is e and len(e.parts) == 1):
                    w0[f] = s.seed_weight
                else:
                    w0.setdefault(f, 0.0)
    else:
        lex = lexicon_of(seed) if base is None else base
        w0 = {e: s.seed_weight for e in seed}
    w0[SKIP] = s.skip_weight
    unary = unary_rules(s)
    for rule in unary:
        w0[("rule", rule.name)] = s.unary_weight
    avg = _Averaged(w0)
    log = []
    roots = frozenset(s.roots.split())
    typed = WellTyped(hierarchy) if s.typed_learning else None
    combinators = {(e.category, lf_key(e.semantics)) for e in seed
                   if not constant_counts(e.semantics)}
    openers = list({(e.category, lf_key(e.semantics)): (e.category, e.semantics) for e in seed
                    if not constant_counts(e.semantics) and not e.category.is_atom
                    and e.category.result.is_atom and e.category.result.name == "S"}.values())
    state = {"lex": lex}
    # inverse-λ solutions per (H, G), for every search of the training (the same pairs recur
    # when an example is searched again in a later epoch; the solutions depend on them alone)
    solved: dict = {}
    stats: dict = {}
    unreachable: list[int] = []

    def begin(epoch):
        stats.clear()
        stats.update({"epoch": epoch, "right": 0, "added": 0, "updates": 0, "unreachable": 0})
        unreachable.clear()

    def compute(i):
        """Example ``i``'s step on the current lexicon and weights, as a record (kind, new
        entries, GENLEX weights kept (feature, weight), good features, bad features; the last
        two None when nothing is updated); the weights are left as they were."""
        ex = examples[i]
        lex, w = state["lex"], avg.w
        key = lf_key(ex.semantics)
        lfw = w if s.lf_features else None
        ranked = _roots(parse(lex, ex.tokens, w, beam=s.beam, typed=typed, unary=unary),
                        roots, lfw)
        pred = ranked[0] if ranked else None
        if pred is not None and lf_key(pred.sem) == key:
            if s.margin > 0:
                rival = next((it for it in ranked[1:] if lf_key(it.sem) != key), None)
                if rival is not None and (_total(pred, lfw) - _total(rival, lfw) < s.margin):
                    return ("right", (), (), _features(pred, s), _features(rival, s))
            return ("right", (), (), None, None)
        good = []
        kept: list = []
        memo: dict = {}
        for kind in KINDS[s.genlex]:
            cands = [e for e in candidates(kind, lex, ex, w, s, factored, memo, openers,
                                           typed, unary, templates=geo_templates, rules=RULES,
                                           solved=solved)
                     if e not in lex and init.plausible(e) and (
                         s.combinators or constant_counts(e.semantics)
                         or (e.category, lf_key(e.semantics)) in combinators)]
            fresh: list = []
            for e in cands:
                _initialise(e, w, init, s, fresh)
            good = _correct(parse(lex, ex.tokens, w, beam=s.genlex_beam, typed=typed,
                                  unary=unary, target=ex.semantics, extra=_extra(cands)),
                            key, roots)
            keep = set(good[0].features()) if good else set()
            kept = [(f, w[f]) for f in fresh if f in keep]
            for f in fresh:
                del w[f]
            if good:
                break
        if good:
            return ("update", tuple(e for e in good[0].entries() if e not in lex), tuple(kept),
                    _features(good[0], s), _features(pred, s) if pred is not None else {})
        return ("unreachable", (), (), None, None)

    def commit(epoch, n, i, rec):
        kind, new, kept, good, bad = rec
        if kind == "right":
            stats["right"] += 1
            if good is not None:
                avg.update(good, bad, s.rate)
                stats["margin_updates"] = stats.get("margin_updates", 0) + 1
            avg.tick()
            return
        if kind == "update":
            if new:
                state["lex"] = state["lex"].with_entries(*new)
                stats["added"] += len(new)
            for f, v in kept:
                avg.w[f] = v
            avg.update(good, bad, s.rate)
            stats["updates"] += 1
        else:
            stats["unreachable"] += 1
            unreachable.append(n)
        avg.tick()
        if progress is not None and n % 50 == 0:
            progress(epoch, n, stats)

    def step(epoch, n, i):
        commit(epoch, n, i, compute(i))

    def end(epoch, stopped_at):
        if stopped_at is not None:
            stats["stopped_at"] = stopped_at
        log.append(dict(stats, unreachable_at=tuple(unreachable)))
        if on_epoch is not None:
            on_epoch(log[-1])
        begin(epoch + 1)

    begin(0)

    run_epochs(len(examples), s.epochs, step, end, budget_s=budget_s, start=start)
    lex = state["lex"]
    return Model(lex, avg.averaged(), hierarchy, s, log,
                 answer_types=answer_types(examples, hierarchy))


def answer_types(examples, hierarchy: TypeHierarchy) -> frozenset:
    """The types (as written) of the training answers, for ``Settings.answer_types``."""
    out = set()
    for ex in examples:
        try:
            out.add(str(check_types(ex.semantics, hierarchy)))
        except (LogicTypeError, RecursionError):
            continue
    return frozenset(out)


def _answer_type_ok(ty, model: Model) -> bool:
    """A set (``<X,t>``; :func:`_answer` has already ruled out higher-order types) or an
    atomic type a training answer has; anything when the model records no training answer
    types or ``settings.answer_types`` is off."""
    if not (model.settings.answer_types and model.answer_types):
        return True
    if isinstance(ty, FunctionType):
        return str(ty.res) == "t"
    return str(ty) in model.answer_types


def _answer(items, model: Model, roots):
    for it in _roots(items, roots, model.weights if model.settings.lf_features else None):
        try:
            ty = check_types(it.sem, model.hierarchy)
        except (LogicTypeError, RecursionError):
            continue
        if isinstance(ty, FunctionType) and (isinstance(ty.arg, FunctionType)
                                            or isinstance(ty.res, FunctionType)):
            continue
        if not _answer_type_ok(ty, model):
            continue
        return it
    return None


def _is_head(e: LexicalEntry) -> bool:
    """A constant-free sentence head: ``S/X : λx.x`` ("give me", "name", "what is")."""
    c = e.category
    return not c.is_atom and c.result.is_atom and c.result.name == "S" and is_identity(e.semantics)


def _heads(lexicon: Lexicon, weights: dict, cost: float) -> dict:
    """Each sentence head of the lexicon in the other head categories it knows ("give me"
    learnt as ``S/N`` also as ``S/NP``), at ``cost`` below its weight: entry → weight."""
    heads = [e for e in lexicon.entries if _is_head(e)]
    forms = {(e.category, lf_key(e.semantics)): e for e in heads}.values()
    out: dict = {}
    for e in heads:
        w = weights.get(e, 0.0) - cost
        for f in forms:
            v = LexicalEntry(e.word, f.category, f.semantics, provenance="head")
            if f.category != e.category and v not in lexicon and w > out.get(v, float("-inf")):
                out[v] = w
    return out


class _Backoff:
    """The learnt lexicon factored (lexemes × templates) for sentences it cannot parse: an
    entry it learnt keeps its weight; a new pairing scores the best weight of its lexeme plus
    the best weight of its template, less ``backoff_cost``; a sentence head in another head
    category (:func:`_heads`) its own weight less ``backoff_cost``."""

    def __init__(self, model: Model):
        self.cost = model.settings.backoff_cost
        self.known: dict = {}
        self.lex_w: dict = {}
        self.tpl_w: dict = {}
        for e in model.lexicon.entries:
            w = model.weights.get(e, 0.0)
            lx, t = factor(e)
            k = (e.words, e.category, lf_key(e.semantics))
            self.known[k] = max(w, self.known.get(k, w))
            self.lex_w[lx] = max(w, self.lex_w.get(lx, w))
            self.tpl_w[t] = max(w, self.tpl_w.get(t, w))
        heads = _heads(model.lexicon, model.weights, self.cost)
        for e, w in heads.items():
            self.known.setdefault((e.words, e.category, lf_key(e.semantics)), w)
        self.lexicon = FactoredLexicon.from_entries(list(model.lexicon.entries) + list(heads))
        self.base = {SKIP: model.weights.get(SKIP, model.settings.skip_weight)}
        for rule in unary_rules(model.settings):
            self.base[("rule", rule.name)] = model.weights.get(("rule", rule.name), 0.0)

    def weights(self, tokens) -> dict:
        """Weights for every entry the backoff lexicon has for spans of ``tokens``."""
        w = dict(self.base)
        n = len(tokens)
        for i in range(n):
            for j in range(i + 1, min(n, i + self.lexicon.longest) + 1):
                for e in self.lexicon.phrase(tuple(tokens[i:j])):
                    k = (e.words, e.category, lf_key(e.semantics))
                    if k in self.known:
                        w[e] = self.known[k]
                    else:
                        lx = next((p for p in e.parts if isinstance(p, Lexeme)), None)
                        t = next(p for p in e.parts if isinstance(p, Template))
                        w[e] = self.lex_w.get(lx, 0.0) + self.tpl_w.get(t, 0.0) - self.cost
        return w


def _borrowed(model: Model, tokens):
    """The extra lexicon of WordNet-borrowed entries for ``tokens`` (None when nothing is
    borrowed) and the weights to parse with (:func:`.generalize.borrowed`)."""
    new, w = borrowed(model, tokens)
    return (_extra(new), ChainMap(w, model.weights)) if new else (None, model.weights)


def predict(model: Model, tokens):
    """The best closed, well-typed full-span meaning (or None). Where the learnt lexicon
    gives none, or only by skipping words, and ``settings.backoff`` is on, the factored
    backoff lexicon is tried; its answer is taken when it skips fewer words."""
    tokens = tuple(tokens)
    s = model.settings
    roots = frozenset(s.roots.split())
    if s.typed and model.typed is None:
        model.typed = WellTyped(model.hierarchy)
    typed = model.typed if s.typed else None
    extra, weights = _borrowed(model, tokens)
    unary = unary_rules(s)
    it = _answer(parse(model.lexicon, tokens, weights, beam=s.beam, extra=extra, typed=typed,
                       unary=unary), model, roots)
    skipped = it.features()[SKIP] if it is not None else None
    if s.backoff and (it is None or skipped):
        if model.backoff is None:
            model.backoff = _Backoff(model)
        bo = model.backoff
        alt = _answer(parse(bo.lexicon, tokens, bo.weights(tokens), beam=s.beam, typed=typed,
                            unary=unary), model, roots)
        if alt is not None and (it is None or alt.features()[SKIP] < skipped):
            it = alt
    return it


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
        if lf_key(it.sem) == lf_key(ex.semantics):
            correct += 1
        else:
            errors.append((ex, it))
    return Result(correct, parsed, len(examples), time.perf_counter() - t0, tuple(errors))
