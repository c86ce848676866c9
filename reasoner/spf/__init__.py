"""Readers for the Cornell Semantic Parsing Framework (SPF) formats and the GeoQuery learner:
typed logical forms with subtypes, ontologies, lexicons (multi-word entries) and examples."""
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
