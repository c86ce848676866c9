"""The GeoQuery data adapter: readers for the Cornell Semantic Parsing Framework (SPF) formats
(typed logical forms with subtypes, ontologies, lexicons with multi-word entries, examples),
the type hierarchy, GeoQuery's GENLEX templates (:mod:`.templates`) and the benchmark's error
kinds. Parsing and learning are the one CCG stack's: lexicons are ``reasoner.ccg.Lexicon``
values of ``LexicalEntry``, examples ``reasoner.ccg.training.Example``, the chart
``reasoner.ccg.chart.build_chart`` with a beam ``reasoner.ccg.beam.ChartPolicy``, the learner
``reasoner.ccg.learner.train`` with ``update="perceptron"`` (:mod:`reasoner.ccg.online`)."""
from __future__ import annotations

from .types import TypeHierarchy, decode_constant, encode_constant, parse_spf_type
from .logical_form import (canonical, check_types, lf_key, read_logical_form, same_meaning,
                           write_logical_form)
from .readers import (Example, Problem, ReadResult, load_examples, load_lexicon, load_ontology,
                      read_examples, read_lexicon, read_ontology)

__all__ = ["TypeHierarchy", "decode_constant", "encode_constant", "parse_spf_type", "canonical",
           "check_types", "lf_key", "read_logical_form", "same_meaning", "write_logical_form",
           "Example", "Problem", "ReadResult", "load_examples", "load_lexicon", "load_ontology",
           "read_examples", "read_lexicon", "read_ontology"]
