"""``mirror normalize TERM`` and ``mirror type TERM [--signature name:type,...]``.

A term that starts with ``-`` (a negation) must come after ``--``, which ends the options:
``mirror normalize -- '-p(x)'``; otherwise it is read as an option."""
from __future__ import annotations

import contextlib
import json
import sys

from ..errors import MirrorError
from .infer import infer_types
from .normal import normalize
from .parser import parse
from .types import Signature

#: Said in the help of every subcommand taking a λ-term (or tokens) as an argument.
DASH_NOTE = ("A TERM starting with '-' (a negation) goes after '--', which ends the options: "
             "%(prog)s -- '-p(x)'.")


def dash_hint(parser, what: str = "TERM") -> None:
    """Make ``parser``'s usage errors say how to pass an argument starting with ``-``: argparse
    takes ``-p(x)`` for an option and then reports the argument missing. The hint is added by the
    CLI's parser (``reasoner.cli._Parser.error``, with its other rewrites of argparse's errors)."""
    parser.dash_hint = what


def emit(text: str, stream=None, hint: str = "") -> None:
    """Print ``text``; a ``MirrorError`` (nothing printed) when the output's encoding cannot
    write it (e.g. ``PYTHONIOENCODING=ascii`` with Unicode output). ``hint``: another way out."""
    stream = sys.stdout if stream is None else stream
    encoding = getattr(stream, "encoding", None) or "utf-8"
    try:
        text.encode(encoding)
    except UnicodeEncodeError as exc:
        raise MirrorError(
            f"cannot write {text[exc.start]!r} in the output encoding {encoding}: "
            f"{hint + ' or ' if hint else ''}use a UTF-8 output (PYTHONIOENCODING=utf-8)") from None
    except LookupError:
        pass  # an encoding Python does not know: let print report it
    print(text, file=stream)


@contextlib.contextmanager
def _on_term():
    """An error about the term that names no place (a type clash, a step bound) is given the
    ``<term>`` source its parse errors carry."""
    try:
        yield
    except MirrorError as exc:
        if exc.source is not None:
            raise
        raise type(exc)(exc.message, source="<term>", line=exc.line, column=exc.column, text=exc.text) from None


def _normalize(args) -> int:
    if args.max_steps < 1:
        raise MirrorError(f"--max-steps must be at least 1, got {args.max_steps}")
    term = parse(args.term, source="<term>")
    with _on_term():
        nf = normalize(term, max_steps=args.max_steps)
    if args.json:
        emit(json.dumps({"input": str(term), "normal_form": str(nf), "unicode": nf.unicode()}))
    else:
        emit(nf.unicode() if args.unicode else str(nf), hint="print ASCII (no --unicode)")
    return 0


def _type(args) -> int:
    term = parse(args.term, source="<term>")
    sig = Signature.parse(args.signature, source="--signature") if args.signature else None
    with _on_term():
        result = infer_types(term, sig)
    if args.json:
        emit(json.dumps({"term": str(term), "type": str(result.type),
                         "constants": {k: str(v) for k, v in result.constants.items()},
                         "free_variables": {k: str(v) for k, v in result.free_variables.items()}}))
    else:
        lines = [f"{term} : {result.type}"]
        for name, ty in {**result.constants, **result.free_variables}.items():
            if name != str(term):   # a term that is one name: its line says it already
                lines.append(f"  {name} : {ty}")
        emit("\n".join(lines))
    return 0


def register(subparsers) -> None:
    """Add the λ-calculus subcommands."""
    p = subparsers.add_parser("normalize", help="β-normalise a λ-term",
                              description="Print the β-normal form of a λ-term (NLTK notation or Unicode).",
                              epilog=DASH_NOTE)
    p.add_argument("term", metavar="TERM", help=r"e.g. '(\y x.(cut(x,y) -> divided(y)))(cucumber,knife)'")
    p.add_argument("--unicode", action="store_true", help="print λ ∧ ∨ ¬ → instead of ASCII")
    p.add_argument("--max-steps", type=int, default=250_000, help="β-step bound (default 250000)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=_normalize)
    dash_hint(p)
    q = subparsers.add_parser("type", help="infer the type of a λ-term",
                              description="Infer a λ-term's type and its constants' types.",
                              epilog=DASH_NOTE)
    q.add_argument("term", metavar="TERM")
    q.add_argument("--signature", default="", metavar="NAME:TYPE,...",
                   help="known types, e.g. 'cut:<e,<e,t>>,divided:e -> t' (each name once)")
    q.add_argument("--json", action="store_true", help="machine-readable output")
    q.set_defaults(func=_type)
    dash_hint(q)
