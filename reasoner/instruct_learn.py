"""Learning the instruction lexicon from (instruction, meaning) pairs (issue 27, item 3).

The corpus (``corpora/instructions/pairs.jsonl``, made by ``make_pairs.py`` beside it) holds one
JSON object a line: ``id``, ``text`` (an English instruction as a person writes it), ``semantics``
(its goal, a λ-term of the planner's predicates), ``verbs``, ``split`` (``train`` or ``test``:
held out by verb) and, optionally, ``objects`` present besides those named.

:func:`learn_instructions` learns the verbs with the project's one learner
(``reasoner.ccg.learner.train``, what ``mirror learn`` runs: GENLEX by inverse-λ, then SGD) from
the syntax-only seed ``corpora/instructions/seed-syntax.ccg`` (closed-class words, no verb) with
the Mind's objects as nouns. Each training text is tokenised as :func:`reasoner.instruct.read_instruction`
tokenises it, elided verbs filled in and "it" resolved to the last patient (a word the seed does
not know is a verb). The
learned lexicon records ``generalize wordnet``: read with it, an unseen verb borrows the entry of
its nearest learned verb (``reasoner/instruct.py``). :func:`evaluate` reads each pair with a
grammar and scores the meaning by exact match (α-equivalence of β-normal terms).

``python -m reasoner.instruct_learn [-o learned.ccg]`` learns from the training split, reports
held-out accuracy and writes the lexicon (for ``mirror instruct --grammar``).
"""
from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

from .errors import MirrorError, ValidationError
from .fileio import read_text

ROOT = Path(__file__).resolve().parent.parent
CORPUS = ROOT / "corpora" / "instructions" / "pairs.jsonl"
SEED = ROOT / "corpora" / "instructions" / "seed-syntax.ccg"
SPLITS = ("train", "test")

__all__ = ["CORPUS", "SEED", "Pair", "Scored", "evaluate", "learn_instructions", "read_pairs",
           "seed_lexicon", "training_examples"]


@dataclass(frozen=True)
class Pair:
    """One instruction and its meaning."""
    id: str
    text: str
    semantics: object                # a β-normal Term
    verbs: tuple[str, ...]
    split: str
    objects: tuple[str, ...] = ()
    location: str = ""               # file:line


@dataclass(frozen=True)
class Scored:
    """A pair read with a grammar: the meaning found (or the error) and whether it is exact."""
    pair: Pair
    meaning: str | None
    correct: bool
    error: str | None = None


def _field(obj: dict, name: str, kind, where: dict, required: bool = True):
    value = obj.get(name)
    if value is None and not required:
        return None
    if not isinstance(value, kind) or (isinstance(value, str) and not value.strip()):
        raise ValidationError(f"{name!r} must be {'a non-empty string' if kind is str else 'a list of names'}",
                              **where)
    if isinstance(value, list) and not all(isinstance(v, str) and v for v in value):
        raise ValidationError(f"{name!r} must be a list of non-empty strings", **where)
    return value


def read_pairs(path=CORPUS) -> tuple[Pair, ...]:
    """The pairs of a corpus file (see the module's doc); a bad line is a ``ValidationError``
    at ``file:line``."""
    from . import logic
    from .ccg import semantics as sem
    from .streams import load_json
    source = str(path)
    text = read_text(path)
    out, seen = [], {}
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        where = {"source": source, "line": lineno}
        obj = load_json(line, source, line=lineno, error=ValidationError)
        if not isinstance(obj, dict):
            raise ValidationError(f"expected a JSON object, got {type(obj).__name__}", **where)
        ident = _field(obj, "id", str, where)
        if ident in seen:
            raise ValidationError(f"id {ident!r} repeated (first on line {seen[ident]})", **where)
        seen[ident] = lineno
        meaning = _field(obj, "semantics", str, where)
        try:
            term = logic.parse(meaning)
            logic.infer_types(term)
        except MirrorError as exc:
            raise ValidationError(f"semantics {meaning!r} does not read: {exc.message}", **where) from None
        split = _field(obj, "split", str, where)
        if split not in SPLITS:
            raise ValidationError(f"split {split!r} is neither 'train' nor 'test'", **where)
        out.append(Pair(ident, _field(obj, "text", str, where), sem.normalize(term),
                        tuple(_field(obj, "verbs", list, where)), split,
                        tuple(_field(obj, "objects", list, where, required=False) or ()), f"{source}:{lineno}"))
    if not out:
        raise ValidationError("no instruction pairs", source=source)
    return tuple(out)


def seed_lexicon(mind, path=SEED):
    """The syntax-only seed with the Mind's objects as its nouns."""
    from .ccg import Lexicon
    from .instruct import _entities
    return Lexicon.load(path).with_entries(*_entities(mind.lexicon))


def training_examples(pairs, seed) -> tuple:
    """``reasoner.ccg.training.Example`` values: the pairs' texts tokenised, elided verbs filled
    in and "it" resolved as ``read_instruction`` does (against ``seed``, whose unknown words are
    verbs)."""
    from .ccg.training import example
    from .instruct import _tokens, resolve
    out = []
    for p in pairs:
        tokens, _ = resolve(_tokens(p.text), seed, p.text)
        out.append(example([t.word for t in tokens], p.semantics, p.id, p.location))
    return tuple(out)


def learn_instructions(mind, pairs, seed=None, **settings):
    """Learn the instruction lexicon from ``pairs`` (their training split is the caller's
    choice): a ``reasoner.ccg.learner.LearnResult`` whose lexicon holds no object entries (the
    Mind's are added where it is used) and records ``generalize wordnet``. ``settings``: those
    of ``LearnConfig`` (epochs, rate, …)."""
    from dataclasses import replace

    from .ccg.learner import LearnConfig, train
    from .instruct import _entities
    seed = seed_lexicon(mind) if seed is None else seed
    result = train(training_examples(pairs, seed), seed, LearnConfig(**settings))
    entities = set(_entities(mind.lexicon))
    return replace(result, lexicon=result.lexicon.without_entries(
        lambda e: any(e.word == x.word and e.category == x.category and e.semantics == x.semantics
                      for x in entities)))


def evaluate(mind, pairs, grammar) -> tuple[Scored, ...]:
    """Each pair read with ``grammar`` (a path or ``Lexicon``), its meaning compared with the
    annotation by exact match."""
    from . import logic
    from .instruct import read_instruction
    out = []
    for p in pairs:
        try:
            ins = read_instruction(mind, p.text, p.objects, grammar)
        except MirrorError as exc:
            out.append(Scored(p, None, False, exc.message if hasattr(exc, "message") else str(exc)))
            continue
        out.append(Scored(p, str(ins.meaning), logic.alpha_equivalent(ins.meaning, p.semantics)))
    return tuple(out)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m reasoner.instruct_learn",
                                     description="learn the instruction lexicon from the training split "
                                                 "and report held-out exact-match accuracy")
    parser.add_argument("--corpus", default=str(CORPUS))
    parser.add_argument("--seed-lexicon", default=str(SEED))
    parser.add_argument("--epochs", type=int, default=5)
    parser.add_argument("-o", "--output", help="where to write the learned lexicon")
    args = parser.parse_args(argv)
    from .fileio import check_writable
    from .mind import Mind
    try:
        if args.output:
            check_writable(args.output)
        mind = Mind()
        pairs = read_pairs(args.corpus)
        train = [p for p in pairs if p.split == "train"]
        test = [p for p in pairs if p.split == "test"]
        result = learn_instructions(mind, train, seed_lexicon(mind, args.seed_lexicon), epochs=args.epochs)
        scored = evaluate(mind, test, result.lexicon)
    except MirrorError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    ok = sum(s.correct for s in scored)
    print(f"learned from {len(train)} pairs ({result.proposed} entries proposed, {result.pruned} pruned, "
          f"{len(result.underivable)} underivable); held out {len(test)} pairs by verb: "
          f"{ok}/{len(test)} = {100 * ok / max(1, len(test)):.1f} % exact")
    for s in scored:
        if not s.correct:
            print(f"  wrong {s.pair.id} {s.pair.text!r}: {s.meaning or s.error} (expected {s.pair.semantics})")
    if args.output:
        result.lexicon.save(args.output)
        print(f"-> {args.output}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
