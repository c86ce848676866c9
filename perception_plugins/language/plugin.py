"""The ``language`` perception plugin: fills visual sentences' action beliefs from language (eq. 7.1).

``mirror observe language SENTENCES.jsonl [--option mode=replace|combine] [--option corpus=PATH]``
reads visual sentences and yields them with ``action`` = P_Action from the object beliefs
(``replace``, the thesis's choice: action beliefs come from language, not vision) or the
normalised product of vision's action belief and P_Action (``combine``).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable, Iterator

from reasoner.observations import Belief, VisualSentence
from reasoner.streams import read_visual_sentences

from .stats import action_prior, stats_for
from .vocabulary import LanguageError


class LanguagePlugin:
    """Perception frontend that re-scores action beliefs with corpus statistics."""
    name = "language"
    api_version = 1

    def observe(self, source: Any, **options: Any) -> Iterator[VisualSentence]:
        mode = str(options.pop("mode", "replace"))
        if mode not in ("replace", "combine"):
            raise LanguageError(f"option mode must be 'replace' or 'combine', not {mode!r}")
        corpus = options.pop("corpus", None)
        if options:
            raise LanguageError(f"unknown option(s) for the language plugin: {', '.join(sorted(options))} "
                                "(known: mode, corpus)")
        sentences: Iterable[VisualSentence]
        if isinstance(source, (str, Path)):
            sentences = read_visual_sentences(source)
        else:
            sentences = list(source)
        for vs in sentences:
            if not isinstance(vs, VisualSentence):
                raise LanguageError(f"the language plugin takes visual sentences, not {type(vs).__name__}")
            actions = tuple(vs.action.p)
            stats = stats_for(list(vs.left_object.p) + list(vs.right_object.p), actions,
                              [corpus] if corpus else ())
            prior = action_prior(vs.left_object, vs.right_object, actions, stats)
            if mode == "combine":
                product = {a: prior.p[a] * vs.action.p[a] for a in actions}
                prior = Belief(product) if sum(product.values()) > 0 else prior
            yield vs.model_copy(update={"action": prior})
