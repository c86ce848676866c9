"""``mirror parse``: parse action token sequences into typed λ-terms with a CCG lexicon."""
from __future__ import annotations

import json
import sys

from ..errors import MirrorError


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "parse", help="parse tokens into meanings with a weighted CCG lexicon",
        description="Parse a token sequence (e.g. 'knife cut cucumber') into its most probable "
                    "meanings. Without TEXT, each line of stdin is parsed.")
    p.add_argument("text", nargs="*", help="the tokens (one sentence); read stdin lines when absent")
    p.add_argument("--lexicon", "-l", required=True, help="a .ccg or NLTK-notation lexicon file")
    p.add_argument("-k", type=int, default=1, help="how many meanings to report (default 1)")
    p.add_argument("--json", action="store_true", help="machine output: one JSON object per sentence")
    p.add_argument("--tree", action="store_true", help="print derivations as trees, not the CCG layout")
    p.add_argument("--no-derivation", action="store_true", help="print meanings only")
    p.add_argument("--rules", help="override the lexicon's combinators (e.g. 'nltk' or '> < >B <B')")
    p.set_defaults(func=cmd_parse)


def _render(tokens, parses, args) -> str:
    from . import layout, tree
    if args.json:
        return json.dumps({"tokens": list(tokens),
                           "parses": [p.to_dict(derivation=not args.no_derivation) for p in parses]})
    if not parses:
        return f"no parse: {' '.join(tokens)}"
    out = []
    for rank, p in enumerate(parses, 1):
        out.append(f"{rank}. {p.semantics if p.semantics is not None else p.category}"
                   f"   P={p.probability:.6g}  ({p.derivation_count} derivation"
                   f"{'s' if p.derivation_count != 1 else ''}, {p.category})")
        if not args.no_derivation:
            out.append(tree(p.derivation) if args.tree else layout(p.derivation))
    return "\n".join(out)


def cmd_parse(args) -> int:
    from . import Lexicon, parse, tokenize
    if args.k < 1:
        raise MirrorError(f"-k must be at least 1, got {args.k}")
    lex = Lexicon.load(args.lexicon)
    rules = args.rules.split() if args.rules else None
    if rules is not None:
        try:
            lex = lex.with_rules(rules)
        except ValueError as exc:
            raise MirrorError(str(exc)) from None
    if args.text:
        tokens = tokenize(" ".join(args.text))
        parses = parse(lex, tokens, k=args.k)
        print(_render(tokens, parses, args))
        return 0 if parses else 1
    status = 0
    for lineno, line in enumerate(sys.stdin, 1):
        if not line.strip():
            continue
        tokens = tokenize(line)
        try:
            parses = parse(lex, tokens, k=args.k)
        except MirrorError as exc:
            print(f"mirror: error: <stdin>:{lineno}: {exc}", file=sys.stderr)
            status = 1
            if args.json:
                print(json.dumps({"tokens": list(tokens), "parses": [], "error": str(exc)}))
            continue
        print(_render(tokens, parses, args), flush=True)
        if not parses:
            status = 1
    return status
