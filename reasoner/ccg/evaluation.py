"""``mirror evaluate LEXICON TEST.jsonl``: a learned lexicon against annotated test data.

Each example (training lines or test chains, :mod:`.training`) is parsed as ``mirror parse``
parses, with generalisation as the lexicon's ``generalize`` directive says (:mod:`.generalize`;
``generalize=False`` / ``--no-generalize``: none; an explicit ``wordnet`` reader: WordNet
generalisation with that reader, directive or not); its best meaning is compared with the annotation by α-equivalence (exact
match) and by the sympy bridge ``reasoner.logic.equivalent`` (logical equivalence). Coverage is
the share of examples with any parse. The generalised entries used are listed, and the errors.
"""
from __future__ import annotations

import argparse
import json
from dataclasses import dataclass

from .. import logic
from ..errors import MirrorError, ValidationError
from .generalize import parse_generalised
from .lexicon import Lexicon
from .training import read_examples

__all__ = ["Outcome", "evaluate", "main", "summary"]


@dataclass(frozen=True)
class Outcome:
    id: str
    tokens: tuple[str, ...]
    expected: str
    got: str | None
    exact: bool
    equivalent: bool
    generalised: tuple[str, ...]
    error: str | None = None

    def to_dict(self) -> dict:
        return {"id": self.id, "tokens": list(self.tokens), "expected": self.expected,
                "got": self.got, "exact": self.exact, "equivalent": self.equivalent,
                "generalised": list(self.generalised), "error": self.error}


def evaluate(lexicon: Lexicon, examples, *, wordnet=None, generalize: bool = True
             ) -> tuple[Outcome, ...]:
    """One :class:`Outcome` per example, in order."""
    from . import parse
    out = []
    for ex in examples:
        try:
            if wordnet is not None and generalize:
                parses, _ = parse_generalised(lexicon, ex.tokens, k=1, wordnet=wordnet)
            else:
                parses = parse(lexicon, ex.tokens, k=1, generalize=generalize)
        except MirrorError as exc:
            out.append(Outcome(ex.id, ex.tokens, str(ex.semantics), None, False, False, (), exc.message))
            continue
        if not parses:
            out.append(Outcome(ex.id, ex.tokens, str(ex.semantics), None, False, False, (), "no parse"))
            continue
        got = parses[0].semantics
        if got is None:    # entries without semantics (a seed's template-less generator)
            bare = sorted({leaf.word for leaf in parses[0].derivation.leaves()
                           if leaf.entry is not None and leaf.entry.semantics is None})
            out.append(Outcome(ex.id, ex.tokens, str(ex.semantics), None, False, False, (),
                               "the best parse has no meaning (no semantics for "
                               + ", ".join(repr(w) for w in bare) + ")"))
            continue
        exact = logic.alpha_equivalent(got, ex.semantics)
        equiv = exact or logic.equivalent(got, ex.semantics)
        gen = tuple(f"{e.word}: {e.provenance}: {e}" for e in parses[0].generalised)
        out.append(Outcome(ex.id, ex.tokens, str(ex.semantics), str(got), exact, equiv, gen))
    return tuple(out)


def summary(outcomes) -> dict:
    n = len(outcomes)
    parsed = sum(o.got is not None for o in outcomes)
    exact = sum(o.exact for o in outcomes)
    equiv = sum(o.equivalent for o in outcomes)
    gen = [o for o in outcomes if o.generalised]
    return {"examples": n, "parsed": parsed, "coverage": parsed / n if n else 0.0,
            "exact": exact, "exact_accuracy": exact / n if n else 0.0,
            "equivalent": equiv, "equivalence_accuracy": equiv / n if n else 0.0,
            "generalised_examples": len(gen), "generalised_exact": sum(o.exact for o in gen)}


USAGE = "mirror evaluate LEXICON TEST.jsonl [--json] [--all] [--no-generalize]"


class _Arguments(argparse.ArgumentParser):
    def error(self, message):
        """Bad arguments: one line (a ``ValidationError``), not argparse's usage and exit."""
        raise ValidationError(f"{message}; usage: {USAGE}")


def main(argv) -> int:
    p = _Arguments(prog="mirror evaluate",
                                description="Evaluate a lexicon on annotated JSONL test data "
                                            "(exit 0 when every example parsed, 1 otherwise).")
    p.add_argument("lexicon", help="a .ccg or NLTK-notation lexicon file (e.g. from 'mirror learn')")
    p.add_argument("test", help="annotated examples: training JSONL lines or test chains")
    p.add_argument("--json", action="store_true", help="machine output")
    p.add_argument("--all", action="store_true", help="list every example, not only errors and generalisations")
    p.add_argument("--no-generalize", action="store_true",
                   help="ignore the lexicon's 'generalize' directive: an unknown word fails its example")
    try:
        args = p.parse_args(argv)
    except SystemExit:   # --help, printed
        return 0
    lex = Lexicon.load(args.lexicon)
    examples = read_examples(args.test)
    if not examples:
        raise ValidationError("no test examples", source=args.test)
    outcomes = evaluate(lex, examples, generalize=not args.no_generalize)
    s = summary(outcomes)
    if args.json:
        print(json.dumps({"summary": s, "outcomes": [o.to_dict() for o in outcomes]}, indent=1))
    else:
        print(f"examples: {s['examples']}")
        print(f"coverage: {s['parsed']}/{s['examples']} ({100 * s['coverage']:.1f}%)")
        print(f"exact match (α-equivalence): {s['exact']}/{s['examples']} ({100 * s['exact_accuracy']:.1f}%)")
        print(f"logical equivalence (sympy): {s['equivalent']}/{s['examples']} "
              f"({100 * s['equivalence_accuracy']:.1f}%)")
        print(f"with generalised entries: {s['generalised_examples']} "
              f"({s['generalised_exact']} exact)")
        for o in outcomes:
            if o.generalised:
                print(f"  generalised {o.id} {' '.join(o.tokens)} => {o.got}"
                      f"{'' if o.exact else '   [WRONG]'}")
                for g in o.generalised:
                    print(f"      {g}")
        errors = [o for o in outcomes if not o.exact]
        print(f"errors: {len(errors)}")
        for o in errors:
            print(f"  {o.id} {' '.join(o.tokens)}: expected {o.expected}; got {o.got or o.error}")
        if args.all:
            for o in outcomes:
                print(f"  {o.id} {' '.join(o.tokens)} => {o.got}")
    return 0 if s["parsed"] == s["examples"] else 1
