"""``mirror normalize TERM`` and ``mirror type TERM [--signature name:type,...]``."""
from __future__ import annotations

import json

from ..errors import ValidationError
from .infer import infer_types
from .normal import normalize
from .parser import parse
from .types import Signature


def _normalize(args) -> int:
    if args.max_steps < 0:
        raise ValidationError(f"--max-steps must be at least 0, got {args.max_steps}")
    term = parse(args.term, source="<term>")
    nf = normalize(term, max_steps=args.max_steps)
    if args.json:
        print(json.dumps({"input": str(term), "normal_form": str(nf), "unicode": nf.unicode()}))
    else:
        print(nf.unicode() if args.unicode else str(nf))
    return 0


def _type(args) -> int:
    term = parse(args.term, source="<term>")
    sig = Signature.parse(args.signature, source="--signature") if args.signature else None
    result = infer_types(term, sig)
    if args.json:
        print(json.dumps({"term": str(term), "type": str(result.type),
                          "constants": {k: str(v) for k, v in result.constants.items()},
                          "free_variables": {k: str(v) for k, v in result.free_variables.items()}}))
    else:
        print(f"{term} : {result.type}")
        for name, ty in {**result.constants, **result.free_variables}.items():
            print(f"  {name} : {ty}")
    return 0


def register(subparsers) -> None:
    """Add the λ-calculus subcommands."""
    p = subparsers.add_parser("normalize", help="β-normalise a λ-term",
                              description="Print the β-normal form of a λ-term (NLTK notation or Unicode).")
    p.add_argument("term", metavar="TERM", help=r"e.g. '(\y x.(cut(x,y) -> divided(y)))(cucumber,knife)'")
    p.add_argument("--unicode", action="store_true", help="print λ ∧ ∨ ¬ → instead of ASCII")
    p.add_argument("--max-steps", type=int, default=250_000, help="β-step bound (default 250000)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=_normalize)
    q = subparsers.add_parser("type", help="infer the type of a λ-term",
                              description="Infer a λ-term's type and its constants' types.")
    q.add_argument("term", metavar="TERM")
    q.add_argument("--signature", default="", metavar="NAME:TYPE,...",
                   help="known types, e.g. 'cut:<e,<e,t>>,divided:e -> t'")
    q.add_argument("--json", action="store_true", help="machine-readable output")
    q.set_defaults(func=_type)
