"""Training and test data for the lexicon learner: JSONL, one example per line.

Training line: ``{"tokens": ["cleaver", "chopping", "carrot"], "semantics":
"chopping(cleaver,carrot) -> divided(carrot)", "id": "chopping-01", "source": "..."}``;
``id`` and ``source`` are optional (the id defaults to ``<file>:<line>``); longer token
sequences are allowed. Test chains (``corpora/maniac/test_chains.jsonl``) hold
``{"id", "triplets": [{"tokens", "semantics"}, ...]}``; :func:`read_examples` flattens them into
examples ``<chain id>.<n>``. Blank lines and lines starting with ``#`` are skipped. Every
problem (bad JSON, a missing or mistyped field, a semantics that does not parse or type-check,
a repeated id) raises ``ValidationError`` at ``file:line``.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field

from .. import logic
from ..errors import LogicTypeError, MirrorError, ValidationError
from ..fileio import atomic_write, read_text
from . import semantics as sem

__all__ = ["Example", "read_examples", "parse_examples", "example", "write_examples"]


@dataclass(frozen=True)
class Example:
    """One annotated token sequence; ``semantics`` is β-normal (nested implications
    exported, as the parser writes meanings)."""
    id: str
    tokens: tuple[str, ...]
    semantics: logic.Term
    source: str | None = None
    location: str | None = field(default=None, compare=False)
    chain: str | None = None

    def to_dict(self) -> dict:
        d = {"id": self.id, "tokens": list(self.tokens), "semantics": str(self.semantics)}
        if self.source is not None:
            d["source"] = self.source
        return d


def example(tokens, semantics, id: str = "example", source: str | None = None) -> Example:
    """An example from Python values (tokens: list or whitespace-separated text)."""
    toks = tuple(tokens.split()) if isinstance(tokens, str) else tuple(tokens)
    return _make({"id": id, "tokens": list(toks), "semantics": str(semantics) if not isinstance(
        semantics, str) else semantics, "source": source}, "<examples>", 1, id)


def _fail(msg: str, src: str, line: int) -> ValidationError:
    return ValidationError(msg, source=src, line=line)


def _make(obj, src: str, line: int, default_id: str, chain: str | None = None) -> Example:
    if not isinstance(obj, dict):
        raise _fail(f"expected a JSON object, got {type(obj).__name__}", src, line)
    toks = obj.get("tokens")
    if not isinstance(toks, list) or not toks:
        raise _fail("'tokens' must be a non-empty list of strings", src, line)
    for t in toks:
        if not isinstance(t, str) or not t or any(c.isspace() for c in t):
            raise _fail(f"bad token {t!r}: tokens are non-empty strings without spaces", src, line)
    text = obj.get("semantics")
    if not isinstance(text, str) or not text.strip():
        raise _fail("'semantics' must be a λ-term as text", src, line)
    try:
        term = logic.parse(text)
        logic.infer_types(term)
    except LogicTypeError as exc:
        raise _fail(f"semantics {text!r} does not type-check: {exc.message}", src, line) from None
    except MirrorError as exc:
        raise _fail(f"semantics {text!r} does not parse: {exc.message}", src, line) from None
    ident = obj.get("id", default_id)
    if not isinstance(ident, str) or not ident:
        raise _fail("'id' must be a non-empty string", src, line)
    source = obj.get("source")
    if source is not None and not isinstance(source, str):
        raise _fail("'source' must be a string", src, line)
    return Example(ident, tuple(toks), sem.normalize(term), source, f"{src}:{line}", chain)


def parse_examples(text: str, source: str = "<text>") -> tuple[Example, ...]:
    """Examples from JSONL text (training lines or test chains)."""
    out: list[Example] = []
    seen: dict[str, int] = {}
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        try:
            obj = json.loads(line)
        except RecursionError:
            raise ValidationError("bad JSON: nested too deeply", source=source, line=lineno) from None
        except json.JSONDecodeError as exc:   # the column in the line as written (indented)
            raise ValidationError(f"bad JSON: {exc.msg}", source=source, line=lineno,
                                  column=exc.colno + len(raw) - len(raw.lstrip())) from None
        made: list[Example] = []
        if isinstance(obj, dict) and "triplets" in obj:
            cid = obj.get("id", f"{source}:{lineno}")
            trips = obj["triplets"]
            if not isinstance(cid, str) or not isinstance(trips, list) or not trips:
                raise _fail("a chain needs a string 'id' and a non-empty list 'triplets'", source, lineno)
            for n, t in enumerate(trips, 1):
                if isinstance(t, dict) and "id" not in t:
                    t = dict(t, id=f"{cid}.{n}")
                made.append(_make(t, source, lineno, f"{cid}.{n}", chain=cid))
        else:
            made.append(_make(obj, source, lineno, f"{source}:{lineno}"))
        for ex in made:
            if ex.id in seen:
                raise _fail(f"id {ex.id!r} repeated (first on line {seen[ex.id]})", source, lineno)
            seen[ex.id] = lineno
            out.append(ex)
    return tuple(out)


def read_examples(path) -> tuple[Example, ...]:
    """Read a JSONL file of examples (see the module docstring)."""
    return parse_examples(read_text(path), str(path))


def write_examples(path, examples) -> None:
    """Write examples as training JSONL, atomically."""
    atomic_write(path, "".join(json.dumps(e.to_dict()) + "\n" for e in examples))
