"""Language as prior knowledge (SPEC §3 eq. 7.1 and §9).

- :mod:`.vocabulary` — object/action/scene word classes widened through WordNet
- :mod:`.corpus`, :mod:`.stats` — sentence co-occurrence and trigram LLR statistics, cached;
  ``p_verb_given_noun``, ``action_given_objects`` (P(a | o1, o2)), ``action_prior`` (eq. 7.1)
- :mod:`.em` — EM joint tool–action model, semi-supervised EM, supervised classifier, k-means
- :mod:`.describe` — HMM/Viterbi scene description and ROUGE-1
- :mod:`.plugin` — the ``language`` perception plugin; :mod:`.cli` — ``mirror language``, ``mirror describe``

WordNet itself is :mod:`reasoner.wordnet` (shared with the learner).
"""
from ..lazy import lazy_exports

# Imported on first use (numpy, scikit-learn stay out of ``mirror`` start-up).
_EXPORTS = {**dict.fromkeys(("LanguageStats", "action_given_objects", "action_prior", "build_stats", "llr",
                             "p_verb_given_noun", "rank_actions", "stats_for", "verb_distribution"), ".stats"),
            **dict.fromkeys(("ACTIONS", "OBJECTS", "SPEC_ACTIONS", "LanguageError", "Vocabulary",
                             "default_vocabulary"), ".vocabulary")}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__all__ = ["LanguageStats", "action_given_objects", "action_prior", "build_stats", "llr", "p_verb_given_noun",
           "rank_actions", "stats_for", "verb_distribution", "ACTIONS", "OBJECTS", "SPEC_ACTIONS", "LanguageError",
           "Vocabulary", "default_vocabulary"]
