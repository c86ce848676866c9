"""CCG with a typed λ-calculus: categories, combinators, weighted lexicons, a packed-chart
parser and the log-linear PCCG (SPEC §4).

>>> from reasoner.ccg import Lexicon, parse
>>> lex = Lexicon.load("corpora/maniac/seed.ccg")
>>> best = parse(lex, "knife cut cucumber", k=1)[0]
>>> str(best.semantics), best.probability          # doctest: +SKIP
('cut(knife,cucumber) -> divided(cucumber)', 1.0)

For learning, ``expected_features(lexicon, tokens, target=meaning)`` runs inside–outside and
returns ``log Z``, E[f | M], and with a target ``log Z_L``, E[f | L, M] and ``gradient()``;
features are the ``LexicalEntry`` values used and ``('rule', name)``. The same builder fills
a beam chart (``build_chart(..., policy=ChartPolicy(beam=...))``: word skipping, a type filter,
type-shifting rules) for the on-line learner; ``learner.train`` is the one learner (SGD or,
``update="perceptron"``, the on-line perceptron of :mod:`.online`). A lexicon is an
immutable value: ``add``, ``with_entries``, ``with_weights``, ``without_entries`` and
``with_rules`` return new lexicons; ``to_text``/``save`` write it back losslessly.
"""
from __future__ import annotations

from .category import Atom, CatVar, Category, Functor, parse_category, semantic_type
from .chart import Chart, build_chart, tokenize
from .combinators import ALL_RULES, DEFAULT_RULES, NLTK_RULES, expand_rules
from .derivation import Derivation, layout, tree
from .lexicon import Generator, LexicalEntry, Lexicon, UnaryRule
from .pccg import Expectations, Parse, count_derivations, derivations, expected_features
from . import pccg as _pccg

__all__ = ["Lexicon", "LexicalEntry", "UnaryRule", "Generator", "parse", "Parse", "Derivation",
           "Category", "Atom", "CatVar", "Functor", "parse_category", "semantic_type",
           "build_chart", "Chart", "tokenize", "expected_features", "Expectations",
           "derivations", "count_derivations", "layout", "tree", "ALL_RULES", "DEFAULT_RULES",
           "NLTK_RULES", "expand_rules", "learn"]


def parse(lexicon: Lexicon, tokens_or_text, k: int | None = 10, *, rules=None,
          max_items: int | None = None, max_nodes: int | None = None,
          generalize: bool = True) -> list[Parse]:
    """Parse tokens (a list, or a whitespace-separated string) into their ``k`` most probable
    meanings (all when ``k`` is None), best first. An empty list means no complete parse;
    a token with no entry and no generator raises ``CCGParseError``, unless the lexicon's
    ``generalize`` directive gives it entries (``Parse.generalised`` lists those used;
    ``generalize=False`` ignores the directive); a chart past its bounds (``max_items``,
    ``max_nodes``: see :mod:`.chart`) raises ``ResourceLimitError``."""
    if not generalize:
        lexicon = lexicon.with_generalize(None)
    kw = {} if max_items is None else {"max_items": max_items}
    if max_nodes is not None:
        kw["max_nodes"] = max_nodes
    chart = build_chart(lexicon, tokens_or_text, rules=rules, **kw)
    return _pccg.parses(chart, k)


def learn(examples, seed_lexicon: Lexicon, **settings) -> Lexicon:
    """Learn a weighted lexicon from ``training.Example`` values and a syntax-only seed
    (GENLEX by inverse-λ, then SGD; settings as in ``learn.LearnConfig``)."""
    from .learner import learn as _learn
    return _learn(examples, seed_lexicon, **settings)
